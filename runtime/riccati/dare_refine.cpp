// After the direct solution: the Stein equation, Newton (Hewer) refinement, the closed loop, and
// the stabilizability diagnosis (discrete PBH test) of a refusal.
#include <algorithm>
#include <cmath>
#include <complex>
#include <string>

#include <Eigen/SVD>

#include "runtime/riccati/dare_solver_impl.h"

namespace bipedlqr {

using dare_internal::kEps;
using riccati_internal::symmetrize;

namespace dare_internal {

SteinSolver::SteinSolver(Eigen::Index n)
    : n_(n), schur_(n), F_(n, n), Y_(n, n), W_(n, n), eigenvalues_(n), g_(n), h_(n) {}

bool SteinSolver::factor(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  radius_ = std::numeric_limits<double>::quiet_NaN();
  schur_.compute(A);
  if (schur_.info() != Eigen::Success) return false;
  eigenvalues_ = schur_.matrixT().diagonal();
  radius_ = eigenvalues_.cwiseAbs().maxCoeff();
  return true;
}

bool SteinSolver::solve(const Eigen::Ref<const Eigen::MatrixXd>& C, Eigen::MatrixXd* X) {
  if (std::isnan(radius_)) return false;
  const Eigen::MatrixXcd& T = schur_.matrixT();
  const Eigen::MatrixXcd& U = schur_.matrixU();
  // A = UTUᴴ and Y = UᴴXU turn AᵀXA − X = −C (Aᵀ = Aᴴ, A real) into TᴴYT − Y = −F, F = UᴴCU.
  W_.noalias() = C.cast<std::complex<double>>() * U;
  F_.noalias() = U.adjoint() * W_;
  // Column j of TᴴYT is Tᴴ(g + yⱼTⱼⱼ), g = Σ_{l<j} y_l T_lj, so (TⱼⱼTᴴ − I)yⱼ = −fⱼ − Tᴴg: a lower
  // triangular solve per column, O(n²) each.
  for (Eigen::Index j = 0; j < n_; ++j) {
    g_.setZero();
    for (Eigen::Index l = 0; l < j; ++l) g_ += Y_.col(l) * T(l, j);
    const std::complex<double> tjj = T(j, j);
    for (Eigen::Index i = 0; i < n_; ++i) {
      // h = −fⱼ − Tᴴg, row i: −F(i, j) − Σ_{k≤i} conj(T(k, i)) g(k).
      std::complex<double> s = -F_(i, j);
      for (Eigen::Index k = 0; k <= i; ++k) s -= std::conj(T(k, i)) * g_(k);
      // Forward substitution: (TⱼⱼTᴴ − I) is lower triangular with diagonal Tⱼⱼconj(Tᵢᵢ) − 1.
      for (Eigen::Index k = 0; k < i; ++k) s -= tjj * std::conj(T(k, i)) * Y_(k, j);
      const std::complex<double> pivot = tjj * std::conj(T(i, i)) - 1.0;
      if (pivot == 0.0) return false;
      Y_(i, j) = s / pivot;
    }
  }
  // X = Re(UYUᴴ).
  W_.noalias() = U * Y_;
  F_.noalias() = W_ * U.adjoint();
  *X = F_.real();
  symmetrize(*X);
  return X->allFinite();
}

}  // namespace dare_internal

void DareSolver::Impl::closed_loop() {
  Ac = Acl;
  if (!scaled) return;
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) Ac(i, j) *= d(j) * dinv(i);
  }
}

void DareSolver::Impl::refine(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                              const Eigen::Ref<const Eigen::MatrixXd>& Qsym,
                              const Eigen::Ref<const Eigen::MatrixXd>* N) {
  // Hewer's Newton step: with K optimal for P, the derivative of the Riccati map at P is
  // X ↦ AcᵀXAc − X (Ac = A − BK), so AcᵀXAc − X = −Res(P) removes the first-order part of the
  // residual. Res comes from the long-double evaluation, which is what lets the step improve on the
  // direct solution's rounding errors. The Stein equation is solved in the balanced coordinates
  // x = Dx̃: D⁻¹AcD and DCD, X = D⁻¹X̃D⁻¹.
  for (int step = 0; step < options.max_refinement_steps; ++step) {
    if (!(result.nres > options.refinement_target) || !result.K.allFinite()) break;
    closed_loop();
    if (!stein.factor(Ac)) break;
    closed_loop_current = true;
    // From a non-stabilizing P the iteration does not converge to the stabilizing root.
    if (!(stein.spectral_radius() < 1)) break;
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < n; ++i) C(i, j) = Res(i, j) * (d(i) * d(j));
    }
    if (!stein.solve(C, &X)) break;
    double step_norm2 = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < n; ++i) {
        const double x = X(i, j) * (dinv(i) * dinv(j));
        PC(i, j) = result.P(i, j) + x;
        step_norm2 += x * x;
      }
    }
    symmetrize(PC);
    const double nres = residual.evaluate(A, B, Qsym, Rs, N, PC, &ResC, &KC, &AclC);
    if (!(nres < result.nres)) break;  // rejected
    result.P.swap(PC);
    result.K.swap(KC);
    Acl.swap(AclC);
    Res.swap(ResC);
    result.nres = nres;
    closed_loop_current = false;
    ++result.refinement_steps;
    // Newton converges quadratically: after a step at the rounding level of P the next one can
    // only move P by rounding errors.
    if (std::sqrt(step_norm2) <= 4 * kEps * result.P.norm()) break;
  }
}

// Runs after a refusal that a missing stabilizability can explain, and names it: the PBH test
// rank [A − λI, B] < n for an eigenvalue λ of A with |λ| ≥ 1. Allocates (refusal path only).
void DareSolver::Impl::diagnose(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                const Eigen::Ref<const Eigen::MatrixXd>& B) {
  if (result.status != DareStatus::singular_u11 && result.status != DareStatus::not_stabilizing &&
      result.status != DareStatus::unit_circle_eigenvalues) {
    return;
  }
  // rank [A − λI, B] = rank [(A − λI)/‖A‖, B/‖B‖]: each block scaled to norm 1, so that a B small
  // against A (A = 1e16, B = 1) is not taken for a zero one; B = 0 leaves the block zero.
  const double a_scale = std::max(A.norm(), std::numeric_limits<double>::min());
  const double b_norm = B.norm();
  const double b_scale = b_norm > 0 ? 1 / b_norm : 0.0;
  Eigen::EigenSolver<Eigen::MatrixXd> eig(A, false);
  if (eig.info() != Eigen::Success) return;
  Eigen::MatrixXcd M(n, n + m);
  for (Eigen::Index k = 0; k < n; ++k) {
    const std::complex<double> lambda = eig.eigenvalues()(k);
    if (std::abs(lambda) < 1 - 1e-8) continue;
    M.leftCols(n) = A.cast<std::complex<double>>();
    M.leftCols(n).diagonal().array() -= lambda;
    M.leftCols(n) /= a_scale;
    M.rightCols(m) = (b_scale * B).cast<std::complex<double>>();
    Eigen::JacobiSVD<Eigen::MatrixXcd> svd(M);
    const double sigma = svd.singularValues()(n - 1);
    if (sigma <= 1e-10) {
      const std::string previous = result.message;
      refuse(DareStatus::not_stabilizable,
             "(A, B) is not stabilizable: the mode %.6g%+.6gi of A (modulus %.6g) is uncontrollable "
             "(PBH: sigma_min[(A - lambda I)/||A||_F, B/||B||_F] = %.3g <= %.3g)",
             lambda.real(), lambda.imag(), std::abs(lambda), sigma, 1e-10);
      result.message += " [" + previous + "]";
      return;
    }
  }
}

}  // namespace bipedlqr

namespace bipedlqr {

// After a refusal of the method, or an inaccurate solution, on data whose scales lie too far
// apart for double precision: the scales are the cause and the method's refusal (kept in
// brackets) its symptom. The pencil holds A against the identity and the coupling √(‖Q̄‖₁ tr G),
// G = BR⁻¹Bᵀ; an ‖A‖₁ more than 1e12 above both leaves the closed-loop modes (of size 1/‖A‖ when
// the cost is O(1)) below the rounding of A: the scalar a = 1e15 (B = Q = R = 1) has its direct
// solution 6% off, a ≥ 1e16 a singular Z₁₁. A small A is not: its modes at 0 are a singular A's.
void DareSolver::Impl::blame_scaling(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                     const Eigen::Ref<const Eigen::MatrixXd>& B) {
  const DareStatus s = result.status;
  if (s != DareStatus::singular_u11 && s != DareStatus::unit_circle_eigenvalues && s != DareStatus::schur_failed &&
      s != DareStatus::not_stabilizing && s != DareStatus::success) {
    return;
  }
  const double a_norm = A.cwiseAbs().colwise().sum().maxCoeff();
  const double q_norm = Qbar.cwiseAbs().colwise().sum().maxCoeff();
  Eigen::MatrixXd BL = B;  // BL⁻ᵀ: tr G = ‖BL⁻ᵀ‖_F²
  riccati_internal::right_solve_lower_transposed(L, BL);
  const double g_trace = BL.squaredNorm();
  const double coupling = std::sqrt(q_norm) * std::sqrt(g_trace);
  const double reference = std::max(1.0, std::isfinite(coupling) ? coupling : 0.0);
  if (!(a_norm > 1e12 * reference)) return;
  const std::string symptom = result.message;
  refuse(DareStatus::badly_scaled,
         "the data are too badly scaled for double precision: ||A||_1 = %.3g against max(1, sqrt(||Q||_1 "
         "trace(B R^-1 B^T))) = %.3g (||Q||_1 = %.3g, trace(B R^-1 B^T) = %.3g; at most 1e12 apart)",
         a_norm, reference, q_norm, g_trace);
  result.message += " [" + symptom + "]";
}

}  // namespace bipedlqr
