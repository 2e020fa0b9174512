// Reusable checks of a CARE/LQR solution (Drake's SolveCAREandVerify, extended), for the
// Riccati tests and for later tests on the linearized biped.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "runtime/riccati/care.h"

namespace bipedlqr::testing {

/// What the oracle demands of a solution.
struct OracleExpectations {
  /// nres (recomputed in long double by care_relative_residual) must be ≤ this.
  double max_nres = 1e-12;
  /// Require P ⪰ 0 (smallest eigenvalue ≥ −1e-10·‖P‖₂); off for indefinite-Q equations.
  bool positive_semidefinite = true;
  /// Require P ≻ 0 (Cholesky succeeds).
  bool positive_definite = false;
  /// Relative backward error allowed for each reported closed-loop eigenvalue as an eigenvalue
  /// of A − BK, when a refinement step was accepted (they are then eig(A − BK) itself) …
  double eigenvalue_backward_error = 1e-9;
  /// … and when none was: they are then the Hamiltonian's (pencil's) stable eigenvalues, equal
  /// to those of A − BK only up to the error of P (≈ √ε for CAREX 2.5).
  double direct_eigenvalue_backward_error = 1e-7;
};

/// Solves AᵀP + PA − (PB + N)R⁻¹(BᵀP + Nᵀ) + Q = 0 with CareSolver and checks, with doctest
/// CHECKs that name the failing property: status Success and an empty message; P = Pᵀ
/// (exactly: the solver symmetrizes); P ⪰ 0 (or ≻ 0); nres ≤ max_nres, and result.nres equal to
/// the independently recomputed one; K = R⁻¹(BᵀP + Nᵀ) (recomputed by an LDLT solve, to 1e-8
/// relative); A − BK Hurwitz by an independent eigen-decomposition (LAPACK dgeev); each
/// of result.closed_loop_eigenvalues an eigenvalue of A − BK to the relative backward error in
/// `expect` (inverse iteration), and their sum its trace.
/// Returns the result for further checks. N may be an empty (0×0) matrix for N = 0.
CareResult solve_care_and_verify(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                                 const Eigen::MatrixXd& R, const Eigen::MatrixXd& N = Eigen::MatrixXd(),
                                 const CareOptions& options = CareOptions(),
                                 const OracleExpectations& expect = OracleExpectations());

/// The γ-sweep of issue 4 on a system (A n×n, B n×m), e.g. the biped linearized at t = 0: for
/// every γ, the LQR with Q = I, R = γI solved with refinement (default options) passes the
/// oracle with nres ≤ max_nres; the Hamiltonian and the extended-pencil methods (both refined)
/// agree on P to `agreement` relative (Frobenius norm).
void verify_identity_weight_sweep(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const std::vector<double>& gammas,
                                  double max_nres = 1e-10, double agreement = 1e-8);

/// The rounding floor of nres at P measured, the check of care_nres_floor's model: `trials` times,
/// every entry P(i, j) = P(j, i) ≠ 0 moved by one ulp up or down (random signs from `seed`),
/// Res(P + δP) − Res(P) evaluated by CareResidual; returns √(mean ‖Res(P + δP) − Res(P)‖_F²) /
/// (12^½ · denominator), the rms change for errors of variance ulp²/12 (rounding) where the
/// residual is linear in δP, as it is at one ulp. N = 0. Allocates.
double measured_nres_floor(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                           const Eigen::MatrixXd& R, const Eigen::MatrixXd& P, int trials = 4, unsigned seed = 1);

/// The γ values of issue 4's biped test: 1, 1e-1, …, 1e-12.
std::vector<double> issue4_gammas();

}  // namespace bipedlqr::testing
