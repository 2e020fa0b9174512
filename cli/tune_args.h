// The options of `tune` (its search: scenarios, weights, algorithm, constraints) as the command
// and the Python module (python/) read them, the tuning problem they describe and the JSON the
// command prints.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "runtime/preset/thesis.h"
#include "runtime/tune/tuner.h"

namespace bipedlqr::cli {

/// tune's options as the command line gives them, before validation.
struct TuneArgs {
  std::vector<std::string> scenarios, bounds, starts_at;
  std::string algorithm = "auto", local_algorithm = "LN_BOBYQA", tune = "gamma,q", q_grouping = "per-joint";
  std::string torque_limit, pi = "all", history, svg, out;
  std::string shard, shard_out;  ///< the command's --shard i/N and --shard-out FILE
  int max_evals = 500, starts = 1, threads = 0, progress_every = 25, population = 0;
  double mutation = 0.5, crossover = 0.9;  ///< DE's F and CR
  double max_time = 0, ftol_rel = 1e-6, xtol_rel = 1e-4, min_damping = 0, velocity_weight = 1, failure_penalty = 1e6;
  unsigned long seed = 1;
  bool json_out = false, quiet = false;
  std::string model = thesis::kModel, model_file, model_lib;  ///< the scenarios' default model
};

/// The search's options, --scenario … --threads (the command adds its progress lines, output files
/// and --json).
void add_tune_options(CLI::App* command, TuneArgs& args);

/// What tune::tune_weights takes. `options` has neither progress nor stop: the caller's.
struct TuneProblem {
  std::vector<tune::Scenario> scenarios;
  tune::WeightSpace space;
  tune::ObjectiveOptions objective;
  tune::TuneOptions options;
};

/// The problem the options describe: the scenarios (the default one when none is given), the weight
/// space with its bounds and starts, the objective and its constraints (the link table's torque
/// limits unless --torque-limit says otherwise), the algorithm (auto: LN_COBYLA under constraints,
/// else LN_BOBYQA). The models must be loaded (resolve_model_source). Throws InvalidArgument naming
/// the option.
TuneProblem make_tune_problem(const TuneArgs& args);

/// What `tune --json` prints: tune::result_json plus "inputs", what was asked and what it resolved to.
nlohmann::json tune_json(const TuneArgs& args, const TuneProblem& problem, const tune::TuneResult& result);
/// tune_json's "inputs": algorithm_requested, algorithm, local_algorithm, tune, q_grouping,
/// parameters_log10, max_evals, max_time_s, ftol_rel, xtol_rel, seed, starts, threads,
/// velocity_weight, failure_penalty, pi, torque_limits_nm, min_damping, scenarios; for DE also
/// population (the one used), mutation, crossover.
nlohmann::json tune_inputs_json(const TuneArgs& args, const TuneProblem& problem);

/// The options make_tune_problem reads (and --model-file, --model-lib), as given: scenario, model,
/// model_file, model_lib, algorithm, local_algorithm, tune, q_grouping, bounds, start, max_evals,
/// max_time, ftol_rel, xtol_rel, torque_limit, min_damping, velocity_weight, failure_penalty, pi,
/// seed, starts, threads, population, mutation, crossover (the numbers exact). What a shard file keeps to rebuild the
/// problem.
nlohmann::json tune_options_json(const TuneArgs& args);
/// The TuneArgs of tune_options_json (the others at their defaults; population, mutation and
/// crossover may be missing: defaults too). Throws InvalidArgument naming the key missing or of the
/// wrong type.
TuneArgs tune_args_of_json(const nlohmann::json& options);

}  // namespace bipedlqr::cli
