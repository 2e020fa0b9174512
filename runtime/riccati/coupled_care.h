// The coupled algebraic Riccati equations of a continuous-time Markov jump linear system (MJLS):
// the optimal mode-dependent state feedback when the plant jumps between modes i = 1…M at the
// rates of a generator matrix Λ = [λᵢⱼ] (Costa, Fragoso & Todorov, "Continuous-Time Markov Jump
// Linear Systems", Springer 2013, ch. 4–5).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "runtime/riccati/care.h"

namespace bipedlqr {

/// One mode of the jump system ẋ = Aᵢx + Bᵢu, cost ∫ xᵀQᵢx + uᵀRᵢu dt while in mode i. Every mode
/// has the same state dimension n; inputs may differ (mᵢ).
struct JumpMode {
  std::string name;  ///< for messages
  Eigen::MatrixXd A, B, Q, R;
};

struct CoupledCareOptions {
  /// The fixed-point iteration stops when every Pᵢ changed by at most this, relative (Frobenius).
  double tolerance = 1e-13;
  int max_iterations = 500;  ///< ≥ 1
  CareOptions care;          ///< for each mode's CARE
};

struct CoupledCareResult {
  std::vector<Eigen::MatrixXd> P;  ///< n×n, symmetric, per mode
  std::vector<Eigen::MatrixXd> K;  ///< Kᵢ = Rᵢ⁻¹BᵢᵀPᵢ (mᵢ×n): u = −Kᵢx in mode i
  int iterations = 0;              ///< sweeps over the modes
  double last_change = 0;          ///< the last sweep's largest relative change of a Pᵢ
  /// The relative residual of each coupled equation,
  /// ‖AᵢᵀPᵢ + PᵢAᵢ − PᵢBᵢRᵢ⁻¹BᵢᵀPᵢ + Qᵢ + Σⱼ λᵢⱼPⱼ‖_F divided by the sum of its terms' norms.
  std::vector<double> residual;
};

/// Throws InvalidArgument (the message starts with `who`) unless `rates` is a generator matrix:
/// square, finite, every off-diagonal entry ≥ 0 and every row summing to zero (to 1e-12 of its
/// largest entry).
void check_generator_matrix(const Eigen::MatrixXd& rates, std::string_view who);

/// Solves AᵢᵀPᵢ + PᵢAᵢ − PᵢBᵢRᵢ⁻¹BᵢᵀPᵢ + Qᵢ + Σⱼ λᵢⱼPⱼ = 0, i = 1…M, for the stabilizing
/// solutions by the Lyapunov-iteration fixed point: each sweep solves, mode after mode (Gauss–
/// Seidel: the newest Pⱼ), the CARE with Aᵢ + ½λᵢᵢI and Qᵢ + Σ_{j≠i} λᵢⱼPⱼ by the Schur method
/// (CareSolver), starting from Λ = 0 (each mode's own CARE). With Λ = 0 the result is each mode's
/// own CARE solution. Throws InvalidArgument for bad sizes, a non-generator Λ, M = 0 or bad
/// options; NoSolution (naming the mode and the sweep) when a mode's CARE has no stabilizing
/// solution, and when the iteration has not converged after max_iterations sweeps (with the last
/// change).
CoupledCareResult solve_coupled_care(const std::vector<JumpMode>& modes, const Eigen::MatrixXd& rates,
                                     const CoupledCareOptions& options = CoupledCareOptions());

}  // namespace bipedlqr
