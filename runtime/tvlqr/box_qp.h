// The tracking problem with box constraints on the inputs, l_k ≤ δu_k ≤ h_k (an actuator's torque
// limit), solved by a primal-dual active set and, where that does not settle, a primal-dual
// interior-point method; every system either solves is the KKT system of kkt_solver.h (with the
// working set's inputs fixed, or the barrier's diagonal added to the R blocks).
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "runtime/tvlqr/kkt_solver.h"
#include "runtime/tvlqr/riccati_kkt.h"
#include "runtime/tvlqr/tracking_problem.h"

namespace bipedlqr::tvlqr {

/// How each Newton system is solved: both factorize the same KKT matrix in the same backward order;
/// riccati by its dense n×n and m×m blocks (riccati_kkt.h), sparse_ldl by SuiteSparse's LDL with
/// the symbolic analysis reused (kkt_solver.h). riccati is the faster at every size measured
/// (bench_tvlqr prints both).
enum class NewtonSolver { riccati, sparse_ldl };

struct BoxQpOptions {
  /// Converged when the relative complementarity (the duality gap Σ sᵢλᵢ over the cost's scale) is
  /// at most `tolerance` and the relative stationarity residual at most `stationarity_tolerance`.
  /// The slacks are the inputs' distances to their bounds, computed from the inputs: near a bound
  /// they lose digits to cancellation, which puts a floor of about 1e-8 under the stationarity.
  double tolerance = 1e-9;
  double stationarity_tolerance = 1e-7;
  int max_iterations = 60;
  /// The fraction of the way to the boundary a step may go (keeps the iterates strictly inside).
  double step_fraction = 0.995;
  NewtonSolver newton = NewtonSolver::riccati;
  /// With the riccati Newton solver: at most this many active-set iterations first (0: none), from
  /// the warm start's bounds; the interior point runs when the set has not settled by then, or has
  /// settled on a point whose KKT residual is above stationarity_tolerance.
  int active_set_iterations = 8;
};

/// The solution and how it was reached.
struct BoxQpResult {
  /// N·m, stage-major: on or inside the box (active set), strictly inside it (interior point).
  Eigen::VectorXd du;
  Eigen::VectorXd dx;                                    ///< (N+1)·n: the discrete model's states under du
  Eigen::VectorXd lower_multipliers, upper_multipliers;  ///< N·m, ≥ 0
  int iterations = 0;                                    ///< interior-point iterations
  int active_set_iterations = 0;                         ///< active-set iterations (each one factorization and solve)
  bool active_set = false;  ///< solved by the active set: inputs on or inside the box exactly
  bool converged = false;
  /// ‖R δu − Bᵀν − λ_l + λ_h‖∞ (and the state rows) over the largest of its terms: the KKT residual.
  double stationarity = 0;
  /// Σ (s_l λ_l + s_h λ_h) over (|cost| + the smallest positive scale): the relative duality gap.
  double complementarity = 0;
  double max_slack_product = 0;  ///< max_i sᵢλᵢ
  /// The objective at du from δx_0: trajectory_cost with the terminal linear term the solve used.
  double cost = 0;
};

/// Two methods on one KKT structure, both factorizing by riccati_kkt.h (or SuiteSparse's LDL, for
/// the interior point, under NewtonSolver::sparse_ldl):
/// - a primal-dual active set (Hintermüller, Ito & Kunisch, SIAM J. Optim. 13(3), 2002): each
///   iteration fixes the working set's inputs at their bounds and solves for the others; free inputs
///   outside the box join the set, fixed ones whose multiplier has the wrong sign leave it. Warm-
///   started from the inputs a receding horizon's last plan left on their bounds, it settles in a
///   few iterations when the set changes little; settled, every KKT condition holds exactly.
/// - where it does not settle, a primal-dual interior-point method (Mehrotra's predictor–corrector,
///   Wright, "Primal-dual interior-point methods", SIAM 1997, ch. 10; Rao, Wright & Rawlings, JOTA
///   99(3), 1998, for MPC's Newton systems): one factorization and two solves per iteration, iterates
///   strictly inside the box, robust where the active set cycles; its warm start only sets the
///   first inputs.
/// Every point either returns satisfies the dynamics (each is the solution of a KKT system with them
/// as constraints), so the only residuals are stationarity and complementarity.
class BoxQpSolver {
 public:
  /// For horizon N, n states, m inputs (the KKT solver's symbolic analysis). Throws as KktSolver.
  BoxQpSolver(Eigen::Index horizon, Eigen::Index num_states, Eigen::Index num_inputs,
              const BoxQpOptions& options = BoxQpOptions());

  /// Solves from δx_0 = dx0 with the box lower ≤ δu ≤ upper (N·m each, stage-major) and the linear
  /// terminal term p_N (n, or null: see KktSolver::solve). warm_du (N·m, or null): a first guess for
  /// the inputs, moved inside the box. Throws InvalidArgument for sizes, non-finite data or an empty
  /// box (an entry with lower ≥ upper: no input satisfies it), NoSolution as KktSolver::factorize.
  /// A run out of iterations returns converged = false with the figures it reached.
  const BoxQpResult& solve(const TrackingProblem& problem, const Eigen::VectorXd& dx0, const Eigen::VectorXd& lower,
                           const Eigen::VectorXd& upper, const Eigen::VectorXd* terminal_linear = nullptr,
                           const Eigen::VectorXd* warm_du = nullptr);

  const BoxQpResult& result() const { return result_; }
  Eigen::Index horizon() const { return N_; }

 private:
  void factorize(const TrackingProblem& problem);
  void solve_newton(const Eigen::VectorXd& dx0, const Eigen::VectorXd* terminal_linear, Eigen::VectorXd& du,
                    Eigen::VectorXd& dx, Eigen::VectorXd& nu);

  std::optional<KktSolver> sparse_;
  std::optional<RiccatiKktSolver> riccati_;
  BoxQpOptions options_;
  Eigen::Index N_, n_, m_;
  BoxQpResult result_;
  std::vector<unsigned char> fixed_;
  std::vector<signed char> side_;  // the active set: −1 at the lower bound, +1 at the upper, 0 free
  Eigen::VectorXd values_, W_, r_, du_, dx_, nu_, du_aff_, dx_aff_, nu_aff_, ds_l_, dl_l_, ds_h_, dl_h_;
};

}  // namespace bipedlqr::tvlqr
