// The tracking problem two ways at growing horizons, and the TV-LQR design on the biped.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "bench/bench_timing.h"
#include "runtime/experiment/experiment.h"
#include "runtime/preset/thesis.h"
#include "runtime/tvlqr/box_qp.h"
#include "runtime/tvlqr/kkt_solver.h"
#include "runtime/tvlqr/riccati_kkt.h"
#include "runtime/tvlqr/tracking_problem.h"
#include "runtime/tvlqr/tvlqr_design.h"

using namespace bipedlqr;
using namespace bipedlqr::tvlqr;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

TrackingProblem random_problem(Eigen::Index N, Eigen::Index n, Eigen::Index m) {
  std::mt19937 rng(1);
  std::normal_distribution<double> normal(0, 1);
  auto random = [&](Eigen::Index r, Eigen::Index c, double s) {
    MatrixXd M(r, c);
    for (Eigen::Index j = 0; j < c; ++j)
      for (Eigen::Index i = 0; i < r; ++i) M(i, j) = s * normal(rng);
    return M;
  };
  TrackingProblem p;
  p.stages.reserve(static_cast<size_t>(N));
  for (Eigen::Index k = 0; k < N; ++k)
    p.stages.push_back({MatrixXd::Identity(n, n) + random(n, n, 0.01), random(n, m, 0.01), random(n, 1, 1e-3)});
  p.Q = MatrixXd::Identity(n, n) * 1e-3;
  p.R = MatrixXd::Identity(m, m) * 1e-10;
  p.P_final = MatrixXd::Identity(n, n);
  return p;
}

// Least-squares slope of log t against log N.
double exponent(const std::vector<double>& N, const std::vector<double>& t) {
  double mx = 0, my = 0;
  for (size_t i = 0; i < N.size(); ++i) mx += std::log(N[i]) / N.size(), my += std::log(t[i]) / N.size();
  double sxy = 0, sxx = 0;
  for (size_t i = 0; i < N.size(); ++i) {
    sxy += (std::log(N[i]) - mx) * (std::log(t[i]) - my);
    sxx += (std::log(N[i]) - mx) * (std::log(N[i]) - mx);
  }
  return sxy / sxx;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const Eigen::Index n = 10, m = 5;
  std::vector<double> sizes = quick ? std::vector<double>{1e2, 1e3, 1e4} : std::vector<double>{1e3, 1e4, 1e5};
  std::vector<double> t_setup, t_factor, t_solve, t_kkt, t_rec;
  std::printf("Tracking problem, %ld states, %ld inputs (wall time, median of repeats):\n", static_cast<long>(n),
              static_cast<long>(m));
  std::printf("%8s %12s %12s %12s %12s %12s %14s %10s %10s\n", "N", "setup_ms", "factor_ms", "solve_ms", "kkt_ms",
              "recursion_ms", "L_entries", "kkt/rec", "agree");
  for (double size : sizes) {
    const auto N = static_cast<Eigen::Index>(size);
    const TrackingProblem pr = random_problem(N, n, m);
    const int repeats = N >= 100000 ? 3 : N >= 10000 ? 5 : 15;
    std::unique_ptr<KktSolver> kkt;
    const double setup = bench::median_time([&] { kkt = std::make_unique<KktSolver>(N, n, m); }, repeats);
    const double factor = bench::median_time([&] { kkt->factorize(pr); }, repeats);
    VectorXd du, dx;
    const VectorXd x0 = VectorXd::Constant(n, 0.1);
    const double solve = bench::median_time([&] { kkt->solve(x0, nullptr, du, dx); }, repeats);
    TrackingPolicy pol;
    const double rec = bench::median_time([&] { pol = solve_riccati_recursion(pr); }, repeats);
    const TrackingTrajectory r = roll_out(pr, pol, x0);
    double diff = 0, norm = 0;
    for (Eigen::Index k = 0; k < N; ++k) {
      diff += (du.segment(k * m, m) - r.du[static_cast<size_t>(k)]).squaredNorm();
      norm += r.du[static_cast<size_t>(k)].squaredNorm();
    }
    const double kkt_total = setup + factor + solve;
    t_setup.push_back(setup), t_factor.push_back(factor), t_solve.push_back(solve), t_kkt.push_back(kkt_total),
        t_rec.push_back(rec);
    std::printf("%8ld %12.3f %12.3f %12.3f %12.3f %12.3f %14ld %10.2f %10.1e\n", static_cast<long>(N), setup * 1e3,
                factor * 1e3, solve * 1e3, kkt_total * 1e3, rec * 1e3, kkt->factor_nonzeros(), kkt_total / rec,
                std::sqrt(diff / norm));
  }
  std::printf(
      "Fitted exponent of N (t ∝ N^e over the three sizes): KKT setup %.3f, factorization %.3f, solve %.3f, "
      "whole KKT %.3f; recursion %.3f (target: 1, linear).\n",
      exponent(sizes, t_setup), exponent(sizes, t_factor), exponent(sizes, t_solve), exponent(sizes, t_kkt),
      exponent(sizes, t_rec));
  std::printf(
      "Re-solve with new data (the symbolic analysis reused): factorization + solve = %.2f× the recursion at "
      "N = %.0f.\n",
      (t_factor.back() + t_solve.back()) / t_rec.back(), sizes.back());

  // The design along the biped's SSP (0.9 s) at 1 kHz: linearization, discretization, DARE, recursion.
  const Model& model = find_model("leines2010");
  const gait::Reference ref(thesis::gait(model, "right_ssp"), 0.1, gait::ReferenceMode::polynomial);
  TvlqrOptions o;
  o.weights.gamma = 1e-7;
  TvlqrDesign d;
  const double design = bench::median_time([&] { d = design_tvlqr(model, "right_ssp", ref, o); }, quick ? 3 : 11);
  const double rec = bench::median_time([&] { solve_riccati_recursion(d.problem); }, quick ? 3 : 11);
  std::printf(
      "TV-LQR design on the biped (900 knots at 1 kHz): %.2f ms (%.1f µs per knot), of which the recursion "
      "%.2f ms (%.0f%%).\n",
      design * 1e3, design / 900 * 1e6, rec * 1e3, 100 * rec / design);
  // One MPC step on the biped: horizon 0.2 s at 1 kHz (200 knots), |u| ≤ 300 N·m, along a whole SSP
  // (warm-started, the horizon shrinking at the end), and one interior-point solve beside the same
  // Newton systems solved densely (Eigen's LDLT of the full KKT matrix).
  ExperimentSpec spec = thesis::experiment();
  spec.torque = OperatingTorque::inverse_dynamics;
  spec.gamma = 1e-7;
  spec.reference = gait::ReferenceMode::polynomial;
  spec.controller_kind = ControllerKind::mpc;
  spec.torque_limit = 300;
  spec.mpc_horizon = quick ? 0.05 : 0.2;
  const ExperimentResult run = run_experiment(spec);
  const tvlqr::MpcStats& ms = *run.mpc;
  std::printf(
      "MPC along the SSP (horizon %.0f ms at 1 kHz, |u| <= 300 N·m): %ld solves, %ld of them the TV-LQR's inputs "
      "(inside the limit: no QP), %ld settled by the active set, the others by the interior point; %.1f "
      "iterations per QP (max %d, %ld not converged); "
      "%.3f ms per solve on average, %.3f ms the longest (target <= 1 ms at 200 ms), %s; PI %.4g.\n",
      spec.mpc_horizon * 1e3, ms.solves, ms.unconstrained_solves, ms.active_set_solves,
      ms.iterations_per_constrained_solve(), ms.max_iterations, ms.unconverged,
      ms.solve_time_s / static_cast<double>(ms.solves) * 1e3, ms.max_solve_time_s * 1e3,
      run.sim.completed ? "completed" : "failed", run.score.metrics ? run.score.metrics->all.position : 0.0);
  const auto H = static_cast<Eigen::Index>(std::lround(spec.mpc_horizon / 1e-3));
  TrackingProblem window;
  window.Q = d.problem.Q;
  window.R = d.problem.R;
  window.stages.assign(d.problem.stages.begin(), d.problem.stages.begin() + H);
  window.P_final = d.policy.P[static_cast<size_t>(H)];
  Eigen::VectorXd lower(H * m), upper(H * m);
  for (Eigen::Index k = 0; k < H; ++k) {
    lower.segment(k * m, m) = (-300 - d.u_star[static_cast<size_t>(k)].array()).matrix();
    upper.segment(k * m, m) = (300 - d.u_star[static_cast<size_t>(k)].array()).matrix();
  }
  const VectorXd dx0 = VectorXd::Constant(n, 0.02);
  // The same QP by the active set (the default, cold: no warm start), and by the interior point with
  // each Newton solver; then one Newton step by each and densely.
  tvlqr::BoxQpOptions ipm_options, sparse_options;
  ipm_options.active_set_iterations = 0;
  sparse_options.active_set_iterations = 0;
  sparse_options.newton = tvlqr::NewtonSolver::sparse_ldl;
  tvlqr::BoxQpSolver active_set(H, n, m), qp(H, n, m, ipm_options), qp_sparse(H, n, m, sparse_options);
  int iterations = 0, iterations_sparse = 0, iterations_active = 0;
  long active = 0;
  bool settled = false;
  const VectorXd* p_h = &d.policy.p[static_cast<size_t>(H)];
  const double t_active = bench::median_time(
      [&] {
        const tvlqr::BoxQpResult& r = active_set.solve(window, dx0, lower, upper, p_h);
        iterations_active = r.active_set_iterations;
        settled = r.active_set;
      },
      quick ? 3 : 11);
  const double ipm = bench::median_time(
      [&] {
        const tvlqr::BoxQpResult& r = qp.solve(window, dx0, lower, upper, p_h);
        iterations = r.iterations;
        active = ((r.du - lower).array() < 1e-6 * (upper - lower).array()).count() +
                 ((upper - r.du).array() < 1e-6 * (upper - lower).array()).count();
      },
      quick ? 3 : 11);
  const double ipm_sparse = bench::median_time(
      [&] { iterations_sparse = qp_sparse.solve(window, dx0, lower, upper, p_h).iterations; }, quick ? 3 : 11);
  std::printf(
      "One QP from dx_0 = 0.02, cold (%ld knots, %ld bounds active at the optimum): active set %.3f ms in %d "
      "iterations (%s); interior point %.3f ms in %d iterations with the Riccati Newton steps, %.3f ms in %d with "
      "the sparse LDL (sparse/Riccati %.2fx).\n",
      static_cast<long>(H), active, t_active * 1e3, iterations_active, settled ? "settled" : "fell back", ipm * 1e3,
      iterations, ipm_sparse * 1e3, iterations_sparse, ipm_sparse / ipm);
  const VectorXd W = VectorXd::Constant(H * m, 1e-6);
  tvlqr::RiccatiKktSolver riccati(H, n, m);
  const double riccati_step = bench::median_time(
      [&] {
        riccati.factorize(window, &W);
        VectorXd du, dx, nu;
        riccati.solve(dx0, nullptr, p_h, du, dx, &nu);
        riccati.solve(dx0, nullptr, p_h, du, dx, &nu);
      },
      quick ? 5 : 21);
  KktSolver kkt(H, n, m);
  const double sparse_step = bench::median_time(
      [&] {
        kkt.factorize(window, &W);
        VectorXd du, dx, nu;
        kkt.solve(dx0, nullptr, p_h, du, dx, &nu, 1);
        kkt.solve(dx0, nullptr, p_h, du, dx, &nu, 1);
      },
      quick ? 5 : 21);
  const MatrixXd dense = kkt.dense_matrix();
  const VectorXd rhs = kkt.last_rhs();
  VectorXd z;
  const double dense_step = bench::median_time(
      [&] {
        Eigen::LDLT<MatrixXd> ldlt(dense);
        z = ldlt.solve(rhs);
        z = ldlt.solve(rhs);
      },
      1);
  std::printf(
      "One Newton step (factorization + 2 solves, %ld unknowns): Riccati blocks %.3f ms, sparse LDL %.3f ms, dense "
      "Eigen LDLT %.1f ms; sparse/Riccati %.2fx, dense/Riccati %.0fx; the dense interior point would take about "
      "%.0f ms.\n",
      static_cast<long>(kkt.size()), riccati_step * 1e3, sparse_step * 1e3, dense_step * 1e3,
      sparse_step / riccati_step, dense_step / riccati_step, dense_step * iterations * 1e3);
  return 0;
}
