// Internal: thin, allocation-free wrappers over CBLAS and LAPACKE for column-major Eigen
// storage. Not part of the public API of bipedlqr_riccati.
#pragma once

#include <cmath>

#include <cblas.h>
#include <lapacke.h>
#include <Eigen/Core>

namespace bipedlqr {
namespace riccati_internal {

using ConstMatrixRef = Eigen::Ref<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
using MatrixRef = Eigen::Ref<Eigen::MatrixXd, 0, Eigen::OuterStride<>>;

inline int ld(const ConstMatrixRef& X) { return static_cast<int>(X.outerStride() > 0 ? X.outerStride() : 1); }
inline int ld(const MatrixRef& X) { return static_cast<int>(X.outerStride() > 0 ? X.outerStride() : 1); }
inline int to_int(Eigen::Index i) { return static_cast<int>(i); }

/// C = alpha op(A) op(B) + beta C.
inline void gemm(bool trans_a, bool trans_b, double alpha, const ConstMatrixRef& A, const ConstMatrixRef& B,
                 double beta, MatrixRef C) {
  const Eigen::Index k = trans_a ? A.rows() : A.cols();
  if (C.rows() == 0 || C.cols() == 0) return;
  cblas_dgemm(CblasColMajor, trans_a ? CblasTrans : CblasNoTrans, trans_b ? CblasTrans : CblasNoTrans, to_int(C.rows()),
              to_int(C.cols()), to_int(k), alpha, A.data(), ld(A), B.data(), ld(B), beta, C.data(), ld(C));
}

/// Up to this size in every dimension the helpers below run plain loops (the reference BLAS /
/// LAPACK algorithms): at the biped's size a call into OpenBLAS costs more than its arithmetic.
constexpr Eigen::Index kSmallSize = 32;

/// C = alpha A Aᵀ + beta C, both triangles of C written.
inline void syrk_full(double alpha, const ConstMatrixRef& A, double beta, MatrixRef C) {
  const Eigen::Index n = C.rows(), k = A.cols();
  if (n <= kSmallSize && k <= kSmallSize) {
    // The reference dsyrk ('L', 'N'): the lower triangle column by column.
    for (Eigen::Index j = 0; j < n; ++j) {
      if (beta == 0) {
        for (Eigen::Index i = j; i < n; ++i) C(i, j) = 0;
      } else if (beta != 1) {
        for (Eigen::Index i = j; i < n; ++i) C(i, j) *= beta;
      }
      for (Eigen::Index l = 0; l < k; ++l) {
        if (A(j, l) == 0) continue;
        const double t = alpha * A(j, l);
        for (Eigen::Index i = j; i < n; ++i) C(i, j) += t * A(i, l);
      }
    }
  } else {
    cblas_dsyrk(CblasColMajor, CblasLower, CblasNoTrans, to_int(n), to_int(k), alpha, A.data(), ld(A), beta, C.data(),
                ld(C));
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < j; ++i) C(i, j) = C(j, i);
  }
}

/// X ← X L⁻ᵀ, L lower triangular (the Cholesky factor of R = LLᵀ).
inline void right_solve_lower_transposed(const ConstMatrixRef& L, MatrixRef X) {
  const Eigen::Index m = X.rows(), n = X.cols();
  if (m == 0) return;
  if (m <= kSmallSize && n <= kSmallSize) {
    // The reference dtrsm ('R', 'L', 'T', 'N').
    for (Eigen::Index k = 0; k < n; ++k) {
      const double t = 1 / L(k, k);
      for (Eigen::Index i = 0; i < m; ++i) X(i, k) *= t;
      for (Eigen::Index j = k + 1; j < n; ++j) {
        const double l = L(j, k);
        if (l == 0) continue;
        for (Eigen::Index i = 0; i < m; ++i) X(i, j) -= l * X(i, k);
      }
    }
    return;
  }
  cblas_dtrsm(CblasColMajor, CblasRight, CblasLower, CblasTrans, CblasNonUnit, to_int(m), to_int(n), 1.0, L.data(),
              ld(L), X.data(), ld(X));
}

/// A = LLᵀ in the lower triangle of A (the strict upper triangle is not referenced). Returns
/// LAPACK dpotrf's INFO: 0, or the order j > 0 of the first leading minor that is not positive
/// definite.
inline int cholesky_lower(MatrixRef A) {
  const Eigen::Index n = A.rows();
  if (n > kSmallSize) return LAPACKE_dpotrf_work(LAPACK_COL_MAJOR, 'L', to_int(n), A.data(), ld(A));
  // The reference dpotf2 ('L').
  for (Eigen::Index j = 0; j < n; ++j) {
    double ajj = A(j, j);
    for (Eigen::Index k = 0; k < j; ++k) ajj -= A(j, k) * A(j, k);
    if (!(ajj > 0)) {
      A(j, j) = ajj;
      return static_cast<int>(j + 1);
    }
    ajj = std::sqrt(ajj);
    A(j, j) = ajj;
    for (Eigen::Index k = 0; k < j; ++k) {
      const double a = A(j, k);
      for (Eigen::Index i = j + 1; i < n; ++i) A(i, j) -= A(i, k) * a;
    }
    const double t = 1 / ajj;
    for (Eigen::Index i = j + 1; i < n; ++i) A(i, j) *= t;
  }
  return 0;
}

/// X ← (X + Xᵀ)/2 in place.
inline void symmetrize(MatrixRef X) {
  for (Eigen::Index j = 0; j < X.cols(); ++j) {
    for (Eigen::Index i = 0; i < j; ++i) {
      const double s = 0.5 * (X(i, j) + X(j, i));
      X(i, j) = s;
      X(j, i) = s;
    }
  }
}

/// LAPACK's optimal workspace size from a workspace query (the value in work[0]).
inline int query_size(double w) { return static_cast<int>(w) + 1; }

}  // namespace riccati_internal
}  // namespace bipedlqr
