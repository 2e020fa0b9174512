// Designing a gait: the problem of gait_problem.h solved by NLopt's SLSQP (sequential quadratic
// programming, Kraft 1988) from several seeded starts, the best feasible result kept.
//
// SLSQP takes the equality and inequality constraints as they are, with their Jacobians (here
// central differences, gait_problem.h), and converges superlinearly near a solution: the problem is
// small (tens of variables) and smooth, the case it is made for. Start 0 is the deterministic guess
// (GaitProblem::initial_guess); start k > 0 perturbs it with Gaussian noise of 0.05·k rad from a
// generator seeded with the seed, so a design is reproducible bit for bit. The gait kept is then
// re-simulated open loop on a grid ten times finer (gait_verification.h): a design is feasible only
// when the re-simulation keeps every constraint too.
#pragma once

#include <optional>
#include <string>

#include "runtime/gait/gait.h"
#include "runtime/gait_design/gait_problem.h"
#include "runtime/gait_design/gait_verification.h"

namespace bipedlqr::gait_design {

struct GaitDesignStart {
  int start = 0;
  int evaluations = 0;  ///< objective + constraint evaluations with their gradients
  double cost = 0;      ///< the objective at its end (physical units)
  double max_violation = 0;
  bool feasible = false;
  std::string status;  ///< NLopt's result, e.g. "ftol reached"
};

struct GaitDesignResult {
  GaitDesignOptions options;
  /// Every constraint holds within options.constraint_tolerance at the returned gait's instants
  /// (constraints_hold), and its open-loop re-simulation keeps them between the instants too
  /// (verification_failures empty). When no start reached feasibility the gait is the start of
  /// least violation.
  bool feasible = false;
  bool constraints_hold = false;
  OpenLoopCheck verification;         ///< run when constraints_hold
  std::string verification_failures;  ///< check_failures of it; "" when it passed or was not run
  gait::GaitConditions conditions;    ///< the phase's Bézier gait (duration options.duration)
  /// A limping gait's (options.free_joint) other phase: its own gait, not the mirror; unset otherwise.
  std::optional<gait::GaitConditions> next_conditions;
  /// A limping gait: the passive rows' least-squares fit's largest miss of the zero dynamics, rad.
  double passive_fit_error = 0;
  GaitMargins margins;       ///< on the problem's grid
  double max_violation = 0;  ///< scaled (gait_problem.h)
  int best_start = 0;
  std::vector<GaitDesignStart> starts;
  int evaluations = 0;  ///< over every start
  double wall_time_s = 0;
};

/// Designs the gait of `options`. Throws InvalidArgument for bad options (validate). An infeasible
/// request is a result (feasible = false with the least violation), not an error.
GaitDesignResult design_gait(const GaitDesignOptions& options);

}  // namespace bipedlqr::gait_design
