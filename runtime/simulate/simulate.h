// Closed-loop simulation of the nonlinear biped over one support phase (thesis Fig. 17–18): the
// regulator presents the reference r(t), the controller applies u = K (r − x) (+ u* with
// feed-forward, thesis eq. 34), a controller schedule switches gains at given gait times, and a
// fault event turns a joint free or locked (switching the plant to that generated variant with a
// consistent state). The plant is always a generated variant's nonlinear model.
//
// A run that falls (non-finite state, trunk tilt past a limit, hip below a height) ends there and
// is reported `failed` with the time and the cause; simulate() does not throw for it.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "runtime/gait/gait_samples.h"
#include "runtime/gait/reference.h"
#include "runtime/metrics/trajectory.h"
#include "runtime/model/model_registry.h"
#include "runtime/simulate/ground_model.h"
#include "runtime/simulate/integrator.h"
#include "runtime/simulate/supervisor.h"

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

enum class FaultKind { free, locked, repair };
/// "free", "locked", "repair".
const char* to_string(FaultKind kind);
/// The inverse of to_string; throws InvalidArgument naming `what` (e.g. the option) otherwise.
FaultKind parse_fault_kind(std::string_view name, std::string_view what = "fault kind");

/// At `time` the actuator of `joint` fails: it swings free (type II) or locks (type I, at
/// `lock_angle`, default its angle at that time; the lock is an impulse on that joint alone, so the
/// other coordinates' generalized momentum is kept); or it is repaired (its motor drives it again,
/// a seized joint let go at rest and a brake released).
struct FaultEvent {
  double time = 0;
  FaultKind kind = FaultKind::free;
  std::string joint;
  std::optional<double> lock_angle;
};

/// What a run does when the biped falls.
enum class OnFailure {
  stop,             ///< end the run there (default)
  continue_to_end,  ///< "continue": integrate on to t_f, as the thesis' permeable ground plane did
};
/// "stop", "continue".
const char* to_string(OnFailure action);
/// The inverse of to_string; throws InvalidArgument naming `what` (e.g. the option) otherwise.
OnFailure parse_on_failure(std::string_view name, std::string_view what = "on-failure action");

/// Why a run failed.
enum class FailureKind {
  none,          ///< it did not
  fall,          ///< the biped fell: its trunk tilted or the hip dropped past its limit
  integrator,    ///< a numerical failure: a non-finite or exploding state, the step budget, CVODE
  no_touchdown,  ///< a run that ends at touchdown (SimulationOptions::touchdown) saw none in its window
};
/// "none", "fall", "integrator", "no-touchdown".
const char* to_string(FailureKind kind);

/// A state the integrator produced rather than the biped: beyond these it is a numerical failure
/// (an unstable fixed step, say), not a fall. No motion of a biped comes near them.
inline constexpr double kExplodingAngle = 1e3;  ///< |q_j|, rad
inline constexpr double kExplodingRate = 1e3;   ///< |q̇_j|, rad/s

/// The default budget of accepted integrator steps for a whole run (SimulationOptions::max_run_steps).
/// The thesis' runs take a few hundred RODAS steps and RK4 at its default step 10⁻⁴ s needs 10⁵ over
/// a 10 s SSP; 5·10⁵ RK4 steps take about 3 s here and a trajectory of about 100 MB (every accepted
/// step is recorded), so no run can take minutes or exhaust memory.
inline constexpr long kMaxRunSteps = 500'000;

/// Touchdown as an event: the swing foot's height above the ground line (the stance foot's, y = 0;
/// the swing foot is the last point of the phase's joint_positions kernel) crossing zero downwards.
/// Only crossings that start at or after min_fraction · t_f count, so that a foot scuffing the
/// ground at lift-off does not end the step. The step may outlast the gait: past t_f the reference
/// holds its last sample, up to t_f · (1 + max_overrun); a run that sees no touchdown by then fails
/// (FailureKind::no_touchdown). The crossing is bracketed between two accepted steps, located on
/// their cubic Hermite interpolant and then polished by Newton steps on the event time, each
/// integrating afresh from the bracket's start, so that the reported state is the integrator's own
/// and the foot's height there is zero to about 1e-12 m.
/// On a compliant ground (SimulationOptions::ground) the swing foot takes part in the contact all
/// along the step (the scuffing of a gait that drags it is resisted), and the event is the same: the
/// foot arriving at the ground's undeformed surface y = 0 from above, at or after min_fraction · t_f,
/// whether or not other points touch. A foot that is in the ground at min_fraction · t_f (the ground
/// holding it a little below y = 0) must leave it and come down again to touch down. At the event
/// the foot's spring is unstretched: the step ends before the contact acts on the landing foot (in a
/// walk the rigid impact map takes over).
struct TouchdownEvent {
  double min_fraction = 0.5;  ///< in (0, 1)
  double max_overrun = 0.5;   ///< in [0, kMaxTouchdownOverrun]
};
/// The longest a step may wait for its touchdown: t_f · (1 + 10). A run's cuts (every Δ) are laid
/// out up to its end, so the bound also bounds their memory.
inline constexpr double kMaxTouchdownOverrun = 10;

/// Where a run ended by touchdown: the time, the phase state [q; q̇] (the phase's full variant's
/// coordinates) and the swing foot's height there (m, the event function's residual).
struct TouchdownState {
  double time = 0;
  Eigen::VectorXd x;
  double height = 0;
};

struct SimulationOptions {
  double duration = 0;  ///< t_f, s (> 0; required)
  double step = 0;      ///< Δ: reference samples and metric instants, s (> 0, dividing t_f; required)
  gait::ReferenceMode reference = gait::ReferenceMode::interpolated;
  bool feedforward = false;            ///< add the active controller's u*
  std::optional<double> torque_limit;  ///< symmetric actuator saturation, N·m
  IntegratorOptions integrator;
  /// Accepted integrator steps over the whole run (integrator.max_steps bounds one stretch); a run
  /// that needs more stops where the budget is spent, a FailureKind::integrator failure. ≥ 1.
  long max_run_steps = kMaxRunSteps;
  /// Fall detection: the run fails (FailureKind::fall) when the model's trunk (Model::trunk_link: the
  /// link table's [model] trunk, or its root link where the legs meet) tilts more than max_trunk_tilt
  /// from vertical or its lower end, the hip, drops below min_hip_height. A model without a trunk is
  /// refused unless detect_falls is false.
  bool detect_falls = true;
  double max_trunk_tilt = 1.0;  ///< rad from vertical, > 0
  /// m; default: half the trunk's lower end's height in the home pose (every link vertical), i.e.
  /// of the model's own standing hip height.
  std::optional<double> min_hip_height;
  OnFailure on_failure = OnFailure::stop;
  /// Initial state in the phase's coordinates; default x*(0), the reference at t = 0: the gait's
  /// first sample, at rest for the tabulated references (their backward differences start at zero)
  /// and at the gait's own velocity for the polynomial one.
  std::optional<Eigen::VectorXd> x0;
  /// When set, the run ends at touchdown instead of t_f (see TouchdownEvent).
  std::optional<TouchdownEvent> touchdown;
  /// The ground under every point but the stance foot. Unset: rigid at the stance foot only, the
  /// other points pass through it (the thesis' permeable ground plane). Set: the spring–damper–
  /// friction contact of runtime/simulate/ground_model.h acts on every point of the phase's variant
  /// below y = 0, the plant's q̈ = D⁻¹ (B u − b + τ_c) with τ_c = Σ J_pᵀ F_p, and the implicit
  /// integrators' Jacobian includes the contact's. rk4 and dopri5 work too, but a point pressed hard
  /// into the ground makes the contact stiff for them (see ground_model.h: steps of 1e-4 s or less).
  std::optional<CompliantGround> ground;
  /// Sampled every supervisor->period() s from t = 0 (runtime/simulate/supervisor.h); not owned.
  Supervisor* supervisor = nullptr;
};

/// What changed the plant during a run, in order: "free:<joint>", "locked:<joint>",
/// "repair:<joint>" (the faults), "brake:<joint>", "release:<joint>" (the supervisor's), and
/// "ignored brake:<joint>" / "ignored release:<joint>" where the plant could not.
struct PlantEvent {
  double time = 0;  ///< s
  std::string what;
  /// A fault's event ("free:", "locked:", "repair:"), not the supervisor's.
  bool is_fault() const {
    return what.rfind("free:", 0) == 0 || what.rfind("locked:", 0) == 0 || what.rfind("repair:", 0) == 0;
  }
};

struct SimulationResult {
  /// The run's t_f and Δ, s: copied from SimulationOptions by simulate(). What the reports of a
  /// run (report::score_run, the plots) read, so that they score the instants the run had.
  double duration = 0, step = 0;
  bool completed = false;
  /// The first failure: its time (s), its cause and kind. With OnFailure::continue_to_end a fall
  /// does not end the run, and the trajectory goes on to t_f (or to a later numerical failure).
  double failed_at = 0;
  std::string failure;
  FailureKind failure_kind = FailureKind::none;
  /// Every accepted step and every step instant; the torque per joint is what the plant receives
  /// (zero on a joint whose actuator has failed, whatever the controller commands).
  metrics::Trajectory trajectory;
  std::vector<std::string> plant_variants;  ///< the plant's variant in each stretch, in order
  std::vector<int> plant_of_sample;         ///< per trajectory sample: its index in plant_variants
  std::vector<PlantEvent> plant_events;
  int controller_switches = 0;  ///< schedules the supervisor switched to
  /// Set when SimulationOptions::touchdown ended the run (completed is then true). The trajectory's
  /// last sample is the touchdown; it may lie before or after t_f.
  std::optional<TouchdownState> touchdown;
  long steps = 0, rhs_calls = 0;
  double wall_time_s = 0;
};

/// Runs one support phase of `model`. The gait must name the phase's joints. Throws
/// InvalidArgument for bad input: Δ or t_f ≤ 0 or not finite, Δ not dividing t_f, a bad fall criterion, an empty or
/// out-of-order schedule (the first entry must start at 0), a gain whose size or names do not fit, an unknown fault
/// joint, faults out of time order, a fault while another joint has failed (the model's variants have one passive
/// joint), a repair of a joint that has not failed, a supervisor's period ≤ 0 or a schedule of other start times, a bad
/// x0, max_run_steps < 1, a touchdown min_fraction outside (0, 1) or a max_overrun outside [0, kMaxTouchdownOverrun], a
/// compliant ground whose parameters are not all finite and > 0.
SimulationResult simulate(const Model& model, const std::string& phase, const gait::Gait& gait,
                          const std::vector<ScheduledController>& schedule, const std::vector<FaultEvent>& faults,
                          const SimulationOptions& options);

/// The step instants of `result`'s run, from its own duration and step: what a report of a run
/// reads. Throws InvalidArgument (the message starts with `caller`) if either is not finite or ≤ 0
/// (a result that simulate() did not fill) or the step does not divide the duration.
gait::StepGrid run_step_grid(const SimulationResult& result, std::string_view caller);

}  // namespace bipedlqr
