// The finite-horizon tracking problem on a time-varying affine discrete model, and its solution by
// the backward Riccati recursion. Everything is in deviations from a reference: δx_k = x_k − x*_k,
// δu_k = u_k − u*_k.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace bipedlqr::tvlqr {

/// One period of the discrete model: δx_{k+1} = A δx_k + B δu_k + c.
struct DiscreteStage {
  Eigen::MatrixXd A;  ///< n×n
  Eigen::MatrixXd B;  ///< n×m
  Eigen::VectorXd c;  ///< n: what the reference itself misses by in one period (zero on a trajectory)
};

/// minimize  Σ_{k<N} (δx_kᵀ Q δx_k + δu_kᵀ R δu_k) + δx_Nᵀ P_N δx_N + 2 p_Nᵀ δx_N
/// subject to δx_{k+1} = A_k δx_k + B_k δu_k + c_k,  δx_0 given.
struct TrackingProblem {
  std::vector<DiscreteStage> stages;  ///< N ≥ 1
  Eigen::MatrixXd Q;                  ///< n×n symmetric positive semidefinite
  Eigen::MatrixXd R;                  ///< m×m symmetric positive definite
  Eigen::MatrixXd P_final;            ///< n×n symmetric positive semidefinite: the terminal weight
  /// n, or empty (zero): a linear terminal term 2 p_Nᵀδx_N (a cost to go taken as terminal cost).
  Eigen::VectorXd p_final;

  Eigen::Index num_states() const { return Q.rows(); }
  Eigen::Index num_inputs() const { return R.rows(); }
  Eigen::Index horizon() const { return static_cast<Eigen::Index>(stages.size()); }
};

/// Throws InvalidArgument (the message begins with `caller`) for an empty horizon, a stage or weight
/// of the wrong size, non-finite entries, Q, R or P_N not symmetric (relative 1e-10), R not positive
/// definite (its Cholesky factorization fails: a singular R), Q or P_N with a negative eigenvalue
/// below −1e-10‖·‖.
void check_problem(const TrackingProblem& problem, const char* caller);

/// The optimal policy δu_k = −K_k δx_k − k_k and the cost to go
/// V_k(δx) = δxᵀ P_k δx + 2 p_kᵀ δx + s_k.
struct TrackingPolicy {
  std::vector<Eigen::MatrixXd> K;            ///< N gains, m×n
  std::vector<Eigen::VectorXd> feedforward;  ///< N, m: k_k (the policy subtracts it)
  std::vector<Eigen::MatrixXd> P;            ///< N + 1, n×n
  std::vector<Eigen::VectorXd> p;            ///< N + 1, n
  std::vector<double> s;                     ///< N + 1

  /// V_0(δx_0): the optimal cost from δx_0.
  double predicted_cost(const Eigen::VectorXd& dx0) const;
};

/// The backward Riccati recursion from P_N = P_final, p_N = p_final (or 0), s_N = 0:
///   S = R + BᵀP'B,  K = S⁻¹BᵀP'A,  k = S⁻¹Bᵀ(P'c + p'),
///   P = Q + Aᵀ P' (A − BK)  (symmetrized),  p = Kᵀ R k + (A − BK)ᵀ (P'(c − Bk) + p'),
///   s = s' + kᵀRk + (c − Bk)ᵀP'(c − Bk) + 2p'ᵀ(c − Bk).
/// S is factored by LDLᵀ; O(N(n³ + m³)). Checks the problem (check_problem); throws NoSolution if an S
/// is not positive definite to working precision.
TrackingPolicy solve_riccati_recursion(const TrackingProblem& problem);

/// A trajectory of the discrete model: N + 1 states and N inputs, and its cost.
struct TrackingTrajectory {
  std::vector<Eigen::VectorXd> dx;  ///< N + 1
  std::vector<Eigen::VectorXd> du;  ///< N
  double cost = 0;
};

/// Runs the policy on the discrete model from δx_0 (size checked; throws InvalidArgument).
TrackingTrajectory roll_out(const TrackingProblem& problem, const TrackingPolicy& policy, const Eigen::VectorXd& dx0);

/// The problem's cost of the inputs du from δx_0, integrating the discrete model.
double trajectory_cost(const TrackingProblem& problem, const Eigen::VectorXd& dx0,
                       const std::vector<Eigen::VectorXd>& du);

}  // namespace bipedlqr::tvlqr
