// The DARE residual in x87 long double (64-bit mantissa): every product and the solve with
// R + BᵀPB from the double inputs, so that nres measures the error of P and not of its evaluation,
// and Newton refinement can improve on the direct solution's rounding errors.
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
      lu_(m) {}

double DareResidual::evaluate(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                              const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                              const Eigen::Ref<const Eigen::MatrixXd>* N, const Eigen::Ref<const Eigen::MatrixXd>& P,
                              Eigen::MatrixXd* residual, Eigen::MatrixXd* K) {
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
  WF_.noalias() = W_ * F_;
  // AtP_ now holds Res = AᵀPA − P − WF + Q.
  long double q_norm = 0, res_norm = 0;
  for (Eigen::Index j = 0; j < n_; ++j) {
    for (Eigen::Index i = 0; i < n_; ++i) {
      const long double q = Q(i, j);
      q_norm += q * q;
      const long double r = APA_(i, j) - P_(i, j) - WF_(i, j) + q;
      AtP_(i, j) = r;
      res_norm += r * r;
    }
  }
  if (residual != nullptr) *residual = AtP_.cast<double>();
  if (K != nullptr) *K = F_.cast<double>();
  const long double denominator = std::sqrt(q_norm) + APA_.norm() + P_.norm() + WF_.norm();
  if (denominator == 0) return res_norm == 0 ? 0.0 : std::numeric_limits<double>::infinity();
  return static_cast<double>(std::sqrt(res_norm) / denominator);
}

}  // namespace dare_internal
}  // namespace bipedlqr
