// design_tvlqr on the biped: the knots, the discrete model along the gait, the schedule it hands
// simulate(), and what it refuses.
#include <doctest/doctest.h>

#include <algorithm>

#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "runtime/experiment/experiment.h"
#include "runtime/preset/thesis.h"
#include "runtime/tvlqr/kkt_solver.h"
#include "runtime/tvlqr/tvlqr_design.h"

using namespace bipedlqr;
using namespace bipedlqr::tvlqr;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

const Model& leines() { return find_model("leines2010"); }

gait::Reference polynomial_reference() {
  return gait::Reference(thesis::gait(leines(), "right_ssp"), 0.1, gait::ReferenceMode::polynomial);
}

TvlqrOptions options(double period, double gamma) {
  TvlqrOptions o;
  o.period = period;
  o.weights.gamma = gamma;
  return o;
}

}  // namespace

TEST_CASE("TV-LQR along the thesis' gait: one gain per period, the DARE at the end, KKT and recursion agree") {
  const gait::Reference ref = polynomial_reference();
  const TvlqrDesign d = design_tvlqr(leines(), "right_ssp", ref, options(1e-2, 1e-7));
  const long N = 90;  // t_f = 0.9 s at h = 10 ms
  REQUIRE(d.problem.horizon() == N);
  CHECK(d.times.size() == N + 1);
  CHECK(d.times.back() == doctest::Approx(0.9));
  CHECK(d.schedule.size() == static_cast<size_t>(N));
  CHECK(d.schedule[17].start == doctest::Approx(0.17));
  REQUIRE(d.terminal);
  CHECK(d.terminal->nres < 1e-10);
  CHECK(d.problem.P_final.isApprox(d.terminal->P));
  // The polynomial reference with its inverse-dynamics torque is the model's own motion: the
  // defects come only from holding u* over a period, second order in h.
  auto worst = [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); };
  const TvlqrDesign fine = design_tvlqr(leines(), "right_ssp", ref, options(1e-3, 1e-7));
  CAPTURE(worst(d.defect));
  CAPTURE(worst(fine.defect));
  CHECK(worst(fine.defect) < worst(d.defect) / 50);
  CHECK(worst(fine.defect) > worst(d.defect) / 200);
  // The biped's problem through the KKT system gives the recursion's first gain and feed-forward.
  KktSolver kkt(N, 10, 5);
  kkt.factorize(d.problem);
  VectorXd du0, dx0;
  kkt.solve(VectorXd::Zero(10), nullptr, du0, dx0);
  CHECK((du0.head(5) + d.policy.feedforward[0]).norm() <= 1e-8 * std::max(1.0, d.policy.feedforward[0].norm()));
  MatrixXd K0(5, 10);
  for (int i = 0; i < 10; ++i) {
    VectorXd du, dx;
    kkt.solve(VectorXd::Unit(10, i), nullptr, du, dx);
    K0.col(i) = -(du.head(5) - du0.head(5));
  }
  CHECK((K0 - d.policy.K[0]).norm() <= 1e-8 * d.policy.K[0].norm());
  // The schedule carries the gains and u*_k − k_k.
  CHECK(d.schedule[5].design.K.isApprox(d.policy.K[5]));
  CHECK(d.schedule[5].design.u_star.isApprox(d.u_star[5] - d.policy.feedforward[5]));
}

TEST_CASE("design_tvlqr refuses a period that does not divide the SSP, a non-positive period, the thesis torque") {
  const gait::Reference ref = polynomial_reference();
  CHECK_THROWS_WITH_AS(design_tvlqr(leines(), "right_ssp", ref, options(0.007, 1e-7)),
                       doctest::Contains("does not divide"), InvalidArgument);
  CHECK_THROWS_AS(design_tvlqr(leines(), "right_ssp", ref, options(0, 1e-7)), InvalidArgument);
  CHECK_THROWS_AS(design_tvlqr(leines(), "right_ssp", ref, options(-1e-3, 1e-7)), InvalidArgument);
  TvlqrOptions o = options(1e-2, 1e-7);
  o.weights.linearization.torque = OperatingTorque::thesis;
  CHECK_THROWS_WITH_AS(design_tvlqr(leines(), "right_ssp", ref, o), doctest::Contains("thesis"), InvalidArgument);
  o = options(1e-2, 1e-7);
  o.horizon = 2.0;
  CHECK_THROWS_AS(design_tvlqr(leines(), "right_ssp", ref, o), InvalidArgument);
  CHECK_THROWS_AS(design_tvlqr(leines(), "right_ssp", ref, options(1e-2, 0)), InvalidArgument);
}

TEST_CASE("on the biped, TV-LQR with its feed-forward tracks the gait better than the t = 0 LQR at the same γ") {
  for (gait::ReferenceMode reference : {gait::ReferenceMode::polynomial, gait::ReferenceMode::interpolated}) {
    ExperimentSpec s = thesis::experiment();
    s.torque = OperatingTorque::inverse_dynamics;
    s.gamma = 1e-7;
    s.feedforward = true;
    s.reference = reference;
    const ExperimentResult lqr = run_experiment(s);
    s.controller_kind = ControllerKind::tvlqr;
    s.control_period = 1e-3;
    const ExperimentResult tv = run_experiment(s);
    CAPTURE(gait::to_string(reference));
    REQUIRE(lqr.sim.completed);
    REQUIRE(tv.sim.completed);
    REQUIRE(lqr.score.metrics);
    REQUIRE(tv.score.metrics);
    REQUIRE(tv.tvlqr);
    CAPTURE(lqr.score.metrics->all.position);
    CAPTURE(tv.score.metrics->all.position);
    CHECK(tv.tvlqr->schedule.size() == 900);
    CHECK(tv.score.metrics->all.position < lqr.score.metrics->all.position);
    CHECK(tv.score.metrics->all.velocity < lqr.score.metrics->all.velocity);
    REQUIRE(tv.cpu_per_control_step_s);
    CHECK(*tv.cpu_per_control_step_s > 0);
  }
}

TEST_CASE("run_experiment refuses a TV-LQR with a schedule of LQR designs or on the reduced model") {
  ExperimentSpec s = thesis::experiment();
  s.torque = OperatingTorque::inverse_dynamics;
  s.controller_kind = ControllerKind::tvlqr;
  s.schedule = {0, 0.3};
  CHECK_THROWS_WITH_AS(run_experiment(s), doctest::Contains("schedule"), InvalidArgument);
  s.schedule = {0};
  s.control_period = 0.007;  // 0.9 s / 7 ms is not whole
  CHECK_THROWS_WITH_AS(run_experiment(s), doctest::Contains("does not divide"), InvalidArgument);
}
