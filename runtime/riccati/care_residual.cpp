#include "runtime/riccati/care_residual.h"

#include <cmath>
#include <limits>
#include <string>

#include "runtime/common/error.h"

namespace bipedlqr {
namespace {

using ld = long double;

void check_size(const char* name, const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::Index rows,
                Eigen::Index cols) {
  if (X.rows() != rows || X.cols() != cols) {
    throw InvalidArgument("CareResidual::evaluate: " + std::string(name) + " is " +
                          std::to_string(X.rows()) + "x" + std::to_string(X.cols()) +
                          ", expected " + std::to_string(rows) + "x" + std::to_string(cols));
  }
}

}  // namespace

CareResidual::CareResidual(Eigen::Index n, Eigen::Index m)
    : n_(n), m_(m), P_(n, n), W_(n, m), F_(m, n), R_(m, m), S_(n, n), M_(n, n) {
  if (n < 1 || m < 1) {
    throw InvalidArgument("CareResidual: n and m must be positive, got n = " + std::to_string(n) +
                          ", m = " + std::to_string(m));
  }
}

double CareResidual::evaluate(const Eigen::Ref<const Eigen::MatrixXd>& A,
                              const Eigen::Ref<const Eigen::MatrixXd>& B,
                              const Eigen::Ref<const Eigen::MatrixXd>& Q,
                              const Eigen::Ref<const Eigen::MatrixXd>& R,
                              const Eigen::Ref<const Eigen::MatrixXd>& N,
                              const Eigen::Ref<const Eigen::MatrixXd>& P,
                              Eigen::MatrixXd* residual, Eigen::MatrixXd* K) {
  const Eigen::Index n = n_, m = m_;
  check_size("A", A, n, n);
  check_size("B", B, n, m);
  check_size("Q", Q, n, n);
  check_size("R", R, m, m);
  const bool has_n = N.size() != 0;
  if (has_n) check_size("N", N, n, m);
  check_size("P", P, n, n);
  if (residual != nullptr && (residual->rows() != n || residual->cols() != n)) {
    throw InvalidArgument("CareResidual::evaluate: residual output must be n x n");
  }
  if (K != nullptr && (K->rows() != m || K->cols() != n)) {
    throw InvalidArgument("CareResidual::evaluate: K output must be m x n");
  }
  if (!P.allFinite()) return std::numeric_limits<double>::quiet_NaN();

  bool symmetric = true;
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      P_(i, j) = P(i, j);
      if (i < j && P(i, j) != P(j, i)) symmetric = false;
    }
  }

  // M = AᵀP + PA. For a symmetric P, AᵀP = (PA)ᵀ and one product suffices.
  M_.setZero();
  for (Eigen::Index j = 0; j < n; ++j) {
    ld* mj = &M_(0, j);
    for (Eigen::Index k = 0; k < n; ++k) {
      const ld akj = A(k, j);
      if (akj == 0) continue;
      const ld* pk = &P_(0, k);
      for (Eigen::Index i = 0; i < n; ++i) mj[i] += pk[i] * akj;
    }
  }
  if (symmetric) {
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < j; ++i) {
        const ld s = M_(i, j) + M_(j, i);
        M_(i, j) = s;
        M_(j, i) = s;
      }
      M_(j, j) *= 2;
    }
  } else {
    for (Eigen::Index j = 0; j < n; ++j) {
      const ld* pj = &P_(0, j);
      for (Eigen::Index i = 0; i < n; ++i) {
        ld s = 0;
        for (Eigen::Index k = 0; k < n; ++k) s += static_cast<ld>(A(k, i)) * pj[k];
        M_(i, j) += s;
      }
    }
  }

  // W = PB + N.
  for (Eigen::Index j = 0; j < m; ++j) {
    ld* wj = &W_(0, j);
    for (Eigen::Index i = 0; i < n; ++i) wj[i] = has_n ? static_cast<ld>(N(i, j)) : 0;
    for (Eigen::Index k = 0; k < n; ++k) {
      const ld bkj = B(k, j);
      if (bkj == 0) continue;
      const ld* pk = &P_(0, k);
      for (Eigen::Index i = 0; i < n; ++i) wj[i] += pk[i] * bkj;
    }
  }

  // F = R⁻¹Wᵀ by Gaussian elimination with partial pivoting.
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index i = 0; i < m; ++i) R_(i, j) = R(i, j);
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < m; ++i) F_(i, j) = W_(j, i);
  }
  for (Eigen::Index k = 0; k < m; ++k) {
    Eigen::Index p = k;
    for (Eigen::Index i = k + 1; i < m; ++i) {
      if (std::fabs(R_(i, k)) > std::fabs(R_(p, k))) p = i;
    }
    if (R_(p, k) == 0) return std::numeric_limits<double>::infinity();
    if (p != k) {
      R_.row(k).swap(R_.row(p));
      F_.row(k).swap(F_.row(p));
    }
    for (Eigen::Index i = k + 1; i < m; ++i) {
      const ld l = R_(i, k) / R_(k, k);
      if (l == 0) continue;
      for (Eigen::Index j = k + 1; j < m; ++j) R_(i, j) -= l * R_(k, j);
      for (Eigen::Index j = 0; j < n; ++j) F_(i, j) -= l * F_(k, j);
    }
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = m - 1; i >= 0; --i) {
      ld s = F_(i, j);
      for (Eigen::Index k = i + 1; k < m; ++k) s -= R_(i, k) * F_(k, j);
      F_(i, j) = s / R_(i, i);
    }
  }

  // S = W F = (PB + N) R⁻¹ (BᵀP + Nᵀ).
  S_.setZero();
  for (Eigen::Index j = 0; j < n; ++j) {
    ld* sj = &S_(0, j);
    for (Eigen::Index k = 0; k < m; ++k) {
      const ld fkj = F_(k, j);
      const ld* wk = &W_(0, k);
      for (Eigen::Index i = 0; i < n; ++i) sj[i] += wk[i] * fkj;
    }
  }

  ld res2 = 0, q2 = 0, m2 = 0, s2 = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const ld q = Q(i, j);
      const ld r = M_(i, j) - S_(i, j) + q;
      res2 += r * r;
      q2 += q * q;
      m2 += M_(i, j) * M_(i, j);
      s2 += S_(i, j) * S_(i, j);
      if (residual != nullptr) (*residual)(i, j) = static_cast<double>(r);
    }
  }
  if (K != nullptr) {
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < m; ++i) (*K)(i, j) = static_cast<double>(F_(i, j));
    }
  }
  const ld denominator = std::sqrt(q2) + std::sqrt(m2) + std::sqrt(s2);
  if (denominator == 0) return res2 == 0 ? 0.0 : std::numeric_limits<double>::infinity();
  return static_cast<double>(std::sqrt(res2) / denominator);
}

double care_relative_residual(const Eigen::Ref<const Eigen::MatrixXd>& A,
                              const Eigen::Ref<const Eigen::MatrixXd>& B,
                              const Eigen::Ref<const Eigen::MatrixXd>& Q,
                              const Eigen::Ref<const Eigen::MatrixXd>& R,
                              const Eigen::Ref<const Eigen::MatrixXd>& P) {
  return care_relative_residual(A, B, Q, R, Eigen::MatrixXd(), P);
}

double care_relative_residual(const Eigen::Ref<const Eigen::MatrixXd>& A,
                              const Eigen::Ref<const Eigen::MatrixXd>& B,
                              const Eigen::Ref<const Eigen::MatrixXd>& Q,
                              const Eigen::Ref<const Eigen::MatrixXd>& R,
                              const Eigen::Ref<const Eigen::MatrixXd>& N,
                              const Eigen::Ref<const Eigen::MatrixXd>& P) {
  CareResidual residual(A.rows(), B.cols());
  return residual.evaluate(A, B, Q, R, N, P);
}

}  // namespace bipedlqr
