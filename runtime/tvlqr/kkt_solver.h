// The tracking problem as one sparse linear system: the KKT conditions of the whole horizon,
// factorized by SuiteSparse's LDL (T. A. Davis, "Algorithm 849: a concise sparse Cholesky
// factorization package", ACM TOMS 31(4), 2005) with the symbolic analysis done once per horizon
// and reused by every factorization with new data (new stages, new weights, an interior point's
// barrier terms).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "runtime/tvlqr/tracking_problem.h"

namespace bipedlqr::tvlqr {

/// The KKT system of
///   minimize ½ Σ_{k<N} (δx_kᵀ Q δx_k + δu_kᵀ (R + W_k) δu_k) + ½ δx_Nᵀ P_N δx_N + p_Nᵀδx_N + Σ_{k<N} r_kᵀ δu_k
///   subject to δx_{k+1} = A_k δx_k + B_k δu_k + c_k,  δx_0 = x̄,
/// (W_k ≥ 0 diagonal, r_k: what an interior-point method adds; zero for the plain tracking problem,
/// whose minimizer this is) with multipliers ν_0 (the initial condition) and ν_{k+1} (the dynamics):
///   [H Eᵀ; E 0] [z; ν] = [−g; d].
/// The unknowns are ordered backwards in time — x_N, ν_N, u_{N−1}, x_{N−1}, ν_{N−1}, …, u_0, x_0, ν_0 —
/// the order in which the Riccati recursion eliminates them. In that order every pivot block is
/// definite (R + BᵀP_{k+1}B and P_k positive, −P_k⁻¹ negative), so LDLᵀ without pivoting exists
/// and is as stable as the recursion, fill stays within neighbouring stages, and the cost of a
/// factorization grows linearly with N. It needs P_k non-singular, which a positive definite Q
/// gives; a zero pivot is reported as NoSolution. A singular terminal weight (TerminalWeight::zero)
/// is factorized shifted by 1e-8·max(‖Q‖, ‖P_N‖)·I on x_N's block, and the iterative refinement that
/// follows every solve, always against the unshifted system, removes the shift's error.
class KktSolver {
 public:
  /// Lays out the pattern for horizon N ≥ 1, n ≥ 1 states and m ≥ 1 inputs and runs the symbolic
  /// analysis (elimination tree, column counts). Throws InvalidArgument for sizes < 1 or a system
  /// beyond LDL's int indices.
  KktSolver(Eigen::Index horizon, Eigen::Index num_states, Eigen::Index num_inputs);

  /// Numeric factorization with the problem's data (its sizes must be the solver's; checked by
  /// check_problem). input_weights: N·m non-negative entries added to the diagonal of the R blocks
  /// (stage-major), or null. The problem must outlive the solves that follow (they read its c_k).
  /// Throws InvalidArgument on a mismatch, NoSolution
  /// on a zero pivot (the message names the unknown).
  void factorize(const TrackingProblem& problem, const Eigen::VectorXd* input_weights = nullptr);

  /// Solves for δx_0 = dx0 with the linear input terms r (N·m, stage-major; null: zero) and writes
  /// du (N·m) and dx ((N+1)·n), stage-major. Needs factorize() first. refinement_steps: iterative
  /// refinement steps against the factorized matrix (each one a sparse product and a solve).
  void solve(const Eigen::VectorXd& dx0, const Eigen::VectorXd* input_linear, Eigen::VectorXd& du, Eigen::VectorXd& dx,
             int refinement_steps = 2);
  /// As above, with a linear terminal term p_Nᵀδx_N added to the objective (terminal_linear: n
  /// entries, or null: the problem's p_final, if any) — a cost to go V(δx) = δxᵀPδx + 2pᵀδx taken as terminal cost has
  /// P_N = P and this p — and the multipliers ν_0 … ν_N ((N+1)·n, stage-major) written when `multipliers` is set.
  void solve(const Eigen::VectorXd& dx0, const Eigen::VectorXd* input_linear, const Eigen::VectorXd* terminal_linear,
             Eigen::VectorXd& du, Eigen::VectorXd& dx, Eigen::VectorXd* multipliers, int refinement_steps = 2);

  /// ‖b − Kz‖∞ / (‖K‖∞‖z‖∞ + ‖b‖∞) of the last solve: the relative residual of the KKT system.
  double relative_residual() const { return residual_; }
  /// Unknowns (2n + N(m + 2n)), stored entries of the full symmetric matrix, entries of L.
  Eigen::Index size() const { return dim_; }
  long matrix_nonzeros() const { return static_cast<long>(Ai_.size()); }
  long factor_nonzeros() const { return static_cast<long>(Li_.size()); }
  Eigen::Index horizon() const { return N_; }

  /// The last factorized matrix, dense (size()² doubles): for benchmarks and tests that compare with
  /// a dense solve.
  Eigen::MatrixXd dense_matrix() const;
  /// The right-hand side of the last solve.
  const Eigen::VectorXd& last_rhs() const { return b_; }

  /// Where an unknown sits (rows of the KKT system).
  Eigen::Index state_index(Eigen::Index k) const;
  Eigen::Index input_index(Eigen::Index k) const;
  Eigen::Index multiplier_index(Eigen::Index k) const;

 private:
  void fill_rhs(const Eigen::VectorXd& dx0, const Eigen::VectorXd* input_linear,
                const Eigen::VectorXd* terminal_linear);
  void multiply(const Eigen::VectorXd& z, Eigen::VectorXd& y) const;
  void ldl_solve(Eigen::VectorXd& x) const;

  Eigen::Index N_, n_, m_, dim_;
  std::vector<int> Ap_, Ai_, slot_;  // CSC of the full symmetric matrix; slot_: enumeration → Ax index
  std::vector<double> Ax_;
  std::vector<int> Lp_, Parent_, Lnz_, Flag_, Pattern_, Li_;
  std::vector<double> Lx_, D_, Y_;
  const TrackingProblem* last_ = nullptr;
  bool factorized_ = false;
  double residual_ = 0, norm_k_ = 0, terminal_shift_ = 0;
  Eigen::VectorXd b_, z_, r_, dz_;
};

}  // namespace bipedlqr::tvlqr

namespace bipedlqr::tvlqr {

/// The tracking problem solved both ways and compared: the KKT system's first gain (from the n unit
/// responses at knot 0), its feed-forward at every knot (from the response to δx_0 = 0, k_k =
/// −(δu_k + K_k δx_k) with the recursion's K_k) and its trajectory from δx_0 = 0, against the
/// recursion's; each a relative difference (‖·‖ of the difference over the larger ‖·‖ of the two;
/// 0 when both are zero).
struct KktCheck {
  double first_gain = 0, feedforward = 0, trajectory = 0;
  bool agree = false;                           ///< all three ≤ 1e-8 and the residual ≤ 1e-12
  double kkt_residual = 0;                      ///< the worst relative residual of the n + 1 solves
  double recursion_s = 0;                       ///< wall time of the recursion
  double kkt_factorize_s = 0, kkt_solve_s = 0;  ///< one numeric factorization, one solve (with refinement)
  long kkt_unknowns = 0, kkt_factor_nonzeros = 0;
};
KktCheck check_against_recursion(const TrackingProblem& problem, const TrackingPolicy& policy);

}  // namespace bipedlqr::tvlqr
