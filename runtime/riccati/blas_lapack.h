// Internal: thin, allocation-free wrappers over CBLAS and LAPACKE for column-major Eigen
// storage. Not part of the public API of bipedlqr_riccati.
#pragma once

#include <Eigen/Core>
#include <cblas.h>
#include <lapacke.h>

namespace bipedlqr {
namespace riccati_internal {

using ConstMatrixRef = Eigen::Ref<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
using MatrixRef = Eigen::Ref<Eigen::MatrixXd, 0, Eigen::OuterStride<>>;

inline int ld(const ConstMatrixRef& X) {
  return static_cast<int>(X.outerStride() > 0 ? X.outerStride() : 1);
}
inline int ld(const MatrixRef& X) {
  return static_cast<int>(X.outerStride() > 0 ? X.outerStride() : 1);
}
inline int to_int(Eigen::Index i) { return static_cast<int>(i); }

/// C = alpha op(A) op(B) + beta C.
inline void gemm(bool trans_a, bool trans_b, double alpha, const ConstMatrixRef& A,
                 const ConstMatrixRef& B, double beta, MatrixRef C) {
  const Eigen::Index k = trans_a ? A.rows() : A.cols();
  if (C.rows() == 0 || C.cols() == 0) return;
  cblas_dgemm(CblasColMajor, trans_a ? CblasTrans : CblasNoTrans,
              trans_b ? CblasTrans : CblasNoTrans, to_int(C.rows()), to_int(C.cols()), to_int(k),
              alpha, A.data(), ld(A), B.data(), ld(B), beta, C.data(), ld(C));
}

/// C = alpha A Aᵀ + beta C, both triangles of C written.
inline void syrk_full(double alpha, const ConstMatrixRef& A, double beta, MatrixRef C) {
  const Eigen::Index n = C.rows();
  cblas_dsyrk(CblasColMajor, CblasLower, CblasNoTrans, to_int(n), to_int(A.cols()), alpha, A.data(),
              ld(A), beta, C.data(), ld(C));
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < j; ++i) C(i, j) = C(j, i);
  }
}

/// X ← X L⁻ᵀ, L lower triangular (the Cholesky factor of R = LLᵀ).
inline void right_solve_lower_transposed(const ConstMatrixRef& L, MatrixRef X) {
  if (X.rows() == 0) return;
  cblas_dtrsm(CblasColMajor, CblasRight, CblasLower, CblasTrans, CblasNonUnit, to_int(X.rows()),
              to_int(X.cols()), 1.0, L.data(), ld(L), X.data(), ld(X));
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
