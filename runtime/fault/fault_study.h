// The fault study: seeded random fault scenarios in a walk (joint, type, time, detection settings,
// noise), each walked with every strategy (no reaction, per-mode LQR with switching, MJLS gains with
// switching, either with brakes), and summarized per strategy and per (joint, type). Scenarios run
// on worker threads, each with its own walker and design cache (a TV-LQR or MPC walk's TV-LQR
// too: designed once per thread, deterministically, and read by that thread only); the results
// depend only on the seed, never on the thread count. A study can walk a range of its scenarios
// only (a shard, walked by another process or machine) and be rebuilt from the parts' raw results,
// exactly: scenario k is drawn from the seed and k alone.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/fault/fault_walk.h"

namespace bipedlqr {

struct FaultStudyOptions {
  int scenarios = 100;  ///< in [1, 10⁶]
  std::uint64_t seed = 1;
  std::vector<FaultStrategy> strategies{FaultStrategy::none, FaultStrategy::switching, FaultStrategy::mjls,
                                        FaultStrategy::switching_brakes, FaultStrategy::mjls_brakes};
  int threads = 0;  ///< 0: every core
  /// The template of every walk: the walk (its steps: walk.walk.steps), the detection's period,
  /// threshold, dwell, gain; brakes, MJLS and bumpless settings. Its faults, detection kind, delay,
  /// noise and seed are the scenario's.
  FaultWalkSpec walk;
  int time_bins = 8;  ///< columns of the heat maps (fault time in the walk), ≥ 1
  /// The scenarios walked: [range_begin, range_end) of the study's `scenarios`, 0-based; range_end
  /// 0: to the last. A range walks exactly the scenarios the whole study walks there.
  int range_begin = 0, range_end = 0;
};

/// One scenario: its fault and its detection settings.
struct FaultScenario {
  int index = 0;
  WalkFault fault;
  DetectionKind detection = DetectionKind::observer;
  double delay = 0, noise_q = 0, noise_qd = 0;
  std::uint64_t noise_seed = 0;
};

/// One scenario walked with one strategy.
struct ScenarioOutcome {
  bool completed = false;
  int steps = 0;
  std::string failure;
  std::optional<double> mean_pi_position, worst_touchdown_error;  ///< as FaultWalkResult's
  double peak_torque = 0;
  std::optional<double> detection_latency;
  bool detected_correctly = false, fault_reached = false;
  int false_alarms = 0;
};

struct FaultStudyResult {
  FaultStudyOptions options;
  std::vector<std::string> joints;
  std::vector<FaultScenario> scenarios;                ///< those of the range (index: in the whole study)
  std::vector<std::vector<ScenarioOutcome>> outcomes;  ///< [scenario][strategy]
  std::vector<MjlsReport> mjls;                        ///< the MJLS designs' iterations and residuals
  double design_s = 0, simulate_s = 0, detect_s = 0, wall_s = 0;
  int threads = 1;
  /// Stopped (FaultStudyProgress): `scenarios` and `outcomes` hold only the range's first ones, done.
  bool stopped = false;
  int resumed = 0;  ///< of `scenarios`, those taken from FaultStudyProgress::resume
  int walked = 0;   ///< scenarios walked by this run (none resumed; a stopped run's beyond its prefix too)
};

/// What a study keeps from one call to the next with the same options, so that a process walking
/// the chunks of a distributed study one after the other designs once: the fault-free designs and
/// every thread's walker and design cache (which change no result: they are deterministic). A call
/// with other options starts it afresh. One call at a time.
class FaultStudyWorkspace {
 public:
  FaultStudyWorkspace();
  ~FaultStudyWorkspace();
  FaultStudyWorkspace(const FaultStudyWorkspace&) = delete;
  FaultStudyWorkspace& operator=(const FaultStudyWorkspace&) = delete;
  struct Impl;
  std::unique_ptr<Impl> impl;
};

/// Checkpoints and resumption: the range's scenarios in chunks of `chunk`, counted from the first
/// scenario not resumed, and a call of `on_chunk` after each, in order, with what is done so far.
/// The results are those of a run without it, to the bit, whatever the chunks and the threads.
struct FaultStudyProgress {
  int chunk = 0;  ///< scenarios per chunk, ≥ 1 (0: no chunks, on_chunk unused)
  /// Called with the range's first scenarios, all done, after each chunk (under the study's lock:
  /// the workers wait). Returning false stops the study there: its result holds exactly those.
  std::function<bool(const FaultStudyResult& done)> on_chunk;
  /// The range's first scenarios done by an earlier run (fault_study_resume_part): not walked again.
  const FaultStudyResult* resume = nullptr;
  /// Set (a signal handler): no scenario is started any more; the result holds the range's first
  /// scenarios that were done, a prefix that need not end at a chunk.
  const std::atomic<bool>* stop = nullptr;
  /// Reused between calls (FaultStudyWorkspace); none: everything is designed for this call.
  FaultStudyWorkspace* workspace = nullptr;
};

/// Draws the scenarios (deterministic in the seed) and walks them. Throws InvalidArgument for bad
/// options (scenarios < 1, no strategy, threads < 0, an empty range or one outside [0, scenarios), a bad
/// walk) and NoSolution when a strategy's designs for the fault-free walk have no stabilizing solution.
FaultStudyResult run_fault_study(const FaultStudyOptions& options);
/// With checkpoints (on_chunk), resumption and stopping; throws InvalidArgument as well for a chunk
/// < 0 or a `resume` that is not the first scenarios of the range (other joints, other indices).
FaultStudyResult run_fault_study(const FaultStudyOptions& options, const FaultStudyProgress& progress);

/// The study as JSON: scenarios, seed, steps, model, the nominal controller (controller, and the
/// TV-LQR's and MPC's settings: experiment_json.h's add_controller_json), joints, strategies (per strategy: name,
/// walks_completed, steps_completed, mean and worst position PI, touchdown errors, peak torque, detections, mean
/// detection latency, false alarms, by_fault: per joint and type), mjls, scenario_list. No timings:
/// identical for every thread count.
nlohmann::json fault_study_json(const FaultStudyResult& result);

/// Shard i of n, 1-based: the contiguous block [⌊(i−1)·S/n⌋, ⌊i·S/n⌋) of S scenarios (the shards tile
/// the study, in order, each of ⌊S/n⌋ or ⌈S/n⌉): shard_range (runtime/common/shard_range.h). Throws
/// InvalidArgument unless 1 ≤ i ≤ n ≤ S.
std::pair<int, int> fault_study_shard_range(int scenarios, int i, int n);

/// Every option that affects the results, normalized (the same for every spelling of the command):
/// scenarios, seed, strategies, time_bins, experiment (experiment_json.h's spec_json of the first
/// step), walk {steps, fault_step, touchdown, dsp, min_step_fraction, max_overrun, friction},
/// detection {period_s, observer_gain, threshold_nm, noise_margin, dwell_s, lock_rate, blank_s}, brakes
/// {lock_window_rad, release_error_rad, touchdown_guard}, mjls {fault_rate, brake_rate, release_rate,
/// fictitious_decay, tolerance, max_iterations}, bumpless_s, lock_bucket_rad. Not the threads nor the
/// range.
nlohmann::json fault_study_inputs_json(const FaultStudyOptions& options);

/// The raw results of a study or of a range of it, enough to rebuild it: inputs
/// (fault_study_inputs_json), range [begin, end), joints, mjls (fault_walk_json.h's
/// mjls_report_json), outcomes [{index, fault (its text), results [per strategy, in the inputs'
/// order: completed, steps, failure, mean_pi_position, worst_touchdown_error_m, peak_torque_nm,
/// detection_latency_s, detected_correctly, fault_reached, false_alarms]}] and timings {wall_s,
/// design_s, simulate_s, detect_s, threads}. Numbers are JSON doubles (they parse back to the same
/// double), null where unset, "nan", "inf" or "-inf" where not finite.
nlohmann::json fault_study_part_json(const FaultStudyResult& result);

/// The whole study from its parts (fault_study_part_json, in any order; extra keys are ignored):
/// their result is the one run_fault_study gives for the same options, to the bit, so that
/// fault_study_json and fault_heat_map_svg give the same text. Its options hold what those two read
/// (scenarios, seed, strategies, time bins, model, steps, t_f, the nominal controller); the
/// scenarios are drawn again from the seed (and must name the parts' faults); the timings are the
/// parts' summed, threads their largest. Throws InvalidArgument ("part k", 1-based in the given order)
/// if the parts' inputs, joints or MJLS reports differ, a part is malformed, or their ranges do not
/// tile [0, scenarios) (a gap or an overlap).
FaultStudyResult fault_study_from_parts(const std::vector<nlohmann::json>& parts);

/// Parts (fault_study_part_json) of one study whose ranges follow one another, in that order, as
/// one part of their whole range: their outcomes in order, timings summed (threads: the largest).
/// Throws InvalidArgument ("part k", 1-based) when there is none, their inputs, joints or MJLS
/// reports differ, or a part does not begin where the one before it ends.
nlohmann::json fault_study_join_parts(const std::vector<nlohmann::json>& parts);

/// The first scenarios of the options' range, done, from a part (fault_study_part_json) of that
/// study, for FaultStudyProgress::resume: its range must begin at the options' range_begin and end
/// within the range, its inputs hold fault_study_inputs_json(options) (extra keys are ignored), its
/// faults are those the seed draws. Throws InvalidArgument, prefixed by `what`, naming what differs.
FaultStudyResult fault_study_resume_part(const nlohmann::json& part, const FaultStudyOptions& options,
                                         const std::string& what);

/// The heat map (SVG) of strategy s: walks completed by joint × fault time.
std::string fault_heat_map_svg(const FaultStudyResult& result, std::size_t strategy);

}  // namespace bipedlqr
