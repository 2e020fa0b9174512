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

const double* column(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::Index j) {
  return X.data() + j * X.outerStride();
}

// [lo, hi): the span of the nonzero entries of x (empty: lo = hi = 0).
void nonzero_span(const double* x, Eigen::Index n, int* lo, int* hi) {
  Eigen::Index first = 0, last = n;
  while (first < n && x[first] == 0) ++first;
  while (last > first && x[last - 1] == 0) --last;
  *lo = static_cast<int>(first == n ? 0 : first);
  *hi = static_cast<int>(first == n ? 0 : last);
}

// x·y over n entries accumulated in long double, with four independent accumulators to hide the
// x87 add latency.
template <typename T>
ld dot(const T* x, const T* y, Eigen::Index n) {
  ld s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  Eigen::Index k = 0;
  for (; k + 4 <= n; k += 4) {
    s0 += static_cast<ld>(x[k]) * y[k];
    s1 += static_cast<ld>(x[k + 1]) * y[k + 1];
    s2 += static_cast<ld>(x[k + 2]) * y[k + 2];
    s3 += static_cast<ld>(x[k + 3]) * y[k + 3];
  }
  for (; k < n; ++k) s0 += static_cast<ld>(x[k]) * y[k];
  return (s0 + s1) + (s2 + s3);
}

}  // namespace

CareResidual::CareResidual(Eigen::Index n, Eigen::Index m)
    : n_(n),
      m_(m),
      P_(n, n),
      W_(m, n),
      F_(m, n),
      R_(m, m),
      S_(n, n),
      M_(n, n),
      a_lo_(n),
      a_hi_(n),
      b_lo_(m),
      b_hi_(m) {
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
                              const Eigen::Ref<const Eigen::MatrixXd>& P, Eigen::MatrixXd* residual,
                              Eigen::MatrixXd* K) {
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

  // Every product is a dot product of two contiguous columns accumulated in long double, so the
  // accumulators stay in x87 registers and the double operands load cheaply. P_ holds Pᵀ; for a
  // symmetric P (the usual case) P itself serves, and AᵀP = (PA)ᵀ.
  bool symmetric = true;
  for (Eigen::Index j = 0; j < n && symmetric; ++j) {
    for (Eigen::Index i = 0; i < j; ++i) {
      if (P(i, j) != P(j, i)) {
        symmetric = false;
        break;
      }
    }
  }
  if (!symmetric) P_ = P.transpose();
  const auto column_of_pt = [&](Eigen::Index i) { return symmetric ? column(P, i) : &P_(0, i); };

  // The dot products run over the nonzero span of each column of A and B: state-space models
  // of mechanical systems are half zeros (A = [0 I; × ×], B = [0; ×]).
  for (Eigen::Index j = 0; j < n; ++j) nonzero_span(column(A, j), n, &a_lo_(j), &a_hi_(j));
  for (Eigen::Index j = 0; j < m; ++j) nonzero_span(column(B, j), n, &b_lo_(j), &b_hi_(j));

  // M = AᵀP + PA, with (PA)(i, j) = Pᵀ(:, i)·A(:, j).
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Index lo = a_lo_(j), len = a_hi_(j) - lo;
    const double* a = column(A, j) + lo;
    for (Eigen::Index i = 0; i < n; ++i) M_(i, j) = dot(column_of_pt(i) + lo, a, len);
  }
  if (!symmetric) {
    // (AᵀP)(i, j) = A(:, i)·P(:, j).
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Index lo = a_lo_(i), len = a_hi_(i) - lo;
        M_(i, j) += dot(column(A, i) + lo, column(P, j) + lo, len);
      }
    }
  }

  // Wᵀ = (PB + N)ᵀ, (PB)(i, j) = Pᵀ(:, i)·B(:, j).
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) {
      const Eigen::Index lo = b_lo_(j), len = b_hi_(j) - lo;
      W_(j, i) = dot(column_of_pt(i) + lo, column(B, j) + lo, len) +
                 (has_n ? static_cast<ld>(N(i, j)) : 0);
    }
  }

  // F = R⁻¹Wᵀ by Gaussian elimination with partial pivoting.
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index i = 0; i < m; ++i) R_(i, j) = R(i, j);
  }
  F_ = W_;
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
  for (Eigen::Index i = 0; i < m; ++i) R_(i, i) = 1 / R_(i, i);  // multiply, not divide, below
  for (Eigen::Index j = 0; j < n; ++j) {
    ld* f = &F_(0, j);
    for (Eigen::Index i = m - 1; i >= 0; --i) {
      ld s = f[i];
      for (Eigen::Index k = i + 1; k < m; ++k) s -= R_(i, k) * f[k];
      f[i] = s * R_(i, i);
    }
  }

  // S = W F = (PB + N) R⁻¹ (BᵀP + Nᵀ), S(i, j) = Wᵀ(:, i)·F(:, j). With a symmetric P, M and S
  // are symmetric and one pass over the upper triangle gives both residual entries (i, j), (j, i).
  ld res2 = 0, q2 = 0, m2 = 0, s2 = 0;
  const auto store = [residual](Eigen::Index i, Eigen::Index j, ld r) {
    if (residual != nullptr) (*residual)(i, j) = static_cast<double>(r);
  };
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Index rows = symmetric ? j + 1 : n;
    for (Eigen::Index i = 0; i < rows; ++i) S_(i, j) = dot(&W_(0, i), &F_(0, j), m);
  }
  if (symmetric) {
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i <= j; ++i) {
        const ld sij = S_(i, j);
        if (i == j) {
          const ld t = 2 * M_(j, j), q = Q(j, j), r = t - sij + q;
          res2 += r * r;
          q2 += q * q;
          m2 += t * t;
          s2 += sij * sij;
          store(j, j, r);
        } else {
          const ld t = M_(i, j) + M_(j, i), qij = Q(i, j), qji = Q(j, i);
          const ld rij = t - sij + qij, rji = t - sij + qji;
          res2 += rij * rij + rji * rji;
          q2 += qij * qij + qji * qji;
          m2 += 2 * t * t;
          s2 += 2 * sij * sij;
          store(i, j, rij);
          store(j, i, rji);
        }
      }
    }
  } else {
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < n; ++i) {
        const ld sij = S_(i, j), q = Q(i, j);
        const ld r = M_(i, j) - sij + q;
        res2 += r * r;
        q2 += q * q;
        m2 += M_(i, j) * M_(i, j);
        s2 += sij * sij;
        store(i, j, r);
      }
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
