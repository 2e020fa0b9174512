#include "tests/riccati/care_oracle.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <random>

#include <doctest/doctest.h>
#include <lapacke.h>
#include <Eigen/Dense>

#include "runtime/riccati/care_residual.h"
#include "runtime/riccati/lqr.h"

namespace bipedlqr::testing {
namespace {

// ‖b‖/‖(H − λI)⁻¹b‖ ≥ σ_min(H − λI) for upper Hessenberg H, by Gaussian elimination with
// partial pivoting between adjacent rows; 0 if H − λI is exactly singular.
double sigma_min_bound(const Eigen::MatrixXd& H, std::complex<double> lambda, const Eigen::VectorXcd& b) {
  const Eigen::Index n = H.rows();
  Eigen::MatrixXcd M = H.cast<std::complex<double>>();
  M.diagonal().array() -= lambda;
  Eigen::VectorXcd y = b;
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    if (std::abs(M(k + 1, k)) > std::abs(M(k, k))) {
      M.row(k).tail(n - k).swap(M.row(k + 1).tail(n - k));
      std::swap(y(k), y(k + 1));
    }
    if (M(k, k) == 0.0) return 0;
    const std::complex<double> l = M(k + 1, k) / M(k, k);
    M.row(k + 1).tail(n - k) -= l * M.row(k).tail(n - k);
    y(k + 1) -= l * y(k);
  }
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    if (M(i, i) == 0.0) return 0;
    std::complex<double> s = y(i);
    for (Eigen::Index j = i + 1; j < n; ++j) s -= M(i, j) * y(j);
    y(i) = s / M(i, i);
  }
  return y.allFinite() ? b.norm() / y.norm() : 0.0;
}

// Eigenvalues by LAPACK's dgeev (the general driver, with its own balancing) and dsyev, not by
// the solver's path (dgees/dtrsen on the scaled Hamiltonian or closed loop). Fast in Debug builds,
// where Eigen's eigensolvers dominate the test time.
Eigen::VectorXcd eigenvalues(Eigen::MatrixXd M) {
  const Eigen::Index n = M.rows();
  Eigen::VectorXd wr(n), wi(n);
  const int info = LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'N', static_cast<int>(n), M.data(), static_cast<int>(n),
                                 wr.data(), wi.data(), nullptr, 1, nullptr, 1);
  REQUIRE(info == 0);
  Eigen::VectorXcd w(n);
  for (Eigen::Index i = 0; i < n; ++i) w(i) = {wr(i), wi(i)};
  return w;
}

Eigen::VectorXd symmetric_eigenvalues(Eigen::MatrixXd M) {
  const Eigen::Index n = M.rows();
  Eigen::VectorXd w(n);
  const int info =
      LAPACKE_dsyev(LAPACK_COL_MAJOR, 'N', 'L', static_cast<int>(n), M.data(), static_cast<int>(n), w.data());
  REQUIRE(info == 0);
  return w;  // ascending
}

}  // namespace

CareResult solve_care_and_verify(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                                 const Eigen::MatrixXd& R, const Eigen::MatrixXd& N, const CareOptions& options,
                                 const OracleExpectations& expect) {
  const Eigen::Index n = A.rows(), m = B.cols();
  CareSolver solver(n, m, options);
  if (N.size() == 0) {
    solver.compute(A, B, Q, R);
  } else {
    solver.compute(A, B, Q, R, N);
  }
  const CareResult result = solver.result();
  INFO("method ", to_string(result.method), ", status ", to_string(result.status), ": ", result.message);
  REQUIRE(result.status == CareStatus::success);
  CHECK(result.message.empty());
  const Eigen::MatrixXd& P = result.P;
  REQUIRE(P.rows() == n);
  REQUIRE(P.cols() == n);
  REQUIRE(P.allFinite());

  CHECK_MESSAGE(P == P.transpose(), "P is not symmetric");

  if (expect.positive_semidefinite) {
    const Eigen::VectorXd eig_p = symmetric_eigenvalues(P);
    CHECK_MESSAGE(eig_p(0) >= -1e-10 * eig_p.cwiseAbs().maxCoeff(), "P is not positive semidefinite: eigenvalue ",
                  eig_p(0));
  }
  if (expect.positive_definite) {
    CHECK_MESSAGE(Eigen::LLT<Eigen::MatrixXd>(P).info() == Eigen::Success, "P is not positive definite");
  }

  const double nres = care_relative_residual(A, B, Q, R, N, P);
  CHECK_MESSAGE(nres <= expect.max_nres, "nres = ", nres, " > ", expect.max_nres);
  CHECK(result.nres == nres);

  // K = R⁻¹(BᵀP + Nᵀ), by a different factorization than the solver's.
  Eigen::MatrixXd rhs = B.transpose() * P;
  if (N.size() != 0) rhs += N.transpose();
  const Eigen::MatrixXd K = R.ldlt().solve(rhs);
  CHECK_MESSAGE((result.K - K).norm() <= 1e-8 * std::max(K.norm(), 1e-300),
                "K differs from R^-1 (B'P + N'): ", (result.K - K).norm(), " vs |K| ", K.norm());

  const Eigen::MatrixXd closed_loop = A - B * result.K;
  const double abscissa = eigenvalues(closed_loop).real().maxCoeff();
  std::vector<std::complex<double>> reported(result.closed_loop_eigenvalues.data(),
                                             result.closed_loop_eigenvalues.data() + n);
  CHECK_MESSAGE(abscissa < 0, "A - BK is not Hurwitz: max Re eig = ", abscissa);
  // Each reported eigenvalue is an eigenvalue of a nearby matrix: one step of inverse iteration
  // bounds σ_min(A − BK − λI) by ‖b‖/‖(A − BK − λI)⁻¹b‖, a backward error that does not depend on
  // the conditioning of λ. Done on the Hessenberg form H = Zᵀ(A − BK)Z (σ_min is invariant), so
  // each solve is O(n²). Their sum is the trace (also well conditioned).
  const double cl_norm = closed_loop.norm();
  const Eigen::MatrixXd H = Eigen::HessenbergDecomposition<Eigen::MatrixXd>(closed_loop).matrixH();
  // A fixed right-hand side with no structure (ones can be orthogonal to the singular vector).
  Eigen::VectorXcd b(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    b(k) = {0.5 + std::cos(1.7 * static_cast<double>(k + 1)), std::sin(2.3 * static_cast<double>(k + 1))};
  }
  double worst = 0;
  std::complex<double> sum = 0;
  for (const auto& lambda : reported) {
    sum += lambda;
    worst = std::max(worst, sigma_min_bound(H, lambda, b) / cl_norm);
  }
  const double tolerance =
      result.refinement_steps > 0 ? expect.eigenvalue_backward_error : expect.direct_eigenvalue_backward_error;
  CHECK_MESSAGE(worst <= tolerance,
                "a reported closed-loop eigenvalue is not one of A - BK: "
                "relative backward error ",
                worst, " > ", tolerance);
  CHECK_MESSAGE(std::abs(sum - closed_loop.trace()) <= tolerance * n * cl_norm,
                "reported closed-loop eigenvalues sum to ", sum, ", trace(A - BK) = ", closed_loop.trace());
  return result;
}

void verify_identity_weight_sweep(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const std::vector<double>& gammas,
                                  double max_nres, double agreement) {
  const Eigen::Index n = A.rows(), m = B.cols();
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n);
  for (double gamma : gammas) {
    CAPTURE(gamma);
    const Eigen::MatrixXd R = gamma * Eigen::MatrixXd::Identity(m, m);
    OracleExpectations expect;
    expect.max_nres = max_nres;
    const CareResult automatic = solve_care_and_verify(A, B, Q, R, Eigen::MatrixXd(), {}, expect);
    // The convenience API returns the same solution.
    const CareResult convenience = lqr_identity_weights(A, B, gamma);
    CHECK(convenience.P == automatic.P);
    CHECK(convenience.K == automatic.K);

    CareOptions hamiltonian, pencil;
    hamiltonian.method = CareMethod::hamiltonian;
    pencil.method = CareMethod::pencil;
    const CareResult h = solve_care_and_verify(A, B, Q, R, Eigen::MatrixXd(), hamiltonian, expect);
    const CareResult p = solve_care_and_verify(A, B, Q, R, Eigen::MatrixXd(), pencil, expect);
    CHECK(h.method == CareMethod::hamiltonian);
    CHECK(p.method == CareMethod::pencil);
    const double difference = (h.P - p.P).norm() / h.P.norm();
    CHECK_MESSAGE(difference <= agreement, "Hamiltonian and pencil differ by ", difference);
  }
}

double measured_nres_floor(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                           const Eigen::MatrixXd& R, const Eigen::MatrixXd& P, int trials, unsigned seed) {
  const Eigen::Index n = A.rows();
  CareResidual residual(n, B.cols());
  Eigen::MatrixXd res0(n, n), res1(n, n), moved = P;
  residual.evaluate(A, B, Q, R, Eigen::MatrixXd(), P, &res0);
  const double denominator = residual.denominator();
  std::mt19937 generator(seed);
  std::bernoulli_distribution up(0.5);
  double sum = 0;
  for (int t = 0; t < trials; ++t) {
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i <= j; ++i) {
        const double x = P(i, j);
        moved(i, j) = moved(j, i) = x == 0 ? 0.0 : std::nextafter(x, up(generator) ? HUGE_VAL : -HUGE_VAL);
      }
    }
    residual.evaluate(A, B, Q, R, Eigen::MatrixXd(), moved, &res1);
    sum += (res1 - res0).squaredNorm();
  }
  return std::sqrt(sum / trials / 12) / denominator;
}

std::vector<double> issue4_gammas() {
  std::vector<double> gammas;
  for (int k = 0; k <= 12; ++k) gammas.push_back(std::pow(10.0, -k));
  return gammas;
}

}  // namespace bipedlqr::testing
