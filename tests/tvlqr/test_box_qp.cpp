// The interior-point method for box-constrained inputs: with a box that never binds it is the
// recursion's answer; with one that binds, the KKT conditions hold, every input is inside the box,
// and no feasible perturbation does better.
#include <doctest/doctest.h>

#include <random>

#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "runtime/tvlqr/box_qp.h"
#include "runtime/tvlqr/tracking_problem.h"
#include "tests/tvlqr/gaussian_matrices.h"

using namespace bipedlqr;
using namespace bipedlqr::tvlqr;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

TrackingProblem problem(unsigned seed, Eigen::Index N, Eigen::Index n, Eigen::Index m) {
  test::GaussianMatrices random(seed);
  TrackingProblem p;
  for (Eigen::Index k = 0; k < N; ++k)
    p.stages.push_back({MatrixXd::Identity(n, n) * 1.03 + random(n, n, 0.1), random(n, m, 0.4), random(n, 1, 0.05)});
  p.Q = MatrixXd::Identity(n, n);
  p.R = 0.2 * MatrixXd::Identity(m, m);
  p.P_final = 3 * MatrixXd::Identity(n, n);
  return p;
}

std::vector<VectorXd> split(const VectorXd& v, Eigen::Index N, Eigen::Index m) {
  std::vector<VectorXd> out;
  for (Eigen::Index k = 0; k < N; ++k) out.push_back(v.segment(k * m, m));
  return out;
}

}  // namespace

TEST_CASE("a box that never binds: the interior-point solution is the recursion's") {
  const Eigen::Index N = 40, n = 4, m = 2;
  const TrackingProblem pr = problem(3, N, n, m);
  const VectorXd x0 = VectorXd::LinSpaced(n, -1, 1);
  const TrackingTrajectory r = roll_out(pr, solve_riccati_recursion(pr), x0);
  BoxQpSolver qp(N, n, m);
  const BoxQpResult& s = qp.solve(pr, x0, VectorXd::Constant(N * m, -1e3), VectorXd::Constant(N * m, 1e3));
  CAPTURE(s.iterations);
  REQUIRE(s.converged);
  double diff = 0, norm = 0;
  for (Eigen::Index k = 0; k < N; ++k) {
    diff += (s.du.segment(k * m, m) - r.du[k]).squaredNorm();
    norm += r.du[k].squaredNorm();
  }
  CHECK(std::sqrt(diff / norm) < 1e-6);
  CHECK(s.cost == doctest::Approx(r.cost).epsilon(1e-8));
}

TEST_CASE("a box that binds: inside it, KKT residual and complementarity below tolerance, optimal") {
  const Eigen::Index N = 40, n = 4, m = 2;
  const TrackingProblem pr = problem(5, N, n, m);
  const VectorXd x0 = VectorXd::Constant(n, 2.0);
  const TrackingTrajectory free = roll_out(pr, solve_riccati_recursion(pr), x0);
  double peak = 0;
  for (const VectorXd& u : free.du) peak = std::max(peak, u.cwiseAbs().maxCoeff());
  const double limit = 0.4 * peak;  // the unconstrained inputs exceed it
  const VectorXd lower = VectorXd::Constant(N * m, -limit), upper = VectorXd::Constant(N * m, limit);
  // The active set (the default: its inputs on or inside the box) and the interior point alone (its
  // iterates strictly inside): both optimal.
  BoxQpOptions ipm_only;
  ipm_only.active_set_iterations = 0;
  for (const BoxQpOptions& options : {BoxQpOptions(), ipm_only}) {
    const bool active = options.active_set_iterations > 0;
    CAPTURE(active);
    BoxQpSolver qp(N, n, m, options);
    const BoxQpResult& s = qp.solve(pr, x0, lower, upper);
    CAPTURE(s.iterations);
    CAPTURE(s.stationarity);
    CAPTURE(s.complementarity);
    REQUIRE(s.converged);
    CHECK(s.active_set == active);
    CHECK(s.stationarity <= BoxQpOptions().stationarity_tolerance);
    CHECK(s.complementarity <= BoxQpOptions().tolerance);
    if (active) {
      CHECK((s.du.array() <= limit).all());
      CHECK((s.du.array() >= -limit).all());
      CHECK(s.du.cwiseAbs().maxCoeff() == limit);  // on the bound exactly
    } else {
      CHECK((s.du.array() < limit).all());
      CHECK((s.du.array() > -limit).all());
    }
    CHECK((s.lower_multipliers.array() >= 0).all());
    CHECK((s.upper_multipliers.array() >= 0).all());
    // Some inputs sit on the limit (within the tolerance's reach), the constraint is active.
    CHECK(s.du.cwiseAbs().maxCoeff() > limit * (1 - 1e-6));
    // The clipped unconstrained inputs are feasible and cost more; so does any feasible perturbation.
    std::vector<VectorXd> clipped = free.du;
    for (VectorXd& u : clipped) u = u.cwiseMax(-limit).cwiseMin(limit);
    CHECK(s.cost < trajectory_cost(pr, x0, clipped));
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> uniform(-1, 1);
    for (int trial = 0; trial < 50; ++trial) {
      VectorXd du = s.du;
      for (Eigen::Index i = 0; i < du.size(); ++i)
        du(i) = std::clamp(du(i) + 1e-3 * limit * uniform(rng), -limit, limit);
      CHECK(trajectory_cost(pr, x0, split(du, N, m)) >= s.cost * (1 - 1e-12));
    }
  }
}

TEST_CASE("the problem's own terminal term is the caller's; an active set cut short hands over and is counted") {
  const Eigen::Index N = 40, n = 4, m = 2;
  TrackingProblem pr = problem(5, N, n, m);
  const VectorXd x0 = VectorXd::Constant(n, 2.0);
  const VectorXd p = VectorXd::LinSpaced(n, -3, 2);
  const VectorXd lower = VectorXd::Constant(N * m, -0.5), upper = VectorXd::Constant(N * m, 0.5);
  BoxQpSolver qp(N, n, m);
  const BoxQpResult given = qp.solve(pr, x0, lower, upper, &p);
  pr.p_final = p;
  const BoxQpResult own = qp.solve(pr, x0, lower, upper);
  REQUIRE(given.converged);
  REQUIRE(own.converged);  // its residual used to leave the problem's p_N out and never converge
  CHECK((given.du - own.du).norm() <= 1e-12 * given.du.norm());
  CHECK(own.cost == doctest::Approx(given.cost).epsilon(1e-12));
  // One active-set iteration is not enough from a cold start: the interior point finishes, and the
  // active set's iteration is still counted.
  BoxQpOptions short_set;
  short_set.active_set_iterations = 1;
  BoxQpSolver cut(N, n, m, short_set);
  const BoxQpResult r = cut.solve(pr, x0, lower, upper);
  REQUIRE(r.converged);
  CHECK_FALSE(r.active_set);
  CHECK(r.active_set_iterations == 1);
  CHECK(r.iterations > 0);
  CHECK((r.du - own.du).norm() <= 1e-5 * own.du.norm());
}

TEST_CASE("an empty box and bad sizes are refused with the reason") {
  const Eigen::Index N = 5, n = 3, m = 2;
  const TrackingProblem pr = problem(2, N, n, m);
  BoxQpSolver qp(N, n, m);
  VectorXd lower = VectorXd::Constant(N * m, -1), upper = VectorXd::Constant(N * m, 1);
  upper(7) = -2;
  CHECK_THROWS_WITH_AS(qp.solve(pr, VectorXd::Zero(n), lower, upper),
                       doctest::Contains("the box is empty at input 1 of knot 3"), InvalidArgument);
  CHECK_THROWS_AS(qp.solve(pr, VectorXd::Zero(n), lower.head(3), upper), InvalidArgument);
  CHECK_THROWS_AS(qp.solve(pr, VectorXd::Zero(n + 1), lower, VectorXd::Constant(N * m, 1)), InvalidArgument);
}
