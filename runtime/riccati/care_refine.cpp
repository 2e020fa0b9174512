// After the direct solution: Newton–Kleinman refinement, the closed-loop eigenvalues that are
// reported, and the stabilizability diagnosis (PBH test) of a refusal.
#include "runtime/riccati/care_solver_impl.h"

#include <complex>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

namespace bipedlqr {

using care_internal::kEigenvalueBackwardError;
using care_internal::kEps;
using care_internal::kTraceTolerance;
using riccati_internal::gemm;
using riccati_internal::symmetrize;

void CareSolver::Impl::refine(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                              const Eigen::Ref<const Eigen::MatrixXd>& Nr) {
  // Newton–Kleinman: Res(P + X) = Res(P) + AcᵀX + XAc − XGX with Ac = A − BK, so
  // AcᵀX + XAc = −Res(P) removes the first-order part. Res comes from the long-double
  // evaluation, which is what lets the step improve on the direct solution's rounding errors.
  // The Lyapunov equation is solved in the balanced coordinates x = Dx̃.
  // Each step costs a Schur form of A − BK and an O(n³) long-double residual, together about as
  // much as the direct solve at n = 500; so the steps stop as soon as they cannot pay: at the
  // rounding floor of P (nothing left to gain in double precision), or when the last step gained
  // less than a factor refinement_min_gain (Newton's quadratic convergence is over: the rest is
  // rounding), and after max_refinement_steps in any case.
  bool stale = false;  // the reported eigenvalues are not yet those of the current A − BK
  const double b_norm = B.norm();
  for (int step = 0; step < options.max_refinement_steps; ++step) {
    if (!(result.nres > options.refinement_target)) break;
    Ac = A;
    gemm(false, false, -1.0, B, result.K, 1.0, Ac);
    // O(n²) against the step's O(n³).
    if (result.nres <= options.refinement_floor_factor * care_nres_floor(Ac, result.P, nres_denominator)) break;
    const double ac_norm = Ac.norm();
    scale_similar(Ac);
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < n; ++i) C(i, j) = Res(i, j) * (d(i) * d(j));
    }
    if (lyapunov.factor(Ac) != LyapunovSolver::Status::success) break;
    copy_lyapunov_eigenvalues();
    stale = false;
    closed_loop_current = true;
    // From a non-stabilizing P the Newton iteration does not converge to the stabilizing root.
    if (!(lyapunov.spectral_abscissa() < 0)) break;
    if (lyapunov.solve(C, &X) != LyapunovSolver::Status::success) break;
    double step_norm2 = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < n; ++i) {
        const double x = X(i, j) * (dinv(i) * dinv(j));
        PC(i, j) = result.P(i, j) + x;
        step_norm2 += x * x;
      }
    }
    symmetrize(PC);
    const double nres = residual.evaluate(A, B, Qs, Rs, Nr, PC, &ResC, &KC);
    if (!(nres < result.nres)) break;  // rejected
    const bool stalled = !(nres <= options.refinement_min_gain * result.nres);
    // ‖B(K_new − K)‖_F bounds the distance from the factored closed loop to the new one.
    stale = b_norm * (KC - result.K).norm() > kEigenvalueBackwardError * ac_norm;
    closed_loop_current = !stale;
    result.P.swap(PC);
    result.K.swap(KC);
    Res.swap(ResC);
    result.nres = nres;
    nres_denominator = residual.denominator();
    ++result.refinement_steps;
    // Newton converges quadratically: after a step at the rounding level of P the next one can
    // only move P by rounding errors.
    if (std::sqrt(step_norm2) <= 4 * kEps * result.P.norm() || stalled) break;
  }
  if (stale) factor_closed_loop(A, B);
}

// The Hamiltonian's stable eigenvalues are those of A − BK only if P = U₂₁U₁₁⁻¹ represents the
// stable subspace. When it does not — (A, B) not stabilizable: U₁₁ is singular in exact
// arithmetic, and a rounded U₁₁ yields a P whose closed loop keeps the uncontrollable unstable
// mode — their sum misses trace(A − BK) by the size of that mode. The O(nm) trace test decides
// whether to pay for the Schur form of A − BK, whose eigenvalues are then reported.
void CareSolver::Impl::check_closed_loop(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                         const Eigen::Ref<const Eigen::MatrixXd>& B) {
  double reported = 0, magnitude = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double re = result.closed_loop_eigenvalues(i).real();
    const double im = result.closed_loop_eigenvalues(i).imag();
    reported += re;
    magnitude += std::sqrt(re * re + im * im);  // no hypot: only a scale for the tolerance
  }
  double trace = A.trace(), scale = magnitude + std::abs(trace);
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const double bk = B(i, j) * result.K(j, i);
      trace -= bk;
      scale += std::abs(bk);
    }
  }
  if (!(std::abs(reported - trace) <= kTraceTolerance * scale)) factor_closed_loop(A, B);  // NaN too
}

// The Schur form of A − BK (balanced coordinates) for the reported closed-loop eigenvalues.
void CareSolver::Impl::factor_closed_loop(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                          const Eigen::Ref<const Eigen::MatrixXd>& B) {
  Ac = A;
  gemm(false, false, -1.0, B, result.K, 1.0, Ac);
  scale_similar(Ac);
  if (lyapunov.factor(Ac) == LyapunovSolver::Status::success) {
    copy_lyapunov_eigenvalues();
    closed_loop_current = true;
  }
}

void CareSolver::Impl::copy_lyapunov_eigenvalues() {
  for (Eigen::Index i = 0; i < n; ++i) {
    result.closed_loop_eigenvalues(i) = {lyapunov.eigenvalues_real()(i), lyapunov.eigenvalues_imag()(i)};
  }
}

// nres_floor of the returned P (its closed loop A − BK in Ac) and the accurate flag.
void CareSolver::Impl::assess_accuracy(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                       const Eigen::Ref<const Eigen::MatrixXd>& B) {
  if (n <= riccati_internal::kSmallSize && m <= riccati_internal::kSmallSize) {
    // Ac = A − BK by columns: at the biped's size a BLAS call costs more than this product.
    for (Eigen::Index j = 0; j < n; ++j) {
      double* const ac_j = &Ac(0, j);
      for (Eigen::Index i = 0; i < n; ++i) ac_j[i] = A(i, j);
      for (Eigen::Index l = 0; l < m; ++l) {
        const double k = result.K(l, j);
        const double* const b_l = B.data() + l * B.outerStride();
        for (Eigen::Index i = 0; i < n; ++i) ac_j[i] -= b_l[i] * k;
      }
    }
  } else {
    Ac = A;
    gemm(false, false, -1.0, B, result.K, 1.0, Ac);
  }
  result.nres_floor = care_nres_floor(Ac, result.P, nres_denominator);
  result.accurate = result.nres <= options.nres_tolerance;
}

// Runs after a refusal that a missing stabilizability can explain, and names it: the PBH test
// rank [A − λI, B] < n for an eigenvalue λ of A with Re λ ≥ 0. Allocates (refusal path only).
void CareSolver::Impl::diagnose(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                const Eigen::Ref<const Eigen::MatrixXd>& B) {
  if (result.status != CareStatus::singular_u11 && result.status != CareStatus::not_stabilizing &&
      result.status != CareStatus::imaginary_axis_eigenvalues) {
    return;
  }
  const double scale = std::max(A.norm() + B.norm(), std::numeric_limits<double>::min());
  Eigen::EigenSolver<Eigen::MatrixXd> eig(A, false);
  if (eig.info() != Eigen::Success) return;
  Eigen::MatrixXcd M(n, n + m);
  for (Eigen::Index k = 0; k < n; ++k) {
    const std::complex<double> lambda = eig.eigenvalues()(k);
    if (lambda.real() < -1e-8 * scale) continue;
    M.leftCols(n) = A.cast<std::complex<double>>();
    M.leftCols(n).diagonal().array() -= lambda;
    M.rightCols(m) = B.cast<std::complex<double>>();
    Eigen::JacobiSVD<Eigen::MatrixXcd> svd(M);
    const double sigma = svd.singularValues()(n - 1);
    if (sigma <= 1e-10 * scale) {
      const std::string previous = result.message;
      refuse(CareStatus::not_stabilizable,
             "(A, B) is not stabilizable: the mode %.6g%+.6gi of A is uncontrollable "
             "(PBH: sigma_min[A - lambda I, B] = %.3g relative to %.3g)",
             lambda.real(), lambda.imag(), sigma / scale, 1e-10);
      result.message += " [" + previous + "]";
      return;
    }
  }
}

}  // namespace bipedlqr
