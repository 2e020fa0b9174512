// NLopt tuning of the LQR weights against the performance index (thesis sections 3.3.2 and 4.1
// tuned one γ by hand): minimize the objective of objective.h over a WeightSpace, under the
// torque (and damping) constraints, from one or several starts on threads. tune_weights is
// plan_tuning, run_tuning_start for every start, assemble_tuning: the starts may also run apart
// (other threads or processes, any order) and be assembled into the same result.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "runtime/tune/objective.h"
#include "runtime/tune/weight_space.h"

namespace bipedlqr::tune {

struct TuneOptions {
  /// NLopt's name without the prefix: LN_BOBYQA, LN_SBPLX, LN_NELDERMEAD, LN_COBYLA, GN_DIRECT_L,
  /// GN_CRS2_LM, GN_ISRES, G_MLSL_LDS, … . Constraints go to the algorithm itself when it supports
  /// them (LN_COBYLA, GN_ISRES, GN_ORIG_DIRECT…), otherwise through an AUGLAG wrapper around it.
  /// Or "DE": bipedlqr's own differential evolution (differential_evolution.h), which evaluates a
  /// generation at a time — on the threads, or through a BatchEvaluator on other processes — and
  /// takes the constraints by Deb's feasibility rules.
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
  int starts = 1;  ///< ≥ 1
  /// 0: min(starts, hardware threads) for NLopt's starts; DE runs its starts one after another and
  /// evaluates each generation on this many threads (0: the hardware's).
  int threads = 0;
  /// DE only: the population (differential_evolution.h: 4 … min(max_evals, kMaxPopulation); 0: 10 × the
  /// parameters, at least 5, at most the budget), the mutation factor F ∈ (0, 2] and the crossover
  /// probability CR ∈ [0, 1]. Start s draws from a seed made of seed and s.
  int population = 0;
  double mutation = 0.5, crossover = 0.9;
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
  int nlopt_code = 0;   ///< nlopt_result (DE's ends are given NLopt's codes of the same meaning)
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

/// Runs the tuning: plan_tuning, the starts on TuneOptions::threads threads (run_tuning_start),
/// assemble_tuning. The result is the same for any thread count but for wall_time_s (and, when
/// stopped or timed out, for where each start stopped). Throws what plan_tuning throws, the first
/// (by start) error of a start, or what assemble_tuning throws. Never prints.
TuneResult tune_weights(const std::vector<Scenario>& scenarios, const WeightSpace& space,
                        const ObjectiveOptions& objective, const TuneOptions& options);

/// One start of a tuning run, run alone (run_tuning_start): what assemble_tuning needs of it.
struct StartResult {
  int start = 0;  ///< its index, 0 … starts − 1
  StartOutcome outcome;
  /// Its evaluations in order (HistoryEntry::start = start, evaluation 1, 2, …); start 0's first is
  /// the start point, TunePlan::start.
  std::vector<HistoryEntry> history;
  std::string algorithm;  ///< what ran, e.g. "AUGLAG(LN_BOBYQA)"
  /// The whole evaluation at outcome.x_best; none when the start evaluated nothing (stopped first).
  std::optional<Evaluation> best;
  bool stopped = false;  ///< TuneOptions::stop was set when the start ended
};

struct PlanTally;  // the progress of the starts run on a plan (tuner.cpp)

/// A tuning run before its starts (plan_tuning). It points at plan_tuning's arguments, which must
/// outlive it and every run_tuning_start and assemble_tuning on it. Copies share the progress tally.
struct TunePlan {
  const std::vector<Scenario>* scenarios = nullptr;
  const WeightSpace* space = nullptr;
  const ObjectiveOptions* objective = nullptr;
  const TuneOptions* options = nullptr;
  /// Each start's first point, log₁₀ (options->starts of them, space->size() values each): x0[0] is
  /// the space's start, the others are drawn uniformly in the bounds by mt19937_64(options->seed).
  std::vector<std::vector<double>> x0;
  Evaluation start;  ///< at x0[0]
  /// When plan_tuning began: TuneOptions::max_time and TuneResult::wall_time_s count from it.
  std::chrono::steady_clock::time_point t0;
  std::shared_ptr<PlanTally> tally;  ///< what TuneOptions::progress reports (internal)
};

/// Validates the run and evaluates the start point (in this thread: a scenario that cannot run
/// fails here with its own message). Throws InvalidArgument for an unknown algorithm (the message
/// lists NLopt's names and DE), DE options out of range, a local algorithm where one is needed that is not
/// derivative-free, bad options (max_evals ≤ 0, starts < 1, threads < 0, negative tolerances or time), bad scenarios or
/// objective options (check_objective), or a scenario that cannot run at the start point.
TunePlan plan_tuning(const std::vector<Scenario>& scenarios, const WeightSpace& space,
                     const ObjectiveOptions& objective, const TuneOptions& options);

/// Evaluates points (log₁₀, the space's size each) and returns their evaluations in order; fewer
/// (those of a prefix) when TuneOptions::stop is set. Throws what an evaluation throws.
using BatchEvaluator = std::function<std::vector<Evaluation>(const std::vector<std::vector<double>>& points)>;

/// The algorithm evaluates a generation at a time (DE): run_tuning_start takes a BatchEvaluator.
bool evaluates_in_generations(const TuneOptions& options);

/// The plan's BatchEvaluator in this process: the points on `threads` threads (0: the hardware's),
/// each taking the next point; the first error (by point) is rethrown once all have ended.
std::vector<Evaluation> evaluate_batch(const TunePlan& plan, const std::vector<std::vector<double>>& points,
                                       int threads);

/// Runs start `start` (0 ≤ start < options->starts) from plan.x0[start]: its own NLopt chain,
/// nlopt_srand(seed + start), or DE from a population whose member 0 is x0[start]; at most
/// max_evals evaluations (start 0's first is the start point, not evaluated again),
/// TuneOptions::stop and max_time obeyed (DE: between generations). Deterministic unless stopped or
/// timed out. DE evaluates each generation with `evaluate` (empty: evaluate_batch on
/// options->threads threads); the NLopt algorithms ignore it. Safe on several threads with one
/// plan: TuneOptions::progress is called under the plan's lock and counts the start point and every
/// evaluation of the starts run on the plan (in this process). Throws InvalidArgument for a start
/// out of range or a plan not made by plan_tuning, and rethrows what an evaluation threw.
StartResult run_tuning_start(const TunePlan& plan, int start, const BatchEvaluator& evaluate = {});

/// The run's result from its starts' results, one per start in start order (run on this plan or on
/// one of the same problem, in any process and order). The best point is the best of the start
/// point, then every start's history in start order and evaluation order, ties going to the earlier
/// (feasible beats infeasible, then the lower objective; among infeasible ones the lower violation,
/// then the lower objective): what one thread's running best gives. TuneResult::best is the start's
/// StartResult::best (or, if that is not at x_best, a fresh evaluation, deterministic and not
/// counted). wall_time_s counts from plan.t0; stopped if some start was. Throws InvalidArgument if
/// the results are not one per start in start order, a history entry names another start, or every
/// start's NLopt refused the problem.
TuneResult assemble_tuning(const TunePlan& plan, std::vector<StartResult> results_by_start);

/// What an nlopt_result means for a tuning run, one sentence.
std::string describe_nlopt_result(int code);

}  // namespace bipedlqr::tune
