// Internal to bipedlqr_riccati: the state of CareSolver (its Impl) and the helpers that the files
// implementing it share. One file per mechanism:
//   care.cpp             the public front: enum names, workspace sizing, input checks, compute()'s
//                        sequence, CareSolver and solve_care;
//   care_balance.cpp     symplectic balancing of the Hamiltonian or pencil, the state scaling;
//   care_spectrum.cpp    the stable half of a Hamiltonian spectrum and its distance from the axis;
//   care_hamiltonian.cpp Laub's Schur method on the 2n×2n Hamiltonian (dgees, dtrsen);
//   care_pencil.cpp      the extended (2n+m) pencil, compressed by QR, and QZ (dgges, dtgsen);
//   care_lu_rcond.cpp    P = U₂₁U₁₁⁻¹ by LU (written out for n ≤ 32) and the exact rconds;
//   care_refine.cpp      Newton–Kleinman refinement, the reported closed-loop eigenvalues, and the
//                        stabilizability diagnosis of a refusal.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "runtime/riccati/blas_lapack.h"
#include "runtime/riccati/care.h"
#include "runtime/riccati/care_residual.h"
#include "runtime/riccati/lyapunov.h"

namespace bipedlqr {
namespace care_internal {

using riccati_internal::ConstMatrixRef;

constexpr double kEps = std::numeric_limits<double>::epsilon();
// The reported closed-loop eigenvalues are exact for a matrix within this relative Frobenius
// distance of the returned A − BK (see CareResult::closed_loop_eigenvalues).
constexpr double kEigenvalueBackwardError = 1e-10;
// Up to this size the 1-norm reciprocal condition numbers of R and U₁₁ are computed exactly from
// the inverse, which at the biped's size costs less than LAPACK's estimators (dpocon, dgecon).
constexpr Eigen::Index kExactRcondMax = 32;
// Relative mismatch of Σλᵢ and trace(A − BK) above which the Hamiltonian's eigenvalues are not
// trusted as the closed loop's (see check_closed_loop).
constexpr double kTraceTolerance = 1e-6;

// Marks in `select` the half of the 2n eigenvalues re + i·im with the smallest real parts,
// which for a Hamiltonian spectrum (symmetric about the imaginary axis) is the stable half, also
// when rounding has moved eigenvalues near the axis to the wrong side. `order` is workspace
// (2n). Returns false if the cut would split a complex-conjugate pair.
bool select_smallest_half(const Eigen::VectorXd& re, const Eigen::VectorXd& im, Eigen::VectorXi& order,
                          Eigen::Matrix<lapack_logical, Eigen::Dynamic, 1>& select);

inline double norm1(const ConstMatrixRef& X) {
  double best = 0;
  for (Eigen::Index j = 0; j < X.cols(); ++j) {
    double s = 0;
    for (Eigen::Index i = 0; i < X.rows(); ++i) s += std::abs(X(i, j));
    best = std::max(best, s);
  }
  return best;
}

// Power-of-2 exponent nearest to log2(x) / 2 (x > 0), so that 2^k ≈ √x.
inline int half_log2(double x) { return static_cast<int>(std::lround(0.5 * std::log2(x))); }

}  // namespace care_internal

// The state of one CareSolver: options, the last result and every workspace, sized once in the
// constructor (care.cpp) so that compute() does not allocate.
struct CareSolver::Impl {
  using ConstMatrixRef = riccati_internal::ConstMatrixRef;

  Impl(Eigen::Index n, Eigen::Index m, const CareOptions& options);

  void compute(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
               const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
               const Eigen::Ref<const Eigen::MatrixXd>* N);

  bool refuse(CareStatus status, const char* format, ...);
  /// One method from the direct solution to a stabilizing, refined P; false with the refusal set.
  bool attempt(CareMethod method, const Eigen::Ref<const Eigen::MatrixXd>& A,
               const Eigen::Ref<const Eigen::MatrixXd>& B, const Eigen::Ref<const Eigen::MatrixXd>* N);
  bool solve_hamiltonian();
  bool solve_pencil(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                    const Eigen::Ref<const Eigen::MatrixXd>* N);
  void balance_from(Eigen::Index size);
  bool recover_p(const ConstMatrixRef& U, double rho);
  double reciprocal_condition_r(double rnorm);
  bool check_axis_distance(const Eigen::VectorXd& re, const Eigen::VectorXd& im, double hnorm, const char* what);
  void refine(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
              const Eigen::Ref<const Eigen::MatrixXd>& Nr);
  void assess_accuracy(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B);
  void diagnose(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B);
  void check_closed_loop(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B);
  void factor_closed_loop(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B);
  void scale_similar(Eigen::MatrixXd& M) const;
  bool measure_scales(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B);
  void blame_scaling();
  void copy_lyapunov_eigenvalues();

  Eigen::Index n, m;
  CareOptions options;
  CareResult result;

  // Symmetrized weights, R's Cholesky factor, and the R⁻¹-free data of the Hamiltonian.
  Eigen::MatrixXd Qs, Rs, L, Bh, Nh, Abar, Qbar, G, Nzero;
  bool has_n = false;
  // The reported eigenvalues come from a Schur form of the current A − BK (not the Hamiltonian).
  bool closed_loop_current = false;
  // State scaling x = D x̃ (powers of 2, so exact) and the scaled data.
  Eigen::VectorXd d, dinv;
  bool scaled = false;
  Eigen::MatrixXd At, Bt, Qt, Nt, Rt, Gt;
  // Balancing and the Hamiltonian.
  Eigen::MatrixXd Mbal, H, U;
  Eigen::VectorXd bal_scale, row_sum, col_sum, wr, wi;
  // Extended pencil, its QR compression and QZ.
  Eigen::MatrixXd X2, Wq, Hc, Jc, Z;
  Eigen::VectorXd tau, alphar, alphai, beta;
  // P = U₂₁U₁₁⁻¹.
  Eigen::MatrixXd LU, Xt, Inv;
  Eigen::VectorXi ipiv, iwork;
  Eigen::Matrix<lapack_logical, Eigen::Dynamic, 1> bwork, select;
  Eigen::VectorXi order, iwork2;
  Eigen::VectorXd lambda_re;
  Eigen::VectorXd work, evals;
  // Residual and refinement.
  CareResidual residual;
  LyapunovSolver lyapunov;
  Eigen::MatrixXd Res, ResC, PC, KC, Ac, C, X;
  // ‖A‖₁, ‖Q̄‖₁ and trace(G) = ‖B̂‖_F² of the last compute(), and whether they lie too far apart
  // for double precision (see CareStatus::badly_scaled).
  double a_norm = 0, q_norm = 0, g_trace = 0;
  bool scales_apart = false;
  // The denominator of nres at result.P, for nres_floor.
  double nres_denominator = 0;
  char buffer[512];
};

}  // namespace bipedlqr
