// The KKT system of kkt_solver.h factorized by its block structure instead of by a general sparse
// LDLᵀ: eliminating the unknowns backwards in time, block by block, is the Riccati recursion, and
// every block is a small dense matrix (n×n, m×m). Same system, same solution; no index arrays, no
// symbolic analysis, fixed-size kernels for the biped's sizes — what an interior-point method's
// Newton steps want (Rao, Wright & Rawlings, JOTA 99(3), 1998; the structure HPIPM exploits).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "runtime/tvlqr/tracking_problem.h"

namespace bipedlqr::tvlqr {

/// Solves the system KktSolver solves (see kkt_solver.h: ½-weighted objective with the diagonal
/// input weights W and the linear input terms r an interior-point method adds) by the backward
/// recursion on its blocks:
///   S_k = R + W_k + B_kᵀP_{k+1}B_k (Cholesky),  K_k = S_k⁻¹B_kᵀP_{k+1}A_k,
///   P_k = Q + A_kᵀP_{k+1}A_k − K_kᵀS_kK_k,  P_N = P_final;
/// then per right-hand side p_k = A_kᵀw_k − K_kᵀh_k with w_k = P_{k+1}c_k + p_{k+1},
/// h_k = B_kᵀw_k + r_k, k_k = S_k⁻¹h_k; forward δu_k = −K_kδx_k − k_k; multipliers ν_k = −(P_kδx_k + p_k).
/// O(N(n³ + m³)) per factorization, O(N(n² + nm)) per solve; the factors' storage is allocated at
/// construction, the refinement's vectors at the first solve (the fixed sizes' kernels allocate
/// nothing else; other sizes' allocate their small temporaries per call).
/// Unlike the sparse LDLᵀ it needs no non-singular P_k (a zero terminal weight is fine).
class RiccatiKktSolver {
 public:
  /// For horizon N ≥ 1, n ≥ 1 states, m ≥ 1 inputs. Throws InvalidArgument for sizes < 1.
  RiccatiKktSolver(Eigen::Index horizon, Eigen::Index num_states, Eigen::Index num_inputs);

  /// Factorizes with the problem's data and input_weights (N·m non-negative entries added to the
  /// diagonal of R, stage-major; null: none). The problem must have the solver's sizes (throws
  /// InvalidArgument otherwise) and must have passed check_problem — this is an inner-loop call and
  /// does not repeat it. Throws NoSolution when an S_k is not positive definite (naming the knot).
  /// The problem must outlive the solves that follow.
  void factorize(const TrackingProblem& problem, const Eigen::VectorXd* input_weights = nullptr);
  /// As above with some inputs fixed (fixed_inputs: N·m flags, stage-major; nonzero = fixed): they
  /// are not unknowns but given values (solve_fixed's), the other inputs optimal given them — an
  /// active set's equality-constrained problem. The flags must outlive the solves that follow.
  void factorize(const TrackingProblem& problem, const std::vector<unsigned char>& fixed_inputs);

  /// Solves for δx_0 = dx0 with the linear input terms r (N·m or null: zero) and the linear terminal
  /// term p_N (n, or null: the problem's p_final, if any), writing du (N·m), dx ((N+1)·n) and, when
  /// set, the multipliers ν ((N+1)·n), stage-major — the vectors KktSolver::solve writes.
  /// refinement_steps: iterative refinement against the same system (each a residual and a solve,
  /// O(N(n² + nm))) — what keeps an interior point's last steps accurate when its barrier weights
  /// span twenty orders of magnitude.
  void solve(const Eigen::VectorXd& dx0, const Eigen::VectorXd* input_linear, const Eigen::VectorXd* terminal_linear,
             Eigen::VectorXd& du, Eigen::VectorXd& dx, Eigen::VectorXd* multipliers, int refinement_steps = 1);

  /// The solve after factorize(problem, fixed_inputs): the fixed inputs take fixed_values' entries
  /// (N·m; the others are ignored). ν as in solve(); the fixed inputs' rows of the stationarity
  /// condition are left unsatisfied (their residual is the bound's multiplier).
  void solve_fixed(const Eigen::VectorXd& dx0, const Eigen::VectorXd& fixed_values,
                   const Eigen::VectorXd* terminal_linear, Eigen::VectorXd& du, Eigen::VectorXd& dx,
                   Eigen::VectorXd* multipliers, int refinement_steps = 1);

  Eigen::Index horizon() const { return N_; }

 private:
  template <int NX, int NU>
  void factorize_impl(const TrackingProblem& problem, const Eigen::VectorXd* input_weights);
  void solve_any(const Eigen::VectorXd& dx0, const Eigen::VectorXd* input_linear, const Eigen::VectorXd* fixed_values,
                 const Eigen::VectorXd* terminal_linear, Eigen::VectorXd& du, Eigen::VectorXd& dx,
                 Eigen::VectorXd* multipliers, int refinement_steps);
  template <int NX, int NU>
  void solve_impl(const Eigen::VectorXd& dx0, const Eigen::VectorXd* state_linear, const Eigen::VectorXd* input_linear,
                  const Eigen::Ref<const Eigen::VectorXd>& terminal_linear, const Eigen::VectorXd* offsets,
                  const Eigen::VectorXd* fixed_values, Eigen::VectorXd& du, Eigen::VectorXd& dx,
                  Eigen::VectorXd& multipliers);
  template <int NX, int NU>
  void residual_impl(const Eigen::VectorXd& dx0, const Eigen::VectorXd* input_linear, const Eigen::VectorXd& du,
                     const Eigen::VectorXd& dx, const Eigen::VectorXd& multipliers);

  Eigen::Index N_, n_, m_;
  const TrackingProblem* last_ = nullptr;
  const std::vector<unsigned char>* fixed_ = nullptr;  // the last factorization's fixed inputs, or none
  // Per knot, column-major blocks: P_k (n×n, N + 1 of them), K_k (m×n), the Cholesky factor L_k of
  // S_k (m×m, lower), and the solve's p_k (n) and k_k (m).
  std::vector<double> P_, K_, L_, p_, kff_, w_;
  // The solve's terminal term and the refinement's residuals and corrections.
  Eigen::VectorXd terminal_, zero_terminal_, nu_, e0_, ex_, eu_, ed_, ddu_, ddx_, dnu_, zero_;
};

}  // namespace bipedlqr::tvlqr
