// Torque-limited linear MPC along the gait: a receding-horizon controller that, every re-solve
// period, solves the box-constrained tracking problem (box_qp.h) from the measured state over the
// next horizon of the TV-LQR design's discrete model, and holds each resulting input over its
// control period. It runs inside simulate() as a Supervisor (runtime/simulate/supervisor.h).
#pragma once

#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "runtime/simulate/simulate.h"
#include "runtime/simulate/supervisor.h"
#include "runtime/tvlqr/box_qp.h"
#include "runtime/tvlqr/tvlqr_design.h"

namespace bipedlqr::tvlqr {

struct MpcOptions {
  double horizon = 0.2;  ///< s, a whole number of control periods (shrinks at the end of the SSP)
  /// s, a whole number of control periods; unset: every control period. Between re-solves the
  /// inputs of the last solution are applied in turn.
  std::optional<double> resolve_period;
  /// The actuators' symmetric limit |u| ≤ torque_limit, N·m; unset: no box (each solve is then one
  /// KKT solve, and gives the TV-LQR's inputs, applied open loop between re-solves).
  std::optional<double> torque_limit;
  BoxQpOptions qp;
};

/// What the MPC did over a run.
struct MpcStats {
  long solves = 0;
  /// Solves whose unconstrained optimum — the TV-LQR's own inputs over the horizon, rolled out from
  /// the measured state — lay inside the box: that is then the constrained optimum too (the QP is
  /// convex), and no interior-point iteration runs.
  long unconstrained_solves = 0;
  /// Solves the active set settled (box_qp.h), without an interior point.
  long active_set_solves = 0;
  long iterations = 0;  ///< active-set and interior-point iterations, summed over the other solves
  int max_iterations = 0;
  long unconverged = 0;            ///< solves that ran out of iterations
  double max_stationarity = 0;     ///< the worst relative KKT residual of any QP (or plain KKT) solve
  double max_complementarity = 0;  ///< the worst relative duality gap of any QP solve
  double max_abs_command = 0;      ///< N·m, the largest |u| it commanded
  double solve_time_s = 0;         ///< wall clock of the solves (problem set-up included)
  double max_solve_time_s = 0;     ///< the longest solve
  long control_steps = 0;          ///< the inputs it applied (one per control period)

  /// Iterations (factorizations) per solve that ran the QP solver (0 when none did).
  double iterations_per_constrained_solve() const;
  /// The figures of two runs together (a walk's steps): counts and times add, worsts are the worse.
  MpcStats& operator+=(const MpcStats& other);
};

/// The MPC of a TV-LQR design (which must outlive it): the design's discrete stages A_k, B_k, c_k,
/// its weights, and as terminal cost its cost to go δxᵀP_kδx + 2p_kᵀδx at the horizon's end — so that
/// without a binding limit each solve gives the TV-LQR's inputs. The state it reads is the
/// supervisor's view of the phase state, which must be the design variant's (a full variant).
class MpcController : public Supervisor {
 public:
  /// Throws InvalidArgument for a horizon or re-solve period that is not a positive whole number of
  /// control periods, a non-positive or non-finite torque limit (an empty box).
  MpcController(const TvlqrDesign& design, const MpcOptions& options);

  double period() const override { return period_; }
  SupervisorAction sample(const SupervisorView& view) override;

  /// The schedule the run starts with: one entry, the command the first solve (from x0) gives.
  const std::vector<ScheduledController>& initial_schedule(const Eigen::VectorXd& x0);
  const MpcStats& stats() const { return stats_; }

 private:
  void solve_at(long knot, const Eigen::VectorXd& x);
  bool unconstrained_fits(long knot, long horizon, const Eigen::VectorXd& dx0);
  const std::vector<ScheduledController>& hold(long knot);

  const TvlqrDesign& design_;
  MpcOptions options_;
  double period_ = 0;
  long horizon_knots_ = 0, resolve_every_ = 1, solved_at_ = -1;
  Eigen::VectorXd plan_;                                              ///< the last solution's δu, stage-major
  std::map<Eigen::Index, std::unique_ptr<BoxQpSolver>> solvers_;      ///< by horizon length
  std::map<Eigen::Index, std::unique_ptr<KktSolver>> unconstrained_;  ///< without a torque limit
  std::deque<std::vector<ScheduledController>> schedules_;            ///< stable addresses for simulate()
  MpcStats stats_;
};

}  // namespace bipedlqr::tvlqr
