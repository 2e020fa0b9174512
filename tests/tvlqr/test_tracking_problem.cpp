// The tracking problem two ways — the backward Riccati recursion and the whole-horizon sparse KKT
// system (SuiteSparse LDL) — against each other, against the DARE on a long time-invariant horizon,
// and what both refuse.
#include <doctest/doctest.h>

#include <random>

#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "runtime/riccati/dare.h"
#include "runtime/tvlqr/kkt_solver.h"
#include "runtime/tvlqr/tracking_problem.h"
#include "runtime/tvlqr/tvlqr_design.h"

using namespace bipedlqr;
using namespace bipedlqr::tvlqr;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

MatrixXd random_matrix(std::mt19937& rng, Eigen::Index rows, Eigen::Index cols, double scale) {
  std::normal_distribution<double> normal(0, scale);
  MatrixXd M(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) M(i, j) = normal(rng);
  return M;
}

// A time-varying, open-loop unstable system with an affine term at every stage.
TrackingProblem random_problem(unsigned seed, Eigen::Index N, Eigen::Index n, Eigen::Index m) {
  std::mt19937 rng(seed);
  TrackingProblem p;
  for (Eigen::Index k = 0; k < N; ++k)
    p.stages.push_back({MatrixXd::Identity(n, n) * 1.02 + random_matrix(rng, n, n, 0.15), random_matrix(rng, n, m, 0.5),
                        random_matrix(rng, n, 1, 0.1)});
  const MatrixXd L = random_matrix(rng, n, n, 1);
  p.Q = L * L.transpose() / static_cast<double>(n) + 0.1 * MatrixXd::Identity(n, n);
  const MatrixXd M = random_matrix(rng, m, m, 1);
  p.R = M * M.transpose() / static_cast<double>(m) + 0.05 * MatrixXd::Identity(m, m);
  p.P_final = 2 * p.Q;
  return p;
}

double relative(const MatrixXd& a, const MatrixXd& b) { return (a - b).norm() / std::max(b.norm(), 1e-300); }

struct KktTrajectory {
  VectorXd du, dx;
};

KktTrajectory kkt_solve(KktSolver& s, const VectorXd& dx0) {
  KktTrajectory t;
  s.solve(dx0, nullptr, t.du, t.dx);
  return t;
}

}  // namespace

TEST_CASE("the KKT system and the Riccati recursion give the same gains, feed-forward and trajectories") {
  const Eigen::Index N = 30, n = 4, m = 2;
  const TrackingProblem pr = random_problem(7, N, n, m);
  const TrackingPolicy pol = solve_riccati_recursion(pr);
  KktSolver kkt(N, n, m);
  kkt.factorize(pr);
  // The feed-forward: from δx_0 = 0 the optimal inputs are −k_k along the policy's own trajectory.
  const KktTrajectory zero = kkt_solve(kkt, VectorXd::Zero(n));
  CHECK(kkt.relative_residual() < 1e-14);
  const TrackingTrajectory from_zero = roll_out(pr, pol, VectorXd::Zero(n));
  // The gains: the response to δx_0 = e_i minus the response to 0 is linear in δx_0, so
  // K_k = −ΔU_k ΔX_k⁻¹ with the n unit responses as columns.
  std::vector<MatrixXd> dU(N, MatrixXd(m, n)), dX(N, MatrixXd(n, n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const KktTrajectory e = kkt_solve(kkt, VectorXd::Unit(n, i));
    for (Eigen::Index k = 0; k < N; ++k) {
      dU[k].col(i) = e.du.segment(k * m, m) - zero.du.segment(k * m, m);
      dX[k].col(i) = e.dx.segment(k * n, n) - zero.dx.segment(k * n, n);
    }
  }
  double worst_gain = 0, worst_ff = 0;
  for (Eigen::Index k = 0; k < N; ++k) {
    // ΔX_k shrinks with the closed loop: its inverse loses digits as its condition grows, so the
    // gains are compared only while it is well conditioned.
    const Eigen::JacobiSVD<MatrixXd> svd(dX[k]);
    const double cond = svd.singularValues()(0) / svd.singularValues()(n - 1);
    if (cond < 1e4) {
      const MatrixXd K = -dU[k] * dX[k].inverse();
      worst_gain = std::max(worst_gain, relative(K, pol.K[k]) / cond);
    } else {
      CHECK(k > 3);  // the first knots' responses are well conditioned: the comparison happens
    }
    // k_k = −(δu_k + K_k δx_k) on the trajectory from 0.
    const VectorXd ff = -(zero.du.segment(k * m, m) + pol.K[k] * zero.dx.segment(k * n, n));
    worst_ff = std::max(worst_ff, relative(ff, pol.feedforward[k]));
    CHECK(relative(zero.du.segment(k * m, m), from_zero.du[k]) < 1e-8);
  }
  CAPTURE(worst_gain);
  CAPTURE(worst_ff);
  CHECK(worst_gain < 1e-8);
  CHECK(worst_ff < 1e-8);
  // From any δx_0, the KKT's inputs are the recursion's, and its cost is V_0(δx_0).
  const VectorXd x0 = (VectorXd(n) << 0.3, -1.2, 0.7, 2.0).finished();
  const KktTrajectory t = kkt_solve(kkt, x0);
  const TrackingTrajectory r = roll_out(pr, pol, x0);
  for (Eigen::Index k = 0; k < N; ++k) CHECK(relative(t.du.segment(k * m, m), r.du[k]) < 1e-8);
  std::vector<VectorXd> du(N);
  for (Eigen::Index k = 0; k < N; ++k) du[k] = t.du.segment(k * m, m);
  const double cost = trajectory_cost(pr, x0, du);
  CHECK(std::abs(cost - pol.predicted_cost(x0)) <= 1e-9 * cost);
  CHECK(std::abs(r.cost - pol.predicted_cost(x0)) <= 1e-9 * cost);
  // Optimal: any perturbation of the inputs costs more.
  du[3](1) += 1e-3;
  CHECK(trajectory_cost(pr, x0, du) > cost);
}

TEST_CASE("the symbolic analysis is reused: a factorization with other data solves that problem") {
  const Eigen::Index N = 20, n = 3, m = 2;
  KktSolver kkt(N, n, m);
  const long factor_entries = kkt.factor_nonzeros();
  for (unsigned seed : {1u, 2u, 3u}) {
    const TrackingProblem pr = random_problem(seed, N, n, m);
    kkt.factorize(pr);
    CHECK(kkt.factor_nonzeros() == factor_entries);
    const VectorXd x0 = VectorXd::Constant(n, 0.5);
    const KktTrajectory t = kkt_solve(kkt, x0);
    const TrackingTrajectory r = roll_out(pr, solve_riccati_recursion(pr), x0);
    for (Eigen::Index k = 0; k < N; ++k) CHECK(relative(t.du.segment(k * m, m), r.du[k]) < 1e-8);
    for (Eigen::Index k = 0; k <= N; ++k) CHECK(relative(t.dx.segment(k * n, n), r.dx[k]) < 1e-8);
  }
}

TEST_CASE("the factor grows linearly with the horizon") {
  const KktSolver a(100, 10, 5), b(1000, 10, 5);
  const double ratio = static_cast<double>(b.factor_nonzeros()) / static_cast<double>(a.factor_nonzeros());
  CHECK(ratio > 9.5);
  CHECK(ratio < 10.5);
}

TEST_CASE("on a long time-invariant horizon the first gain converges to the DARE gain") {
  std::mt19937 rng(3);
  const Eigen::Index n = 4, m = 2, N = 400;
  const MatrixXd A = MatrixXd::Identity(n, n) * 1.05 + random_matrix(rng, n, n, 0.1);
  const MatrixXd B = random_matrix(rng, n, m, 0.5);
  TrackingProblem pr;
  for (Eigen::Index k = 0; k < N; ++k) pr.stages.push_back({A, B, VectorXd::Zero(n)});
  pr.Q = MatrixXd::Identity(n, n);
  pr.R = 0.1 * MatrixXd::Identity(m, m);
  pr.P_final = pr.Q;  // any terminal weight: a long horizon forgets it
  const TrackingPolicy pol = solve_riccati_recursion(pr);
  const DareResult dare = solve_dare(A, B, pr.Q, pr.R);
  CHECK(relative(pol.K.front(), dare.K) < 1e-10);
  CHECK(relative(pol.P.front(), dare.P) < 1e-10);
  // The last gains, with little horizon left, are not the DARE's: the check can fail.
  CHECK(relative(pol.K.back(), dare.K) > 1e-3);
  // And the KKT system's first gain, from the unit responses at knot 0.
  KktSolver kkt(N, n, m);
  kkt.factorize(pr);
  MatrixXd K0(m, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const KktTrajectory e = kkt_solve(kkt, VectorXd::Unit(n, i));
    K0.col(i) = -e.du.head(m);
  }
  CHECK(relative(K0, dare.K) < 1e-8);
}

TEST_CASE("bad problems are refused with the reason") {
  TrackingProblem pr = random_problem(5, 5, 3, 2);
  SUBCASE("a singular R") {
    pr.R = MatrixXd::Zero(2, 2);
    pr.R(0, 0) = 1;
    CHECK_THROWS_WITH_AS(solve_riccati_recursion(pr), doctest::Contains("R must be positive definite"),
                         InvalidArgument);
    KktSolver kkt(5, 3, 2);
    CHECK_THROWS_AS(kkt.factorize(pr), InvalidArgument);
  }
  SUBCASE("an indefinite Q") {
    pr.Q(0, 0) = -5;
    CHECK_THROWS_WITH_AS(solve_riccati_recursion(pr), doctest::Contains("positive semidefinite"), InvalidArgument);
  }
  SUBCASE("a stage of the wrong size") {
    pr.stages[2].B = MatrixXd::Ones(3, 3);
    CHECK_THROWS_WITH_AS(solve_riccati_recursion(pr), doctest::Contains("stage 2"), InvalidArgument);
  }
  SUBCASE("an empty horizon") {
    pr.stages.clear();
    CHECK_THROWS_AS(solve_riccati_recursion(pr), InvalidArgument);
  }
  SUBCASE("a problem of another size than the solver's") {
    KktSolver kkt(6, 3, 2);
    CHECK_THROWS_AS(kkt.factorize(pr), InvalidArgument);
  }
  SUBCASE("a solve before a factorization") {
    KktSolver kkt(5, 3, 2);
    VectorXd du, dx;
    CHECK_THROWS_AS(kkt.solve(VectorXd::Zero(3), nullptr, du, dx), InvalidArgument);
  }
  CHECK_THROWS_AS(KktSolver(0, 3, 2), InvalidArgument);
}

TEST_CASE("no terminal weight: the KKT system's shifted factorization, refined, still gives the recursion's answer") {
  const Eigen::Index N = 25, n = 4, m = 2;
  TrackingProblem pr = random_problem(11, N, n, m);
  pr.P_final = MatrixXd::Zero(n, n);
  const TrackingPolicy pol = solve_riccati_recursion(pr);
  KktSolver kkt(N, n, m);
  kkt.factorize(pr);
  const VectorXd x0 = VectorXd::LinSpaced(n, -1, 1);
  VectorXd du, dx;
  kkt.solve(x0, nullptr, du, dx);
  CHECK(kkt.relative_residual() < 1e-14);
  const TrackingTrajectory r = roll_out(pr, pol, x0);
  // The last input is exactly zero for the recursion (nothing is left to gain): compare the whole
  // input sequence at once.
  double diff = 0, norm = 0;
  for (Eigen::Index k = 0; k < N; ++k) {
    diff += (du.segment(k * m, m) - r.du[k]).squaredNorm();
    norm += r.du[k].squaredNorm();
  }
  CHECK(std::sqrt(diff) < 1e-8 * std::sqrt(norm));
  CHECK(r.du.back().norm() == 0);
  // Asked for no refinement, the shifted solve still iterates until converged.
  kkt.solve(x0, nullptr, du, dx, 0);
  CHECK(kkt.relative_residual() < 1e-14);
}

TEST_CASE("close_cycle: two time-invariant steps joined by the identity converge to the DARE's cost to go") {
  std::mt19937 rng(9);
  const Eigen::Index n = 3, m = 2, N = 20;
  const MatrixXd A = MatrixXd::Identity(n, n) * 1.04 + random_matrix(rng, n, n, 0.1);
  const MatrixXd B = random_matrix(rng, n, m, 0.5);
  auto design = [&] {
    TvlqrDesign d;
    for (Eigen::Index k = 0; k < N; ++k) d.problem.stages.push_back({A, B, VectorXd::Zero(n)});
    d.problem.Q = MatrixXd::Identity(n, n);
    d.problem.R = 0.3 * MatrixXd::Identity(m, m);
    d.problem.P_final = MatrixXd::Zero(n, n);
    d.policy = solve_riccati_recursion(d.problem);
    for (Eigen::Index k = 0; k <= N; ++k) d.times.push_back(0.01 * static_cast<double>(k));
    d.u_star.assign(N, VectorXd::Zero(m));
    d.state_names = {"a", "b", "c"};
    d.input_names = {"u", "v"};
    return d;
  };
  TvlqrDesign first = design(), second = design();
  std::vector<TvlqrDesign*> cycle{&first, &second};
  const int sweeps = close_cycle(cycle, {"x", "y"}, {MatrixXd::Identity(n, n), MatrixXd::Identity(n, n)},
                                 {VectorXd::Zero(n), VectorXd::Zero(n)});
  CHECK(sweeps > 1);
  const DareResult dare = solve_dare(A, B, first.problem.Q, first.problem.R);
  CHECK(relative(first.policy.P.front(), dare.P) < 1e-8);
  CHECK(relative(second.policy.K.back(), dare.K) < 1e-8);  // the last gain too: the cycle never ends
  REQUIRE(first.schedule.size() == static_cast<size_t>(N));
  CHECK(first.schedule.back().design.K.isApprox(first.policy.K.back()));
  // A jump of the wrong size is refused.
  CHECK_THROWS_AS(close_cycle(cycle, {"x", "y"}, {MatrixXd::Identity(n, n), MatrixXd::Identity(2, 3)},
                              {VectorXd::Zero(n), VectorXd::Zero(n)}),
                  InvalidArgument);
}
