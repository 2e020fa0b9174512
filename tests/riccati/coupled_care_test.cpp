// Tests of the coupled Riccati equations of a Markov jump linear system (runtime/riccati/coupled_care.h).
#include "runtime/riccati/coupled_care.h"

#include <cmath>

#include <doctest/doctest.h>
#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "tests/riccati/test_systems.h"

namespace bipedlqr {
namespace {

using Eigen::MatrixXd;

JumpMode scalar_mode(double a, double b, double q, double r) {
  JumpMode m;
  m.name = "a=" + std::to_string(a);
  m.A = MatrixXd::Constant(1, 1, a), m.B = MatrixXd::Constant(1, 1, b);
  m.Q = MatrixXd::Constant(1, 1, q), m.R = MatrixXd::Constant(1, 1, r);
  return m;
}

// The stabilizing root of 2ap − b²p²/r + q = 0.
double scalar_care(double a, double b, double q, double r) {
  return r * (a + std::sqrt(a * a + b * b * q / r)) / (b * b);
}

TEST_CASE("coupled CARE: without jumps each mode has its own CARE solution") {
  const auto s = testing::biped_like_10x5();
  JumpMode m1{"one", s.A, s.B, MatrixXd::Identity(10, 10), 0.1 * MatrixXd::Identity(5, 5)};
  JumpMode m2 = m1;
  m2.name = "two", m2.B.col(2).setZero(), m2.R = MatrixXd::Identity(5, 5);
  const CoupledCareResult res = solve_coupled_care({m1, m2}, MatrixXd::Zero(2, 2));
  CHECK(res.iterations == 0);
  CHECK(res.P[0] == solve_care(m1.A, m1.B, m1.Q, m1.R).P);
  CHECK(res.P[1] == solve_care(m2.A, m2.B, m2.Q, m2.R).P);
  for (double r : res.residual) CHECK(r <= 1e-12);
}

TEST_CASE("coupled CARE: two scalar modes, the second absorbing, match the closed form") {
  // Mode 2 never leaves: its equation is its own CARE. Mode 1 jumps to 2 at rate λ:
  // 2(a₁ − λ/2)p₁ − b₁²p₁²/r₁ + q₁ + λp₂ = 0.
  const double a1 = 0.5, b1 = 1.0, q1 = 2.0, r1 = 0.3, a2 = 1.5, b2 = 0.4, q2 = 1.0, r2 = 2.0, lambda = 3.0;
  MatrixXd L(2, 2);
  L << -lambda, lambda, 0, 0;
  const CoupledCareResult res = solve_coupled_care({scalar_mode(a1, b1, q1, r1), scalar_mode(a2, b2, q2, r2)}, L);
  const double p2 = scalar_care(a2, b2, q2, r2), p1 = scalar_care(a1 - lambda / 2, b1, q1 + lambda * p2, r1);
  CHECK(std::abs(res.P[1](0, 0) - p2) <= 1e-14 * p2);
  CHECK(std::abs(res.P[0](0, 0) - p1) <= 1e-13 * p1);
  CHECK(std::abs(res.K[0](0, 0) - b1 * p1 / r1) <= 1e-13 * b1 * p1 / r1);
  for (double r : res.residual) CHECK(r <= 1e-14);
}

TEST_CASE("coupled CARE: mutual jumps converge to a small residual of every equation") {
  const double a1 = 0.5, b1 = 1.0, a2 = -0.2, b2 = 0.1;
  MatrixXd L(2, 2);
  L << -2, 2, 5, -5;
  const CoupledCareResult res = solve_coupled_care({scalar_mode(a1, b1, 1, 1), scalar_mode(a2, b2, 1, 1)}, L);
  CHECK(res.iterations > 1);
  for (double r : res.residual) CHECK(r <= 1e-13);
  // A jump to a mode that costs more raises the cost-to-go of the cheaper one.
  CHECK(res.P[0](0, 0) > scalar_care(a1, b1, 1, 1));
}

TEST_CASE("coupled CARE: refuses rates that are not a generator matrix, and bad sizes") {
  const JumpMode m = scalar_mode(1, 1, 1, 1);
  MatrixXd negative(2, 2), unbalanced(2, 2);
  negative << 1, -1, 0, 0;
  unbalanced << -1, 2, 0, 0;
  auto message = [&](const MatrixXd& L) {
    try {
      solve_coupled_care({m, m}, L);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(message(negative).find("negative") != std::string::npos);
  CHECK(message(unbalanced).find("row 1") != std::string::npos);
  CHECK(message(MatrixXd::Zero(3, 3)).find("3×3") != std::string::npos);
  MatrixXd nan = MatrixXd::Zero(2, 2);
  nan(0, 1) = std::nan("");
  CHECK(message(nan).find("finite") != std::string::npos);
  JumpMode wide = scalar_mode(1, 1, 1, 1);
  wide.A = MatrixXd::Identity(2, 2);
  CHECK_THROWS_AS(solve_coupled_care({m, wide}, MatrixXd::Zero(2, 2)), InvalidArgument);
  CHECK_THROWS_AS(solve_coupled_care({}, MatrixXd::Zero(0, 0)), InvalidArgument);
}

TEST_CASE("coupled CARE: a mode without a stabilizing solution is named") {
  JumpMode stuck = scalar_mode(1, 0, 1, 1);  // unstable, no input
  stuck.name = "stuck";
  try {
    solve_coupled_care({scalar_mode(1, 1, 1, 1), stuck}, MatrixXd::Zero(2, 2));
    FAIL("no error");
  } catch (const NoSolution& e) {
    CHECK(std::string(e.what()).find("'stuck'") != std::string::npos);
  }
}

TEST_CASE("coupled CARE: a sweep budget that is too small is reported, not returned") {
  MatrixXd L(2, 2);
  L << -2, 2, 5, -5;
  CoupledCareOptions o;
  o.max_iterations = 1;
  CHECK_THROWS_AS(solve_coupled_care({scalar_mode(0.5, 1, 1, 1), scalar_mode(-0.2, 0.1, 1, 1)}, L, o), NoSolution);
}

}  // namespace
}  // namespace bipedlqr
