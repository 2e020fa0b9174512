#include "runtime/riccati/lyapunov.h"

#include <algorithm>
#include <limits>
#include <string>

#include "runtime/common/error.h"
#include "runtime/riccati/blas_lapack.h"

namespace bipedlqr {

using riccati_internal::gemm;
using riccati_internal::to_int;

LyapunovSolver::LyapunovSolver(Eigen::Index n)
    : n_(n), T_(n, n), Z_(n, n), W_(n, n), Y_(n, n), wr_(n), wi_(n), bwork_(n) {
  if (n < 1) throw InvalidArgument("LyapunovSolver: n must be positive, got " + std::to_string(n));
  double query = 0;
  int sdim = 0;
  LAPACKE_dgees_work(LAPACK_COL_MAJOR, 'V', 'N', nullptr, to_int(n), T_.data(), to_int(n), &sdim, wr_.data(),
                     wi_.data(), Z_.data(), to_int(n), &query, -1, bwork_.data());
  work_.resize(std::max(riccati_internal::query_size(query), to_int(3 * n)));
}

LyapunovSolver::Status LyapunovSolver::factor(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  if (A.rows() != n_ || A.cols() != n_) {
    throw InvalidArgument("LyapunovSolver::factor: A is " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()) +
                          ", expected " + std::to_string(n_) + "x" + std::to_string(n_));
  }
  factored_ = false;
  T_ = A;
  int sdim = 0;
  const int info =
      LAPACKE_dgees_work(LAPACK_COL_MAJOR, 'V', 'N', nullptr, to_int(n_), T_.data(), to_int(n_), &sdim, wr_.data(),
                         wi_.data(), Z_.data(), to_int(n_), work_.data(), to_int(work_.size()), bwork_.data());
  if (info != 0) return Status::schur_failed;
  factored_ = true;
  return Status::success;
}

LyapunovSolver::Status LyapunovSolver::solve(const Eigen::Ref<const Eigen::MatrixXd>& C, Eigen::MatrixXd* X) {
  if (C.rows() != n_ || C.cols() != n_ || X == nullptr || X->rows() != n_ || X->cols() != n_) {
    throw InvalidArgument("LyapunovSolver::solve: C and X must be " + std::to_string(n_) + "x" + std::to_string(n_));
  }
  if (!factored_) return Status::not_factored;
  // Y = −Zᵀ C Z, from the symmetric part of C.
  for (Eigen::Index j = 0; j < n_; ++j) {
    for (Eigen::Index i = 0; i < n_; ++i) Y_(i, j) = 0.5 * (C(i, j) + C(j, i));
  }
  gemm(true, false, -1.0, Z_, Y_, 0.0, W_);
  gemm(false, false, 1.0, W_, Z_, 0.0, Y_);
  double scale = 1;
  const int info = LAPACKE_dtrsyl_work(LAPACK_COL_MAJOR, 'T', 'N', 1, to_int(n_), to_int(n_), T_.data(), to_int(n_),
                                       T_.data(), to_int(n_), Y_.data(), to_int(n_), &scale);
  gemm(false, false, 1.0 / scale, Z_, Y_, 0.0, W_);
  gemm(false, true, 1.0, W_, Z_, 0.0, *X);
  riccati_internal::symmetrize(*X);
  return info == 0 ? Status::success : Status::nearly_singular;
}

double LyapunovSolver::spectral_abscissa() const {
  return factored_ ? wr_.maxCoeff() : std::numeric_limits<double>::quiet_NaN();
}

Eigen::MatrixXd solve_lyapunov(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& C) {
  if (A.rows() != A.cols() || C.rows() != A.rows() || C.cols() != A.cols() || A.rows() < 1) {
    throw InvalidArgument("solve_lyapunov: A must be square and nonempty and C of its size");
  }
  LyapunovSolver solver(A.rows());
  if (solver.factor(A) != LyapunovSolver::Status::success) {
    throw NoSolution("solve_lyapunov: the real Schur form of A did not converge");
  }
  Eigen::MatrixXd X(A.rows(), A.cols());
  if (solver.solve(C, &X) != LyapunovSolver::Status::success) {
    throw NoSolution("solve_lyapunov: the equation is nearly singular (λi(A) + λj(A) ≈ 0 for some i, j)");
  }
  return X;
}

}  // namespace bipedlqr
