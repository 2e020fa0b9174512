// Tests of the Bartels–Stewart Lyapunov solver (runtime/riccati/lyapunov.h).
#include "runtime/riccati/lyapunov.h"

#include <random>

#include <doctest/doctest.h>
#include <Eigen/Dense>

#include "runtime/common/error.h"

namespace bipedlqr {
namespace {

Eigen::MatrixXd random_matrix(Eigen::Index rows, Eigen::Index cols, unsigned seed) {
  std::mt19937 generator(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd M(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j) {
    for (Eigen::Index i = 0; i < rows; ++i) M(i, j) = normal(generator);
  }
  return M;
}

TEST_CASE("Lyapunov: closed form for A = -aI") {
  const Eigen::MatrixXd C = (Eigen::MatrixXd(2, 2) << 2, 1, 1, 4).finished();
  const Eigen::MatrixXd X = solve_lyapunov(-0.5 * Eigen::MatrixXd::Identity(2, 2), C);
  CHECK((X - C).norm() <= 1e-15 * C.norm());  // AᵀX + XA = −X = −C
}

TEST_CASE("Lyapunov: residual, symmetry and definiteness on a random stable A") {
  const Eigen::Index n = 12;
  Eigen::MatrixXd A = random_matrix(n, n, 7);
  // Shift the spectrum into the left half plane.
  const Eigen::EigenSolver<Eigen::MatrixXd> eig(A, false);
  A -= (eig.eigenvalues().real().maxCoeff() + 0.5) * Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd F = random_matrix(3, n, 8);
  const Eigen::MatrixXd C = F.transpose() * F;
  LyapunovSolver solver(n);
  REQUIRE(solver.factor(A) == LyapunovSolver::Status::success);
  CHECK(solver.spectral_abscissa() == doctest::Approx(-0.5).epsilon(1e-10));
  Eigen::MatrixXd X(n, n);
  REQUIRE(solver.solve(C, &X) == LyapunovSolver::Status::success);
  CHECK(X == X.transpose());
  const double residual = (A.transpose() * X + X * A + C).norm();
  CHECK(residual <= 1e-12 * (2 * A.norm() * X.norm() + C.norm()));
  // A Hurwitz and C ⪰ 0: X = ∫ exp(Aᵀt) C exp(At) dt ⪰ 0.
  CHECK(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(X).eigenvalues().minCoeff() >= -1e-12 * X.norm());
  // A second solve with the same factorization reproduces the first (Pinocchio's double call).
  Eigen::MatrixXd X2(n, n);
  REQUIRE(solver.solve(C, &X2) == LyapunovSolver::Status::success);
  CHECK(X2 == X);
}

TEST_CASE("Lyapunov: singular equation and misuse are reported") {
  // λ = 1 and −1: λ1 + λ2 = 0, the equation is singular.
  const Eigen::MatrixXd A = (Eigen::MatrixXd(2, 2) << 1, 0, 0, -1).finished();
  LyapunovSolver solver(2);
  Eigen::MatrixXd X(2, 2);
  CHECK(solver.solve(Eigen::MatrixXd::Identity(2, 2), &X) == LyapunovSolver::Status::not_factored);
  REQUIRE(solver.factor(A) == LyapunovSolver::Status::success);
  CHECK(solver.solve(Eigen::MatrixXd::Ones(2, 2), &X) == LyapunovSolver::Status::nearly_singular);
  CHECK_THROWS_AS(solve_lyapunov(A, Eigen::MatrixXd::Ones(2, 2)), NoSolution);
  CHECK_THROWS_AS(solver.factor(Eigen::MatrixXd::Zero(3, 3)), InvalidArgument);
  CHECK_THROWS_AS(LyapunovSolver(0), InvalidArgument);
}

}  // namespace
}  // namespace bipedlqr
