// NLopt tuning of the LQR weights against the performance index (thesis sections 3.3.2 and 4.1
// tuned one γ by hand): minimize the objective of objective.h over a WeightSpace, under the
// torque (and damping) constraints, from one or several starts on threads.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "runtime/tune/objective.h"
#include "runtime/tune/weight_space.h"

namespace bipedlqr::tune {

struct TuneOptions {
  /// NLopt's name without the prefix: LN_BOBYQA, LN_SBPLX, LN_NELDERMEAD, LN_COBYLA, GN_DIRECT_L,
  /// GN_CRS2_LM, GN_ISRES, G_MLSL_LDS, … . Constraints go to the algorithm itself when it supports
  /// them (LN_COBYLA, GN_ISRES, GN_ORIG_DIRECT…), otherwise through an AUGLAG wrapper around it.
  std::string algorithm = "LN_BOBYQA";
  /// The local algorithm of G_MLSL / G_MLSL_LDS (derivative-free: LN_*).
  std::string local_algorithm = "LN_BOBYQA";
  int max_evals = 500;     ///< per start, > 0
  double max_time = 0;     ///< s for the whole run, 0: none
  double ftol_rel = 1e-6;  ///< 0: off
  double xtol_rel = 1e-4;  ///< 0: off
  /// Seeds NLopt's random algorithms (nlopt_srand(seed + start) in the start's thread) and the
  /// start points: start 0 is the WeightSpace's start, starts 1… are drawn uniformly in the bounds.
  unsigned long seed = 1;
  int starts = 1;   ///< ≥ 1
  int threads = 0;  ///< 0: min(starts, hardware threads)
  /// A point is feasible when every constraint ≤ this (relative: 1e-3 = 0.1 % over a torque limit).
  double constraint_tolerance = 1e-6;
  /// Called under a lock after every evaluation; keep it cheap.
  std::function<void(const struct Progress&)> progress;
  /// Set (e.g. from a SIGINT handler) to stop every start cleanly; the best point so far is kept.
  const std::atomic<bool>* stop = nullptr;
};

struct Progress {
  long evaluations = 0;
  long budget = 0;            ///< starts · max_evals
  double best_objective = 0;  ///< of the best feasible point so far (or the least infeasible)
  double best_gamma = 0;
  bool best_feasible = false;
  double elapsed_s = 0;
};

struct HistoryEntry {
  int start = 0;
  long evaluation = 0;    ///< 1-based within its start
  std::vector<double> x;  ///< log₁₀ parameters
  double objective = 0;
  std::vector<double> constraints;
  bool feasible = true;
  bool penalized = false;  ///< some scenario scored the failure penalty (Evaluation::penalized)
};

struct StartOutcome {
  std::vector<double> x_start, x_best;
  double objective_best = 0;
  bool feasible = false;
  long evaluations = 0;
  int nlopt_code = 0;   ///< nlopt_result
  std::string result;   ///< NLopt's name of it: "MAXEVAL_REACHED", "ROUNDOFF_LIMITED", …
  std::string message;  ///< what it means for this run
};

struct TuneResult {
  std::vector<std::string> parameter_names;
  std::vector<double> x_start, x_best;  ///< log₁₀
  Weights weights_start, weights_best;
  Evaluation start, best;  ///< at x_start, x_best (deterministic: re-evaluating gives the same bits)
  double objective_start = 0, objective_best = 0;
  bool feasible = false;        ///< best satisfies every constraint
  long evaluations = 0;         ///< every objective evaluation, the start's included (= history.size())
  std::string result, message;  ///< of the start that found the best point (see StartOutcome)
  std::string algorithm;        ///< what ran, e.g. "AUGLAG(LN_BOBYQA)"
  std::vector<StartOutcome> starts;
  /// By start, then evaluation. Start 0's first entry is x_start, evaluated before the optimizers run
  /// and counted in start 0's budget, whether or not its algorithm begins there (local ones do).
  std::vector<HistoryEntry> history;
  std::vector<std::string> constraint_names;
  double wall_time_s = 0;
  bool stopped = false;  ///< stopped by TuneOptions::stop
};

/// Runs the tuning. Throws InvalidArgument for an unknown algorithm (the message lists NLopt's
/// names), a local algorithm where one is needed that is not derivative-free, bad options
/// (max_evals ≤ 0, starts < 1, negative tolerances or time), bad scenarios or objective options
/// (check_objective), or a scenario that cannot run at the start point. Never prints.
TuneResult tune_weights(const std::vector<Scenario>& scenarios, const WeightSpace& space,
                        const ObjectiveOptions& objective, const TuneOptions& options);

/// What an nlopt_result means for a tuning run, one sentence.
std::string describe_nlopt_result(int code);

}  // namespace bipedlqr::tune
