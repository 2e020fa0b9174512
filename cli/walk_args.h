// A walk's options as `walk` and `faults` name them, and the fault-tolerance options they share
// (detection, brakes, the switch, the MJLS rates); the walk `walk` runs and the JSON it prints, for
// the command and the Python module (python/).
#pragma once

#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/experiment.h"
#include "runtime/fault/fault_walk.h"
#include "runtime/walk/poincare.h"
#include "runtime/walk/walk.h"

namespace bipedlqr::cli {

/// The fault tolerance's options as text (empty: the runtime's default).
struct FaultToleranceArgs {
  std::string strategy;  ///< walk: --strategy (empty: none, the old walk when no fault is given)
  std::string detect = "observer", noise_q, noise_qd;
  unsigned long noise_seed = 1;
  std::string detect_period, threshold, noise_margin, dwell, observer_gain, lock_rate, blank;
  std::string brake_window, brake_release, brake_guard, bumpless, lock_bucket;
  std::string mjls_fault_rate, mjls_brake_rate, mjls_release_rate;
};

struct WalkArgs : ExperimentArgs {
  int steps = 10;
  int fault_step = 0;  ///< 0: a fault's bare time is the walk's
  std::string touchdown = "event", dsp = "impact", friction, min_step_fraction = "0.5", max_overrun = "0.5";
  std::string csv, svg;
  bool json_out = false, poincare = false;
  FaultToleranceArgs fault_tolerance;
};

/// The walk's own options (steps, touchdown, dsp, friction, step fraction, overrun, fault step).
void add_walk_options(CLI::App* command, WalkArgs& args, int default_steps);
/// The detection, brake, switch and MJLS options; with `per_walk` also --strategy, --detect and the
/// sensor noise (the fault study draws those per scenario).
void add_fault_tolerance_options(CLI::App* command, FaultToleranceArgs& args, bool per_walk);

/// The walk without faults when `without_faults`, else with the step's faults (a passive variant,
/// --controller reduced, or the single-fault walk of --fault-step). Throws InvalidArgument naming
/// the option.
WalkSpec make_walk_spec(WalkArgs args, bool without_faults = false);
/// Whether the walk runs as a fault-tolerant walk: --strategy given, or --fault on the full variant
/// with the full, TV-LQR or MPC controller (the nominal one, before a detection).
bool is_fault_walk(const WalkArgs& args);
/// The fault-tolerant walk: the walk, its --fault list (walk times, or step times with
/// --fault-step), the strategy, detection, brakes and MJLS settings.
FaultWalkSpec make_fault_walk_spec(const WalkArgs& args);
/// Refuses what a fault walk (or study) cannot start from: a passive --variant or --controller
/// reduced (their joint is passive from the first step; the strategy chooses the controllers). Its
/// nominal controller may be full (LQR), tvlqr or mpc.
void check_fault_walk_start(const WalkArgs& args);
/// The settings every fault walk of a study shares (no faults, strategy or noise).
void apply_fault_tolerance(const FaultToleranceArgs& args, FaultWalkSpec& spec);

/// The options of `walk` but its outputs: the experiment's, the walk's, --fault-step, the fault
/// tolerance's and --poincare (the command adds --csv, --svg and --json).
void add_walk_command_options(CLI::App* command, WalkArgs& args);

/// A walk as `walk` runs it: a fault-tolerant walk (is_fault_walk), or a walk and, with --poincare,
/// the analysis of its step-to-step map.
struct WalkRun {
  std::optional<FaultWalkSpec> fault_spec;  ///< set for a fault walk
  std::optional<FaultWalkResult> fault;     ///< set for a fault walk; its walk is fault->walk
  WalkResult plain;                         ///< the walk otherwise
  std::optional<PoincareResult> poincare;   ///< --poincare (a walk without fault tolerance)
  const WalkResult& walk() const { return fault ? fault->walk : plain; }
};
/// Runs the walk the options describe; the model must be loaded (resolve_model_source). Throws
/// InvalidArgument naming the option (--poincare on a fault walk among them) and NoSolution when a
/// design has no stabilizing solution. A walk that fails is a result, not an error.
WalkRun run_walk(const WalkArgs& args);
/// What `walk --json` prints: fault_walk_json for a fault walk, else walk_json with, after
/// --poincare, "poincare" (poincare_json) and its fixed_point_found and floquet_multipliers.
nlohmann::json walk_run_json(const WalkRun& run);

}  // namespace bipedlqr::cli
