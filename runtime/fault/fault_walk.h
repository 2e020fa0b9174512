// A fault-tolerant walk: a walk of many steps (runtime/walk/walk.h) with faults at any time in it,
// several faults and repairs, and a supervisor (runtime/fault/fault_supervisor.h) that detects them
// from the sensors and switches the controller and the brakes. Before a detection the walk's own
// (nominal) controller acts — its LQR designs, its periodic TV-LQR, or its MPC (step.controller_kind),
// the MPC sampled beside the supervisor (runtime/fault/composed_supervisor.h) — and without a
// reaction (FaultStrategy::none) it keeps acting, on the healthy model's designs, after one.
//
// Assumptions beyond the walk's: the controller acts on the plant's state as the thesis' does (the
// sensor noise corrupts what the detector sees); the model's variants have one passive joint, so one
// joint is failed (or braked) at a time; a failed joint must be a joint of both phases; a joint the
// supervisor brakes is held by the locked variant, the lock an impulse on that joint alone, and
// stays held through the impact (the locked impact map) until released.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "runtime/fault/fault_events.h"
#include "runtime/fault/fault_supervisor.h"
#include "runtime/walk/walk.h"

namespace bipedlqr {

struct FaultWalkSpec {
  WalkSpec walk;                  ///< the walk; walk.step.faults must be empty (the faults are below)
  std::vector<WalkFault> faults;  ///< in the walk's order (check_walk_faults)
  FaultStrategy strategy = FaultStrategy::switching;
  DetectionOptions detection;
  BrakeOptions brakes;
  MjlsOptions mjls;
  double bumpless_time = 0.05;  ///< s (SupervisorAction::bumpless_time)
  double lock_bucket = 0.05;    ///< rad (ModeControllers)
  bool record_samples = false;  ///< the supervisor's samples as trajectory rows (Supervisor::record_samples)
};

struct FaultWalkResult {
  WalkResult walk;
  std::vector<PlantEvent> plant_events;  ///< the plant's changes, at walk times
  std::vector<ModeChange> modes;         ///< the supervisor's, at walk times
  std::vector<DetectedFault> detections;
  /// The first fault that happened (walk time), the first detection after it and its latency;
  /// whether that detection named its joint and kind.
  std::optional<double> fault_time, detection_latency;
  bool detected_correctly = false;
  /// Declarations with no fault present (or before the first one), or naming a healthy joint.
  int false_alarms = 0;
  std::vector<std::string> faults_not_reached;  ///< faults the walk ended (or stepped past) before
  /// Over the steps: the mean position PI (eq. 35) of the steps that reached Δ (unset: none did),
  /// the worst touchdown error of the steps that touched down (m; unset: none did), the largest
  /// torque any joint received (N·m).
  std::optional<double> mean_pi_position, worst_touchdown_error;
  double peak_torque = 0;
  double design_s = 0, simulate_s = 0, detect_s = 0;  ///< wall time
  /// The MJLS solves this walk made (sweeps, the largest coupled residual); none when they were cached.
  std::vector<MjlsReport> mjls;
  // walk.mpc: an MPC walk's solves while the MPC was in control; walk.cycle_sweeps: the TV-LQR's.
  // design_s includes the walk's TV-LQR design where this walk made it (once per walker).
};

/// The joints that can fail in `walker`'s walk: coordinates of both phases.
std::vector<std::string> failable_joints(const Walker& walker);

/// Runs the walk. `controllers` (optional, for reuse across walks of one spec's walker settings)
/// must belong to `walker`. Throws InvalidArgument for a bad spec (the faults, the detection, brake
/// and MJLS options, what Walker checks, an MPC's control period and a detection period of which
/// neither is a whole multiple of the other) and NoSolution when a design has no stabilizing solution.
FaultWalkResult run_fault_walk(const FaultWalkSpec& spec, Walker& walker, ModeControllers& controllers);
/// The same with its own walker and controllers.
FaultWalkResult run_fault_walk(const FaultWalkSpec& spec);

}  // namespace bipedlqr
