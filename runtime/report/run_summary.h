// The scores of a simulated run (thesis eq. 35 and the columns of Table 13, via
// metrics::compute_metrics, plus the swing foot's touchdown error) and its JSON summary — the
// document `bipedlqr` prints and writes for a run.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "runtime/gait/gait.h"
#include "runtime/metrics/performance_index.h"
#include "runtime/model/model_registry.h"
#include "runtime/simulate/simulate.h"

namespace bipedlqr::report {

/// How to score a run; its t_f and Δ are the result's own (SimulationResult::duration, step).
struct ScoreOptions {
  /// The joints of the `*_actuated` PI. Empty: the joints that have a working motor throughout the
  /// run, i.e. an input of every plant variant in result.plant_variants (a freed or locked joint
  /// drops out; with no fault, every joint).
  std::vector<std::string> actuated;
};

struct RunScore {
  /// The span the step-instant figures cover: t_f for a completed run; for a failed one the last
  /// step instant t_K = KΔ the run reached; 0 when it failed before t_1 = Δ.
  double scored_duration = 0;
  int scored_instants = 0;  ///< K + 1 (0 when scored_duration is 0)
  /// compute_metrics over t_0 … t_K (MetricsOptions: duration = scored_duration, step = Δ, subset =
  /// actuated). Empty when scored_duration is 0. Its dense peaks and peak torques span every sample.
  std::optional<metrics::TrajectoryMetrics> metrics;
  std::vector<std::string> actuated;
  /// Over every sample of the run (also when `metrics` is empty), per joint of the trajectory:
  /// max |r − x| in deg, and max |u| in N·m per torque column. NaN if a sample is non-finite.
  Eigen::VectorXd dense_peak_position_error_deg;
  Eigen::VectorXd peak_abs_torque;
  /// The run reached t_f: it completed, or it fell and continued (OnFailure::continue_to_end).
  bool reached_end = false;
  /// Runs that reached t_f only: the distance (m) of the swing foot at t_f from its ideal touchdown point,
  /// the swing foot of the reference's final pose r(t_f). The swing foot is the last point of the
  /// support phase's joint_positions kernel (the generator emits the coordinates' joints, then the
  /// swing ankle).
  std::optional<double> swing_foot_error_m;
};

/// Scores `result`, a run of support phase `phase` of `model` (the phase's full variant: the
/// trajectory is in its coordinates whatever the plant). Throws InvalidArgument if the phase is
/// unknown or not a support phase, its kernels need run-time parameters, the trajectory does not
/// fit it, an actuated name is not a joint, or the result's duration/step are invalid (run_step_grid).
RunScore score_run(const Model& model, const std::string& phase, const SimulationResult& result,
                   const ScoreOptions& options = {});

/// The JSON summary of a run. Exactly these keys (part of the CLI's interface):
///   status                      "completed" | "failed"
///   failed_at_s                 s, null when completed
///   failure                     the first failure's cause (string), null when completed
///   failure_kind                "fall" (the biped fell) | "integrator" (a numerical failure: a
///                               non-finite or exploding state, the step budget) | "no-touchdown" (a
///                               run ended by touchdown saw none), null when completed
///   pi_position, pi_velocity    eq. (35) over all joints, deg² and (deg/s)²
///   pi_position_actuated, pi_velocity_actuated   eq. (35) over score.actuated only
///   peak_position_error_deg, peak_velocity_error_deg_s   {joint: max_k |e_j(t_k)|}
///   end_position_error_deg, end_velocity_error_deg_s     {joint: e_j(t_f)} signed; null unless t_f was reached
///   dense_peak_position_error_deg                        {joint: max over every sample |e_j|}
///   peak_torque_nm              {joint: max |u_j|} over every sample, N·m
///   swing_foot_error_m          m, null unless t_f was reached
///   scored_until_s              score.scored_duration (t_f when t_f was reached), null when nothing was scored
///   wall_time_s                 the simulation's wall time, s
///   steps                       accepted integrator steps
///   plant_variants              [variant name, …] in the order the plant used them
/// For a failed run the PI and peak figures cover t_0 … t_K (score.scored_duration): the instants
/// up to the fall, or the whole SSP when the run continued after it; they are null when that is
/// empty (failure before Δ). Any non-finite number is written as null.
nlohmann::json summary_json(const SimulationResult& result, const RunScore& score);

}  // namespace bipedlqr::report
