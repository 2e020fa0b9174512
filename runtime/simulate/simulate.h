// Closed-loop simulation of the nonlinear biped over one support phase (thesis Fig. 17–18): the
// regulator presents the reference r(t), the controller applies u = K (r − x) (+ u* with
// feed-forward, thesis eq. 34), a controller schedule switches gains at given gait times, and a
// fault event turns a joint free or locked (switching the plant to that generated variant with a
// consistent state). The plant is always a generated variant's nonlinear model.
//
// A run that falls (non-finite state, torso tilt past a limit, hip below a height) ends there and
// is reported `failed` with the time and the cause; simulate() does not throw for it.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "runtime/gait/reference.h"
#include "runtime/metrics/trajectory.h"
#include "runtime/model/model_registry.h"
#include "runtime/simulate/integrator.h"

namespace bipedlqr {

/// A gain acting on named states ("q:<joint>", "qd:<joint>") and driving named joints.
struct ControllerDesign {
  Eigen::MatrixXd K;                     ///< inputs × states
  std::vector<std::string> state_names;  ///< K's columns
  std::vector<std::string> input_names;  ///< K's rows: joint names
  Eigen::VectorXd u_star;                ///< operating torque, applied with feed-forward
  std::string label;                     ///< for reports
};

/// The controller designed for gait time `start` acts from `start` until the next entry.
struct ScheduledController {
  double start = 0;
  ControllerDesign design;
};

enum class FaultKind { free, locked };
/// "free", "locked".
const char* to_string(FaultKind kind);
/// The inverse of to_string; throws InvalidArgument naming `what` (e.g. the option) otherwise.
FaultKind parse_fault_kind(std::string_view name, std::string_view what = "fault kind");

/// At `time` the actuator of `joint` fails: it swings free (type II) or locks (type I, at
/// `lock_angle`, default its angle at that time; the lock is an impulse on that joint alone, so the
/// other coordinates' generalized momentum is kept).
struct FaultEvent {
  double time = 0;
  FaultKind kind = FaultKind::free;
  std::string joint;
  std::optional<double> lock_angle;
};

struct SimulationOptions {
  double duration = gait::kThesisSspDuration;  ///< t_f, s
  double step = gait::kThesisStep;             ///< Δ: reference samples and metric instants, s
  gait::ReferenceMode reference = gait::ReferenceMode::interpolated;
  bool feedforward = false;            ///< add the active controller's u*
  std::optional<double> torque_limit;  ///< symmetric actuator saturation, N·m
  IntegratorOptions integrator;
  double max_torso_tilt = 1.0;  ///< rad from vertical (the link named "torso")
  double min_hip_height = 0.4;  ///< m (the first point whose name contains "hip")
  /// Initial state in the phase's coordinates; default x*(0): the gait's first sample at rest.
  std::optional<Eigen::VectorXd> x0;
};

struct SimulationResult {
  bool completed = false;
  double failed_at = 0;  ///< s, when !completed
  std::string failure;   ///< the cause, when !completed
  /// Every accepted step and every step instant; the torque per joint is what the plant receives
  /// (zero on a joint whose actuator has failed, whatever the controller commands).
  metrics::Trajectory trajectory;
  std::vector<std::string> plant_variants;  ///< the plant's variant in each stretch, in order
  long steps = 0, rhs_calls = 0;
  double wall_time_s = 0;
};

/// Runs one support phase of `model`. The gait must name the phase's joints. Throws
/// InvalidArgument for bad input: Δ or t_f ≤ 0, Δ not dividing t_f, an empty or out-of-order
/// schedule (the first entry must start at 0), a gain whose size or names do not fit, an unknown
/// fault joint, more than one fault, a bad x0.
SimulationResult simulate(const Model& model, const std::string& phase, const gait::Gait& gait,
                          const std::vector<ScheduledController>& schedule, const std::vector<FaultEvent>& faults,
                          const SimulationOptions& options);

}  // namespace bipedlqr
