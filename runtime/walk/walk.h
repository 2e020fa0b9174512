// A walk of many steps: single support phases alternating with the touchdown between them. Each
// step is one closed-loop run (simulate) of its phase with the controller designed for that phase
// and the gait of that phase (the other phase walks the mirrored gait and design), its reference
// starting at the step's start; the step ends at touchdown (an event, or the thesis' switch at t_f),
// and the next starts from the impact map's post-impact state (or, as the thesis assumes, exactly
// on its reference). Along every step the stance foot's ground reaction is checked: a normal force
// below zero (the foot would lift) or a friction ratio above the coefficient (it would slip) ends
// the walk, as does a fall, a numerical failure or a step without touchdown.
//
// Assumptions: a rigid, flat ground at the stance foot's height; a stance foot that is a point
// (a pin joint) and neither lifts nor slips while the checks hold; the impact is rigid, plastic and
// instantaneous (runtime/walk/impact.h); points of the swing leg that pass below the ground are
// reported, not stopped — unless the step spec's ground is compliant (ExperimentSpec::ground, given
// to every step: runtime/simulate/ground_model.h), which holds them up with a spring, a damper and
// friction, and whose force on them the stance foot's reaction accounts for. The walk's coordinates of step k are its
// phase's, with the stance foot at the origin; WalkStep::stance_foot places it in the walk's world frame.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "runtime/experiment/experiment.h"
#include "runtime/metrics/performance_index.h"
#include "runtime/simulate/simulate.h"
#include "runtime/walk/ground_contact.h"

namespace bipedlqr {

enum class TouchdownMode {
  event,  ///< the swing foot's height crosses zero downwards (SimulationOptions::touchdown)
  time,   ///< the step ends at t_f wherever the foot is (the thesis' switch)
};
/// "event", "time".
const char* to_string(TouchdownMode mode);
/// The inverse of to_string; throws InvalidArgument naming `what` (e.g. the option) otherwise.
TouchdownMode parse_touchdown_mode(std::string_view name, std::string_view what = "touchdown mode");

enum class DoubleSupportMode {
  impact,  ///< the rigid plastic impact map, then the relabelling (runtime/walk/impact.h)
  reset,   ///< the thesis' assumption: the next step starts exactly on its reference, x*(0)
};
/// "impact", "reset".
const char* to_string(DoubleSupportMode mode);
/// The inverse of to_string; throws InvalidArgument naming `what` (e.g. the option) otherwise.
DoubleSupportMode parse_double_support_mode(std::string_view name, std::string_view what = "double support mode");

/// Why a walk ended before its last step.
enum class WalkFailure {
  none,
  fall,           ///< the trunk tilted or the hip dropped past the fall criterion
  integrator,     ///< a non-finite or exploding state, the integrator's budget
  no_touchdown,   ///< the swing foot did not land in the step's window
  foot_lift,      ///< the stance foot's normal force went below zero
  foot_slip,      ///< the stance foot's friction ratio exceeded the coefficient
  backward_step,  ///< the swing foot touched down at or behind the stance foot
};
/// "none", "fall", "integrator", "no-touchdown", "foot-lift", "foot-slip", "backward-step".
const char* to_string(WalkFailure failure);

struct WalkSpec {
  /// The first step as one experiment: the model, the first stance phase and its gait, the
  /// controller's design (variant, γ, weights, schedule, operating torque), t_f and Δ, the
  /// reference, faults, feed-forward, torque limit, integrator, fall criterion and ground (rigid,
  /// or compliant under the swing side: every step's). Its faults
  /// happen in step fault_step at their time in that step; later steps start with them (the
  /// joint stays failed; a locked one at the angle the relabelling gives it). A free joint takes
  /// part in the impact, a locked one stays locked through it. A failed joint must be a coordinate
  /// of both phases (not a stance ankle).
  ExperimentSpec step;
  int steps = 1;       ///< ≥ 1
  int fault_step = 0;  ///< 0-based, < steps
  TouchdownMode touchdown = TouchdownMode::event;
  DoubleSupportMode dsp = DoubleSupportMode::impact;
  double min_step_fraction = 0.5;  ///< touchdown counts from this fraction of t_f on, in (0, 1)
  /// A step may last up to t_f · (1 + max_overrun) (event mode), in [0, kMaxTouchdownOverrun].
  double max_overrun = 0.5;
  /// The friction coefficient μ of the stance foot: a step whose |F_t| / F_n exceeds it slips. > 0;
  /// unset: no slip check (the ratio is still reported).
  std::optional<double> friction;
};

/// One step of a walk.
struct WalkStep {
  std::string phase;
  double start_time = 0;          ///< s, walk time at the step's start
  double duration = 0;            ///< s, from its start to its touchdown (or failure)
  Eigen::Vector2d stance_foot{};  ///< m, the stance foot in the walk's world frame
  bool touched_down = false;      ///< the step ended by touchdown (event) or at t_f (time)
  /// Why the step ends the walk: its run failed (fall, numerical failure, no touchdown), the
  /// stance foot lifted or slipped (the step, its run's trajectory included, then ends at that
  /// sample), or it touched down at or behind the stance foot; none otherwise.
  WalkFailure failure_kind = WalkFailure::none;
  std::string failure;
  /// At the step's end, in its phase's frame: the swing foot's position (m; its height is zero
  /// after an event touchdown, not after a switch at t_f, where the world frame's next stance foot
  /// is still put on the ground line) and its distance from the gait's landing point (the swing
  /// foot of the reference's final pose r(t_f)).
  Eigen::Vector2d touchdown_point{};
  double step_length = 0;      ///< m, touchdown_point.x(): forward from the stance foot
  double touchdown_error = 0;  ///< m
  /// Kinetic energy before and after the transition to the next step, J. With DoubleSupportMode::
  /// reset "after" is that of the next step's reference start state (the reset's change).
  double kinetic_energy_before = 0, kinetic_energy_after = 0;
  Eigen::Vector2d impulse{};  ///< N·s, the ground's impulse on the landing foot (impact mode)
  /// Eq. (35) over the step instants t_k ≤ min(duration, t_f); empty if the step ended before Δ.
  std::optional<metrics::PerformanceIndex> pi;
  std::vector<std::string> joint_names;  ///< the phase's coordinates: peak_torque's order
  Eigen::VectorXd peak_torque;           ///< N·m, max |u_j| over every sample
  /// The stance foot's ground reaction over every sample (runtime/walk/ground_contact.h).
  double min_normal_force = 0;    ///< N
  double max_friction_ratio = 0;  ///< |F_t| / F_n (inf where F_n ≤ 0)
  /// The first sample (step time, s) where the normal force is below zero, or the friction ratio
  /// above WalkSpec::friction.
  std::optional<double> foot_lift_time, foot_slip_time;
  /// The trunk's lower end (the hip), or the centre of mass for a model without a trunk: its
  /// forward travel over the step, m.
  double hip_progress = 0;
  /// The deepest point of the swing side below the ground over the step, if any went below.
  std::optional<GroundPenetration> deepest_penetration;
  double deepest_penetration_time = 0;  ///< s, step time
  SimulationResult run;                 ///< the step's closed-loop run (its time starts at 0)
};

struct WalkResult {
  WalkSpec spec;
  bool completed = false;  ///< every step touched down and no check failed
  int steps_completed = 0;
  WalkFailure failure_kind = WalkFailure::none;
  std::string failure;   ///< the cause, empty when completed
  int failed_step = -1;  ///< 0-based index of the step that failed, −1
  std::vector<WalkStep> steps;
  int designs = 0;  ///< controller designs solved (one per phase and schedule time)
  /// TV-LQR and MPC walks: the sweeps that made the two phases' designs periodic through the
  /// impact (tvlqr::close_cycle), and the MPC's solves over the whole walk.
  int cycle_sweeps = 0;
  std::optional<tvlqr::MpcStats> mpc;
  double wall_time_s = 0;
};

/// A walk's machinery: the phases, their gaits and the cached controller designs. Designs are
/// solved on first use, once per phase.
class Walker {
 public:
  /// Validates the spec. Throws InvalidArgument for bad input (steps < 1, fault_step outside the
  /// walk, min_step_fraction outside (0, 1), max_overrun outside [0, 10], friction ≤ 0 or not
  /// finite, a compliant ground's parameter ≤ 0 or not finite, a fault on a joint the phase does
  /// not have, a failed joint that is not a joint of both phases, a phase without a touchdown
  /// phase, a gait that does not fit the phases) and
  /// whatever run_experiment's checks throw for the step spec.
  explicit Walker(WalkSpec spec);

  const WalkSpec& spec() const { return spec_; }
  /// The phase of step k: the spec's phase for even k, its touchdown phase for odd k.
  const std::string& phase(int k) const { return phases_[static_cast<std::size_t>(k % 2)]; }

  /// The whole walk. A step that fails ends it; NoSolution if a design has no stabilizing solution.
  WalkResult walk();

  /// Step k (its phase, faults and controller) from x0 (its phase's coordinates; default the
  /// reference's start at rest), starting at walk time `start_time`.
  WalkStep run_step(int k, const std::optional<Eigen::VectorXd>& x0, double start_time = 0);
  /// Step k with the given faults (step times), controller schedule (default: the step's
  /// designs, controllers(k)) and supervisor instead of the spec's faults (runtime/fault builds the
  /// fault-tolerant walk on it). The schedule and supervisor must outlive the call.
  WalkStep run_step(int k, const std::optional<Eigen::VectorXd>& x0, double start_time,
                    const std::vector<FaultEvent>& faults, const std::vector<ScheduledController>* schedule,
                    Supervisor* supervisor);
  /// The gait of step k's phase.
  const gait::Gait& gait(int k) const { return gaits_[static_cast<std::size_t>(k % 2)]; }
  /// The controllers designed for step k's phase (solved on first use).
  const std::vector<ScheduledController>& controllers(int k);
  /// The start state of step k + 1 from the end state x_end of step k (its phase's coordinates):
  /// the impact map, relabelled, or with DoubleSupportMode::reset the next step's reference start.
  /// The plant at the step's end is figures->run's last variant when given, else the spec's faulted
  /// variant for a step after the fault step, else the phase. Fills the transition's figures
  /// (energies, impulse) into `figures` unless it is null.
  Eigen::VectorXd transition(int k, const Eigen::VectorXd& x_end, WalkStep* figures = nullptr) const;
  /// The state at the start of step k's reference: x*(0) of its phase (q of the gait's first
  /// sample; q̇ = 0, the tabulated backward differences' first value, or with the polynomial
  /// reference the gait's own velocity — a designed gait starts moving).
  Eigen::VectorXd reference_start(int k) const;
  int designs() const { return designs_; }
  /// TV-LQR and MPC walks (ControllerKind::tvlqr, mpc): the TV-LQR of step k's phase, designed once
  /// for both phases along their gaits at the spec's control period and joined at each touchdown by
  /// the transition linearized by central differences about the reference's end (the impact map and
  /// relabelling; constant with DoubleSupportMode::reset), so that each step's terminal cost is the
  /// next step's cost to go (tvlqr::close_cycle: the walk's periodic TV-LQR).
  const tvlqr::TvlqrDesign& tvlqr_design(int k);
  int cycle_sweeps() const { return cycle_sweeps_; }

 private:
  WalkSpec spec_;
  std::vector<std::string> phases_;                            // [0]: the first phase, [1]: the other
  std::vector<gait::Gait> gaits_;                              // per phase
  std::vector<std::string> controller_variant_;                // per phase
  std::vector<std::vector<ScheduledController>> controllers_;  // per phase, empty until designed
  int designs_ = 0;
  std::vector<tvlqr::TvlqrDesign> tvlqr_;  // per phase, empty until designed
  int cycle_sweeps_ = 0;
  std::optional<tvlqr::MpcStats> mpc_stats_;  // summed over the steps of an MPC walk
};

}  // namespace bipedlqr
