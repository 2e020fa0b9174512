// Checking a designed gait by re-simulation, independently of the optimizer's own report: the
// gait's feed-forward torques (inverse dynamics along it) drive the nonlinear model open loop over
// one step from the gait's start, integrated with tight tolerances; along that run the swing foot's
// clearance, the stance foot's reaction and the torques are measured on a fine grid, and the
// impact map at the run's end, mirrored, is compared with the gait's start. The closed-loop check
// (a walk of many steps with LQR, its Poincaré multipliers) is runtime/walk's, on the gait.
#pragma once

#include "runtime/gait/gait.h"
#include "runtime/gait_design/gait_problem.h"
#include "runtime/walk/poincare.h"

namespace bipedlqr::gait_design {

struct OpenLoopCheck {
  bool completed = false;  ///< the integration reached T
  std::string message;     ///< why not
  /// max over the fine grid of ‖x(t) − x*(t)‖∞ (rad, rad/s): the run against the gait.
  double max_deviation = 0;
  GaitMargins margins;  ///< measured along the run (torques: the feed-forward ones), `cost` unset
  int samples = 0;      ///< the fine grid's instants
};

/// Re-simulates `conditions` (a gait of options.phase in its coordinates, duration options.duration)
/// open loop on a grid of `samples` + 1 instants (≥ 4), dopri5 at rtol 1e-11, atol 1e-13 between
/// them. The clearance profile, the limits and L are the options'. Throws InvalidArgument for bad
/// options, conditions that do not fit the phase or samples < 4.
OpenLoopCheck replay_open_loop(const GaitDesignOptions& options, const gait::GaitConditions& conditions,
                               int samples = 400);

/// A limping gait's re-simulation (limping_gait.h), each step from the design's own start: the free
/// variant of the phase (the failed joint passive, its own generated dynamics) integrated by dopri5
/// (rtol 1e-11), driven by the torques that realize the actuated joints' Bézier motion at the run's
/// own passive state (inverse dynamics with the passive joint's acceleration from the free model):
/// the passive joint is then left to its dynamics, and its run is compared with the design's
/// RK4 zero dynamics at the instants (max_deviation over every coordinate and both steps). The
/// margins are measured along both runs; periodicity compares the impact at the second run's end
/// with the first's start. `x` is the design's variables.
class LimpingGaitProblem;
OpenLoopCheck replay_limping(const LimpingGaitProblem& problem, const Eigen::VectorXd& x, int refine = 10);

/// The re-simulation's verdict on the options' constraints: "" when the run completed, followed the
/// gait to 1e-3 (rad, rad/s) and kept every margin — within 1 mm for heights, within
/// kCheckTolerance (relative) for forces, ratios and the tilt — else what it breaks, "; "-joined.
/// A design grid too coarse for the gait's motion is what this catches: the optimizer holds the
/// constraints at its instants only.
inline constexpr double kCheckTolerance = 1e-3;
std::string check_failures(const GaitDesignOptions& options, const GaitProblem& problem, const OpenLoopCheck& check);

/// The Poincaré analysis options of a designed gait's closed-loop check: integrator tolerances
/// rtol 1e-8, atol 1e-10 and a finite-difference step of 1e-4 (rounding ~1e-8/1e-4 in the
/// Jacobian). A designed gait's walk switches controllers every Δ and tracks a moving polynomial
/// reference, which the map's default tolerances (1e-10) make ~5× slower for multipliers that agree
/// to about four digits.
inline PoincareOptions verification_poincare_options() {
  PoincareOptions o;
  o.rtol = 1e-8, o.atol = 1e-10, o.fd_step = 1e-4;
  return o;
}

}  // namespace bipedlqr::gait_design
