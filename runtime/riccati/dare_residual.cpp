// The DARE residual in x87 long double (64-bit mantissa): every product and the solve with
// R + BᵀPB from the double inputs, so that nres measures the error of P and not of its evaluation,
// and Newton refinement can improve on the direct solution's rounding errors. It is evaluated in the
// closed-loop form AcᵀPAc − P + Q − NK − KᵀNᵀ + KᵀRK, whose terms are of the size of P, rather than
// AᵀPA − P − (AᵀPB + N)K + Q, whose first and third terms cancel (A = 1e15, B = Q = R = 1: both are
// 1e60 for P = 1e30, and long double rounds the difference of such terms to noise larger than P).
// Ac = A − BK cancels too (1e15 − 1e15 for Ac = 1e-15), so it is formed as (I + BR⁻¹BᵀP)⁻¹Ā,
// Ā = A − BR⁻¹Nᵀ: A − BS⁻¹(BᵀPA + Nᵀ) = Ā − BS⁻¹BᵀPĀ = (I + GP)⁻¹Ā by the push-through identity.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>

#include "runtime/riccati/dare_solver_impl.h"

namespace bipedlqr {
namespace dare_internal {

DareResidual::DareResidual(Eigen::Index n, Eigen::Index m)
    : n_(n),
      m_(m),
      A_(n, n),
      B_(n, m),
      P_(n, n),
      AtP_(n, n),
      APA_(n, n),
      PB_(n, m),
      W_(n, m),
      S_(m, m),
      F_(m, n),
      WF_(n, n),
      Ac_(n, n),
      T_(n, n),
      BRi_(n, m),
      lu_(m),
      lu_r_(m),
      lu_n_(n) {}

double DareResidual::evaluate(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                              const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                              const Eigen::Ref<const Eigen::MatrixXd>* N, const Eigen::Ref<const Eigen::MatrixXd>& P,
                              Eigen::MatrixXd* residual, Eigen::MatrixXd* K, Eigen::MatrixXd* Ac) {
  if (!P.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  A_ = A.cast<long double>();
  B_ = B.cast<long double>();
  P_ = P.cast<long double>();
  AtP_.noalias() = A_.transpose() * P_;
  APA_.noalias() = AtP_ * A_;
  PB_.noalias() = P_ * B_;
  // W = AᵀPB + N, S = R + BᵀPB, F = S⁻¹Wᵀ (the gain K).
  W_.noalias() = A_.transpose() * PB_;
  if (N != nullptr) W_ += N->cast<long double>();
  S_ = R.cast<long double>();
  S_.noalias() += B_.transpose() * PB_;
  lu_.compute(S_);
  const auto& U = lu_.matrixLU();
  for (Eigen::Index i = 0; i < m_; ++i) {
    if (U(i, i) == 0) {
      if (K != nullptr) K->setConstant(std::numeric_limits<double>::quiet_NaN());
      return std::numeric_limits<double>::infinity();
    }
  }
  F_ = lu_.solve(W_.transpose());
  // BR⁻¹ (R positive definite, rcond ≥ ε, checked by the solver; singular here: the direct form).
  lu_r_.compute(R.cast<long double>());
  bool r_regular = true;
  for (Eigen::Index i = 0; i < m_; ++i) r_regular = r_regular && lu_r_.matrixLU()(i, i) != 0;
  if (r_regular) {
    BRi_ = lu_r_.solve(B_.transpose()).transpose();  // BR⁻¹ (R = Rᵀ)
    // T = I + BR⁻¹BᵀP, Ac = T⁻¹Ā, Ā = A − BR⁻¹Nᵀ.
    T_.noalias() = BRi_ * PB_.transpose();
    T_.diagonal().array() += 1.0L;
    APA_ = A_;
    if (N != nullptr) APA_.noalias() -= BRi_ * N->transpose().cast<long double>();
    lu_n_.compute(T_);
    Ac_ = lu_n_.solve(APA_);
    if (!Ac_.allFinite()) r_regular = false;
  }
  // The direct A − BK has an absolute error ~ε(‖A‖ + ‖B‖‖K‖), the solve a relative one ~ε/rcond(T):
  // cheap control (R = 1e-12, CAREX 2.2) makes T ill-conditioned and the difference accurate, a large
  // A against a fast closed loop the reverse. The smaller bound is taken.
  if (r_regular) {
    const long double ac_norm = Ac_.norm();
    const long double direct = (A_.norm() + B_.norm() * F_.norm()) / std::max(ac_norm, LDBL_MIN);
    if (direct * lu_n_.rcond() < 1) r_regular = false;
  }
  if (!r_regular) {
    Ac_ = A_;
    Ac_.noalias() -= B_ * F_;
  }
  // Res = AcᵀPAc − P + Q − NK − KᵀNᵀ + KᵀRK: APA_ = AcᵀPAc, WF_ = KᵀRK, AtP_ = NK.
  AtP_.noalias() = P_ * Ac_;
  APA_.noalias() = Ac_.transpose() * AtP_;
  W_.noalias() = F_.transpose() * R.cast<long double>();
  WF_.noalias() = W_ * F_;
  if (N != nullptr) {
    AtP_.noalias() = N->cast<long double>() * F_;
  } else {
    AtP_.setZero();
  }
  long double q_norm = 0, res_norm = 0, nk_norm = 0;
  for (Eigen::Index j = 0; j < n_; ++j) {
    for (Eigen::Index i = 0; i < n_; ++i) {
      const long double q = Q(i, j);
      q_norm += q * q;
      nk_norm += AtP_(i, j) * AtP_(i, j);
    }
  }
  // T_ holds Res (T_ is free after the solve).
  for (Eigen::Index j = 0; j < n_; ++j) {
    for (Eigen::Index i = 0; i < n_; ++i) {
      const long double r =
          APA_(i, j) - P_(i, j) + static_cast<long double>(Q(i, j)) - AtP_(i, j) - AtP_(j, i) + WF_(i, j);
      T_(i, j) = r;
      res_norm += r * r;
    }
  }
  if (residual != nullptr) *residual = T_.cast<double>();
  if (K != nullptr) *K = F_.cast<double>();
  if (Ac != nullptr) *Ac = Ac_.cast<double>();
  const long double denominator = std::sqrt(q_norm) + APA_.norm() + P_.norm() + WF_.norm() + 2 * std::sqrt(nk_norm);
  if (denominator == 0) return res_norm == 0 ? 0.0 : std::numeric_limits<double>::infinity();
  return static_cast<double>(std::sqrt(res_norm) / denominator);
}

}  // namespace dare_internal
}  // namespace bipedlqr
