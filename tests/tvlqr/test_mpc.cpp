// The receding-horizon MPC on the biped: without a limit its first input is the TV-LQR's; under a
// limit the LQR's command breaks, it never exceeds the limit and every solve meets its tolerances;
// what it refuses.
#include <doctest/doctest.h>

#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "runtime/experiment/experiment.h"
#include "runtime/preset/thesis.h"
#include "runtime/tvlqr/mpc_controller.h"
#include "runtime/tvlqr/tvlqr_design.h"

using namespace bipedlqr;
using namespace bipedlqr::tvlqr;
using Eigen::VectorXd;

namespace {

const Model& leines() { return find_model("leines2010"); }

TvlqrDesign coarse_design() {
  const gait::Reference ref(thesis::gait(leines(), "right_ssp"), 0.1, gait::ReferenceMode::polynomial);
  TvlqrOptions o;
  o.period = 0.01;
  o.weights.gamma = 1e-7;
  return design_tvlqr(leines(), "right_ssp", ref, o);
}

ExperimentSpec spec(ControllerKind kind) {
  ExperimentSpec s = thesis::experiment();
  s.torque = OperatingTorque::inverse_dynamics;
  s.gamma = 1e-7;
  s.feedforward = true;
  s.reference = gait::ReferenceMode::polynomial;
  s.controller_kind = kind;
  s.control_period = 0.01;
  s.mpc_horizon = 0.1;
  return s;
}

}  // namespace

TEST_CASE("without a torque limit the MPC's first input is the TV-LQR's (its terminal cost is the cost to go)") {
  const TvlqrDesign d = coarse_design();
  MpcOptions o;
  o.horizon = 0.1;
  MpcController mpc(d, o);
  const VectorXd dx = VectorXd::LinSpaced(10, -0.02, 0.03);
  const auto& schedule = mpc.initial_schedule(d.x_star[0] + dx);
  REQUIRE(schedule.size() == 1);
  const VectorXd expected = d.u_star[0] - d.policy.feedforward[0] - d.policy.K[0] * dx;
  CHECK((schedule[0].design.u_star - expected).norm() <= 1e-8 * expected.norm());
  CHECK(schedule[0].design.K.norm() == 0);  // held open loop until the next solve
}

TEST_CASE("under a torque limit the LQR's command exceeds, the MPC never does and every solve converges") {
  ExperimentSpec lqr_spec = spec(ControllerKind::lqr);
  const ExperimentResult lqr = run_experiment(lqr_spec);
  REQUIRE(lqr.sim.completed);
  const double lqr_peak = lqr.score.peak_abs_torque.maxCoeff();
  const double limit = 300;
  REQUIRE(lqr_peak > limit);  // the saturated LQR would clip
  ExperimentSpec m = spec(ControllerKind::mpc);
  m.torque_limit = limit;
  const ExperimentResult r = run_experiment(m);
  REQUIRE(r.mpc);
  CAPTURE(r.mpc->max_stationarity);
  CAPTURE(r.mpc->max_complementarity);
  CHECK(r.sim.completed);
  CHECK(r.mpc->solves == 90);
  CHECK(r.mpc->unconverged == 0);
  CHECK(r.mpc->max_stationarity <= BoxQpOptions().stationarity_tolerance);
  CHECK(r.mpc->max_complementarity <= BoxQpOptions().tolerance);
  CHECK(r.mpc->max_abs_command <= limit * (1 + 1e-12));
  CHECK(r.score.peak_abs_torque.maxCoeff() <= limit * (1 + 1e-12));
  REQUIRE(r.cpu_per_control_step_s);
  CHECK(*r.cpu_per_control_step_s > 0);
  // The saturated LQR under the same limit tracks worse than the MPC.
  lqr_spec.torque_limit = limit;
  const ExperimentResult clipped = run_experiment(lqr_spec);
  REQUIRE(clipped.score.metrics);
  REQUIRE(r.score.metrics);
  CAPTURE(clipped.score.metrics->all.position);
  CAPTURE(r.score.metrics->all.position);
  CHECK(r.score.metrics->all.position < clipped.score.metrics->all.position);
}

TEST_CASE("a limit that never binds: every solve is the TV-LQR's inputs, no interior point, the same run") {
  ExperimentSpec free_spec = spec(ControllerKind::mpc);
  const ExperimentResult free = run_experiment(free_spec);  // no limit: one KKT solve each
  ExperimentSpec loose = free_spec;
  loose.torque_limit = 1e6;
  const ExperimentResult r = run_experiment(loose);
  REQUIRE(r.mpc);
  REQUIRE(free.mpc);
  CHECK(r.mpc->solves == free.mpc->solves);
  CHECK(r.mpc->unconstrained_solves == r.mpc->solves);
  CHECK(r.mpc->iterations == 0);
  CHECK(r.mpc->max_abs_command == doctest::Approx(free.mpc->max_abs_command).epsilon(1e-8));
  REQUIRE(r.score.metrics);
  CHECK(r.score.metrics->all.position == doctest::Approx(free.score.metrics->all.position).epsilon(1e-8));
  // Under the binding limit of the test above, some solves run the interior point.
  ExperimentSpec tight = free_spec;
  tight.torque_limit = 300;
  const ExperimentResult t = run_experiment(tight);
  REQUIRE(t.mpc);
  CHECK(t.mpc->unconstrained_solves < t.mpc->solves);
  CHECK(t.mpc->iterations > 0);
  CHECK(t.mpc->active_set_solves > 0);
  CHECK(t.mpc->max_solve_time_s > 0);
  CHECK(t.mpc->max_solve_time_s <= t.mpc->solve_time_s);
}

TEST_CASE("the MPC refuses a horizon or re-solve period that is not whole periods, and an empty box") {
  const TvlqrDesign d = coarse_design();
  MpcOptions o;
  o.horizon = 0.015;
  CHECK_THROWS_WITH_AS(MpcController(d, o), doctest::Contains("horizon"), InvalidArgument);
  o.horizon = 0.1;
  o.resolve_period = 0.2;
  CHECK_THROWS_WITH_AS(MpcController(d, o), doctest::Contains("longer than the horizon"), InvalidArgument);
  o.resolve_period = 1e17;  // more periods than a design can have knots (it used to overflow)
  CHECK_THROWS_WITH_AS(MpcController(d, o), doctest::Contains("more than 100000 control periods"), InvalidArgument);
  o.resolve_period.reset();
  o.horizon = 1e300;
  CHECK_THROWS_WITH_AS(MpcController(d, o), doctest::Contains("more than 100000 control periods"), InvalidArgument);
  o.horizon = 0.1;
  for (double limit : {0.0, -5.0, std::nan("")}) {
    o.torque_limit = limit;
    CHECK_THROWS_WITH_AS(MpcController(d, o), doctest::Contains("empty box"), InvalidArgument);
  }
}
