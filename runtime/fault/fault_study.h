// The fault study: seeded random fault scenarios in a walk (joint, type, time, detection settings,
// noise), each walked with every strategy (no reaction, per-mode LQR with switching, MJLS gains with
// switching, either with brakes), and summarized per strategy and per (joint, type). Scenarios run
// on worker threads, each with its own walker and design cache (a TV-LQR or MPC walk's TV-LQR
// too: designed once per thread, deterministically, and read by that thread only); the results
// depend only on the seed, never on the thread count.
#pragma once

#include <cstdint>
#include <string>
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
  std::vector<FaultScenario> scenarios;
  std::vector<std::vector<ScenarioOutcome>> outcomes;  ///< [scenario][strategy]
  std::vector<MjlsReport> mjls;                        ///< the MJLS designs' iterations and residuals
  double design_s = 0, simulate_s = 0, detect_s = 0, wall_s = 0;
  int threads = 1;
};

/// Draws the scenarios (deterministic in the seed) and walks them. Throws InvalidArgument for bad
/// options (scenarios < 1, no strategy, threads < 0, a bad walk) and NoSolution when a strategy's
/// designs for the fault-free walk have no stabilizing solution.
FaultStudyResult run_fault_study(const FaultStudyOptions& options);

/// The study as JSON: scenarios, seed, steps, model, the nominal controller (controller, and the
/// TV-LQR's and MPC's settings: experiment_json.h's add_controller_json), joints, strategies (per strategy: name,
/// walks_completed, steps_completed, mean and worst position PI, touchdown errors, peak torque, detections, mean
/// detection latency, false alarms, by_fault: per joint and type), mjls, scenario_list. No timings:
/// identical for every thread count.
nlohmann::json fault_study_json(const FaultStudyResult& result);

/// The heat map (SVG) of strategy s: walks completed by joint × fault time.
std::string fault_heat_map_svg(const FaultStudyResult& result, std::size_t strategy);

}  // namespace bipedlqr
