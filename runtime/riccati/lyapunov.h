// Continuous-time Lyapunov equation by the Bartels–Stewart method on a real Schur form.
#pragma once

#include <Eigen/Core>

namespace bipedlqr {

/// Solves the continuous-time Lyapunov equation
///
///     AᵀX + XA + C = 0,        A n×n, C = Cᵀ n×n, X = Xᵀ n×n,
///
/// by the Bartels–Stewart method: the real Schur form A = Z T Zᵀ (LAPACK dgees), then the
/// quasi-triangular Sylvester equation TᵀY + YT = −ZᵀCZ (LAPACK dtrsyl), X = Z Y Zᵀ
/// (Bartels & Stewart, Comm. ACM 15(9), 1972). The solution is unique iff λᵢ(A) + λⱼ(A) ≠ 0 for
/// all i, j, e.g. when A is Hurwitz; that is the case in Newton–Kleinman refinement of a Riccati
/// solution, where A is the closed-loop matrix.
///
/// factor() and solve() are split so that the eigenvalues of A are available before the solve.
/// All workspace is sized in the constructor: neither factor() nor solve() allocates.
/// Cost: about 25n³ flops for factor() (dgees), 5n³ for solve().
class LyapunovSolver {
 public:
  enum class Status {
    success,
    /// dgees did not converge (factor()).
    schur_failed,
    /// λᵢ + λⱼ ≈ 0 for some pair: dtrsyl perturbed the problem to solve it; X is unreliable.
    nearly_singular,
    /// factor() has not succeeded before solve().
    not_factored,
  };

  /// Sizes the workspace for n×n problems. Throws InvalidArgument if n < 1.
  explicit LyapunovSolver(Eigen::Index n);

  /// Computes the real Schur form of A (n×n). Throws InvalidArgument on a wrong size.
  Status factor(const Eigen::Ref<const Eigen::MatrixXd>& A);

  /// Solves AᵀX + XA + C = 0 for the A of the last successful factor(). C (n×n) is symmetrized
  /// first. X (n×n, preallocated by the caller) may not alias C. Throws InvalidArgument on
  /// wrong sizes.
  Status solve(const Eigen::Ref<const Eigen::MatrixXd>& C, Eigen::MatrixXd* X);

  /// Eigenvalues of the last factored A (real and imaginary parts, n each).
  const Eigen::VectorXd& eigenvalues_real() const { return wr_; }
  const Eigen::VectorXd& eigenvalues_imag() const { return wi_; }
  /// max Re λ(A) of the last factored A.
  double spectral_abscissa() const;

  Eigen::Index n() const { return n_; }

 private:
  Eigen::Index n_;
  bool factored_ = false;
  Eigen::MatrixXd T_, Z_, W_, Y_;
  Eigen::VectorXd wr_, wi_, work_;
  Eigen::Matrix<int, Eigen::Dynamic, 1> bwork_;
};

/// Convenience: solves AᵀX + XA + C = 0 and returns X. Allocates. Throws NoSolution if the
/// equation is (nearly) singular or the Schur form fails, InvalidArgument on wrong sizes.
Eigen::MatrixXd solve_lyapunov(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& C);

}  // namespace bipedlqr
