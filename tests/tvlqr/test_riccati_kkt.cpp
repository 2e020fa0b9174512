// The block-Riccati factorization of the KKT system against SuiteSparse's LDL of the same system:
// the inputs, states and multipliers of one solve agree, on the biped's fixed sizes and on others,
// with the interior point's diagonal weights and linear terms and with a zero terminal weight.
#include <doctest/doctest.h>

#include <random>
#include <vector>

#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "runtime/tvlqr/box_qp.h"
#include "runtime/tvlqr/kkt_solver.h"
#include "runtime/tvlqr/riccati_kkt.h"
#include "tests/tvlqr/gaussian_matrices.h"

using namespace bipedlqr;
using namespace bipedlqr::tvlqr;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

TrackingProblem random_problem(unsigned seed, Eigen::Index N, Eigen::Index n, Eigen::Index m, bool zero_terminal) {
  test::GaussianMatrices random(seed);
  TrackingProblem p;
  for (Eigen::Index k = 0; k < N; ++k)
    p.stages.push_back({MatrixXd::Identity(n, n) + random(n, n, 0.1), random(n, m, 0.3), random(n, 1, 0.05)});
  const MatrixXd q = random(n, n, 1);
  p.Q = q * q.transpose() / static_cast<double>(n) + 0.1 * MatrixXd::Identity(n, n);
  const MatrixXd r = random(m, m, 1);
  p.R = r * r.transpose() / static_cast<double>(m) + 0.05 * MatrixXd::Identity(m, m);
  p.P_final = zero_terminal ? MatrixXd::Zero(n, n) : MatrixXd(2 * p.Q);
  return p;
}

double relative(const VectorXd& a, const VectorXd& b) { return (a - b).norm() / std::max(a.norm(), b.norm()); }

}  // namespace

TEST_CASE("the block-Riccati solve is the sparse LDL's solve of the same KKT system") {
  struct Case {
    Eigen::Index n, m;
    bool zero_terminal;
  };
  for (const Case c :
       {Case{10, 5, false}, Case{10, 4, false}, Case{4, 2, false}, Case{10, 5, true}, Case{3, 3, true}}) {
    CAPTURE(c.n);
    CAPTURE(c.m);
    CAPTURE(c.zero_terminal);
    const Eigen::Index N = 60;
    const TrackingProblem pr = random_problem(static_cast<unsigned>(7 * c.n + c.m + (c.zero_terminal ? 100 : 0)), N,
                                              c.n, c.m, c.zero_terminal);
    check_problem(pr, "test");
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> uniform(0, 1);
    VectorXd W(N * c.m), r(N * c.m), p_final(c.n);
    for (Eigen::Index i = 0; i < W.size(); ++i) {
      W(i) = std::pow(10.0, 6 * uniform(rng) - 3);  // an interior point's spread of barrier weights
      r(i) = uniform(rng) - 0.5;
    }
    for (Eigen::Index i = 0; i < c.n; ++i) p_final(i) = uniform(rng) - 0.5;
    const VectorXd dx0 = VectorXd::LinSpaced(c.n, -0.3, 0.2);
    KktSolver sparse(N, c.n, c.m);
    RiccatiKktSolver blocks(N, c.n, c.m);
    const std::vector<const VectorXd*> weights = {nullptr, &W};
    for (const VectorXd* w : weights) {
      sparse.factorize(pr, w);
      blocks.factorize(pr, w);
      VectorXd du_s, dx_s, nu_s, du_b, dx_b, nu_b;
      sparse.solve(dx0, &r, &p_final, du_s, dx_s, &nu_s);
      blocks.solve(dx0, &r, &p_final, du_b, dx_b, &nu_b);
      CHECK(relative(du_s, du_b) < 1e-10);
      CHECK(relative(dx_s, dx_b) < 1e-10);
      CHECK(relative(nu_s, nu_b) < 1e-9);
      // Without the linear terms too (the problem's own p_final, here none).
      sparse.solve(dx0, nullptr, nullptr, du_s, dx_s, &nu_s);
      blocks.solve(dx0, nullptr, nullptr, du_b, dx_b, &nu_b);
      CHECK(relative(du_s, du_b) < 1e-10);
      CHECK(relative(nu_s, nu_b) < 1e-9);
    }
  }
}

TEST_CASE("fixed inputs: at their optimal values nothing changes; elsewhere the free inputs are optimal given them") {
  for (const Eigen::Index m : {Eigen::Index{5}, Eigen::Index{3}}) {
    CAPTURE(m);
    const Eigen::Index N = 30, n = 10;
    const TrackingProblem pr = random_problem(9, N, n, m, false);
    const VectorXd dx0 = VectorXd::LinSpaced(n, 0.4, -0.1);
    RiccatiKktSolver s(N, n, m);
    s.factorize(pr);
    VectorXd du, dx, nu;
    s.solve(dx0, nullptr, nullptr, du, dx, &nu);
    std::vector<unsigned char> fixed(static_cast<size_t>(N * m), 0);
    for (size_t i = 0; i < fixed.size(); i += 3) fixed[i] = 1;
    s.factorize(pr, fixed);
    VectorXd du_f, dx_f, nu_f;
    s.solve_fixed(dx0, du, nullptr, du_f, dx_f, &nu_f);
    CHECK(relative(du, du_f) < 1e-12);
    CHECK(relative(nu, nu_f) < 1e-11);
    // Fixed somewhere else: they take those values, the dynamics hold, and the free inputs' and the
    // states' stationarity rows vanish.
    VectorXd values = du + VectorXd::Constant(N * m, 0.3);
    s.solve_fixed(dx0, values, nullptr, du_f, dx_f, &nu_f);
    double worst = 0, scale = 0;
    for (Eigen::Index k = 0; k < N; ++k) {
      const DiscreteStage& st = pr.stages[static_cast<size_t>(k)];
      const VectorXd u = du_f.segment(k * m, m), x = dx_f.segment(k * n, n);
      const VectorXd urow = pr.R * u - st.B.transpose() * nu_f.segment((k + 1) * n, n);
      const VectorXd xrow = pr.Q * x + nu_f.segment(k * n, n) - st.A.transpose() * nu_f.segment((k + 1) * n, n);
      const VectorXd dyn = dx_f.segment((k + 1) * n, n) - st.A * x - st.B * u - st.c;
      for (Eigen::Index j = 0; j < m; ++j) {
        if (fixed[static_cast<size_t>(k * m + j)])
          CHECK(u(j) == values(k * m + j));
        else
          worst = std::max(worst, std::abs(urow(j)));
      }
      worst = std::max({worst, xrow.cwiseAbs().maxCoeff(), dyn.cwiseAbs().maxCoeff()});
      scale = std::max(scale, nu_f.segment(k * n, n).cwiseAbs().maxCoeff());
    }
    CHECK(worst <= 1e-12 * scale);
    // A plain solve on a factorization with fixed inputs (and the reverse) is refused.
    CHECK_THROWS_AS(s.solve(dx0, nullptr, nullptr, du_f, dx_f, nullptr), InvalidArgument);
  }
}

TEST_CASE("the box QP reaches the same solution with either Newton solver") {
  const Eigen::Index N = 50, n = 10, m = 5;
  TrackingProblem pr = random_problem(3, N, n, m, false);
  pr.R = 0.2 * MatrixXd::Identity(m, m);
  const VectorXd x0 = VectorXd::LinSpaced(n, -1, 1);
  const TrackingTrajectory free = roll_out(pr, solve_riccati_recursion(pr), x0);
  double peak = 0;
  for (const VectorXd& u : free.du) peak = std::max(peak, u.cwiseAbs().maxCoeff());
  const double limit = 0.5 * peak;  // the unconstrained inputs exceed it
  const VectorXd lower = VectorXd::Constant(N * m, -limit), upper = VectorXd::Constant(N * m, limit);
  BoxQpOptions sparse_options, riccati_options;
  sparse_options.newton = NewtonSolver::sparse_ldl;
  riccati_options.active_set_iterations = 0;  // the interior point on both
  BoxQpSolver riccati(N, n, m, riccati_options), sparse(N, n, m, sparse_options);
  const BoxQpResult a = riccati.solve(pr, x0, lower, upper);
  const BoxQpResult b = sparse.solve(pr, x0, lower, upper);
  CAPTURE(a.stationarity);
  CAPTURE(b.stationarity);
  REQUIRE(a.converged);
  REQUIRE(b.converged);
  CHECK(a.du.cwiseAbs().maxCoeff() > limit * (1 - 1e-6));  // the box binds
  CHECK(relative(a.du, b.du) < 1e-6);
  CHECK(a.cost == doctest::Approx(b.cost).epsilon(1e-8));
  // The active set (the default) settles on the same optimum, on the bounds exactly.
  BoxQpSolver active(N, n, m);
  const BoxQpResult c = active.solve(pr, x0, lower, upper);
  CAPTURE(c.active_set_iterations);
  REQUIRE(c.converged);
  CHECK(c.active_set);
  CHECK(c.iterations == 0);
  CHECK(relative(c.du, a.du) < 1e-6);
  CHECK(c.cost <= a.cost * (1 + 1e-12));
  CHECK(c.du.cwiseAbs().maxCoeff() == doctest::Approx(limit).epsilon(1e-15));
}

TEST_CASE("the block-Riccati solver refuses wrong sizes and a solve before a factorization") {
  const TrackingProblem pr = random_problem(1, 5, 3, 2, false);
  CHECK_THROWS_AS(RiccatiKktSolver(0, 3, 2), InvalidArgument);
  RiccatiKktSolver s(5, 3, 2);
  VectorXd du, dx;
  CHECK_THROWS_WITH_AS(s.solve(VectorXd::Zero(3), nullptr, nullptr, du, dx, nullptr),
                       doctest::Contains("factorize first"), InvalidArgument);
  RiccatiKktSolver wrong(6, 3, 2);
  CHECK_THROWS_AS(wrong.factorize(pr), InvalidArgument);
  const VectorXd w = VectorXd::Ones(3);
  CHECK_THROWS_AS(s.factorize(pr, &w), InvalidArgument);
  s.factorize(pr);
  CHECK_THROWS_AS(s.solve(VectorXd::Zero(4), nullptr, nullptr, du, dx, nullptr), InvalidArgument);
}
