// One closed-loop experiment of the thesis' programme: design the LQR controller(s) of a schedule,
// simulate the support phase (with an optional actuator fault), score it by the performance index
// (thesis eq. 35). Shared by `bipedlqr simulate`, `sweep`, `reproduce` and the tuner.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "runtime/control/lqr_design.h"
#include "runtime/report/run_summary.h"
#include "runtime/simulate/simulate.h"
#include "runtime/tvlqr/mpc_controller.h"
#include "runtime/tvlqr/tvlqr_design.h"

namespace bipedlqr {

/// How the run's controller is made.
enum class ControllerKind {
  lqr,    ///< infinite-horizon LQR designs at the schedule's times, each acting until the next (default)
  tvlqr,  ///< the finite-horizon time-varying LQR along the SSP, a gain every control period (runtime/tvlqr)
  mpc,    ///< receding-horizon MPC on the TV-LQR's discrete model under the torque limit (runtime/tvlqr)
};
/// "lqr", "tvlqr", "mpc".
const char* to_string(ControllerKind kind);

/// Everything a run depends on; nothing defaults to the thesis (runtime/preset/thesis.h has its
/// settings: thesis::experiment()).
struct ExperimentSpec {
  std::string model;  ///< a compiled model's name (required)
  std::string phase = "right_ssp";
  /// The phase's gait: conditions naming every coordinate of the phase (required).
  gait::GaitConditions gait;
  /// The touchdown phase's gait in a walk when it is not the mirror of `gait`: a limping gait's
  /// other step (a gait file's [next]); unset: the mirror.
  std::optional<gait::GaitConditions> next_gait;
  std::string controller_variant;  ///< variant the controller is designed on; default: the phase
  bool reduced = false;            ///< reduced under-actuated design (free controller_variant)
  ControllerKind controller_kind = ControllerKind::lqr;
  /// TV-LQR: the control period h, s (dividing ssp; the gains are held over each period) and the
  /// terminal weight of its horizon, the SSP.
  double control_period = 1e-3;
  tvlqr::TerminalWeight terminal = tvlqr::TerminalWeight::dare;
  /// MPC: the horizon and the re-solve period (unset: every control period), s; its box is
  /// torque_limit (unset: none). Its command is its whole input (feed-forward included).
  double mpc_horizon = 0.2;
  std::optional<double> mpc_resolve_period;
  double gamma = 1;  ///< R = γ·diag(r_by_input)
  /// Q_ii by state name ("q:<joint>", "qd:<joint>") and R_jj/γ by input (joint) name; a name not
  /// listed weighs 1 (the thesis' Q = I, R = γI).
  std::map<std::string, double> q_by_state, r_by_input;
  double ssp = 0, step = 0;  ///< t_f and Δ, s (> 0, Δ dividing t_f; required)
  OperatingTorque torque = OperatingTorque::inverse_dynamics;
  gait::ReferenceMode reference = gait::ReferenceMode::interpolated;
  std::vector<double> schedule{0.0};  ///< linearization times; each controller acts from its time
  std::vector<FaultEvent> faults;
  bool feedforward = false;
  std::optional<double> torque_limit;  ///< actuator saturation, N·m
  IntegratorOptions integrator;
  std::optional<double> lock_angle;      ///< for a locked controller_variant
  bool detect_falls = true;              ///< fall detection on the model's trunk (SimulationOptions)
  std::optional<double> min_hip_height;  ///< the fall criterion (SimulationOptions), m
  OnFailure on_failure = OnFailure::stop;
  /// The ground under the points but the stance foot (SimulationOptions::ground): unset rigid (they
  /// pass through it), set compliant.
  std::optional<CompliantGround> ground;
};

struct ExperimentResult {
  ExperimentSpec spec;
  SimulationResult sim;
  std::vector<LqrDesign> designs;           ///< one per schedule entry (LQR)
  std::optional<tvlqr::TvlqrDesign> tvlqr;  ///< the TV-LQR design (ControllerKind::tvlqr and mpc)
  std::optional<tvlqr::MpcStats> mpc;       ///< what the MPC did (ControllerKind::mpc)
  /// TV-LQR and MPC: the controller's CPU time per control step, s — the TV-LQR's design
  /// (linearization, discretization, recursion) and the MPC's solves over the run's control steps
  /// (applying a TV-LQR gain online is one product).
  std::optional<double> cpu_per_control_step_s;
  /// report::score_run over the step instants reached (score.metrics is empty when the run failed
  /// before Δ), the `*_actuated` PI over the joints no fault touches; report::summary_json(sim,
  /// score) is the run's JSON summary.
  report::RunScore score;
};

/// The design options of the spec's controller linearized at gait time `at` (s): γ, the weights,
/// the reduced design, the operating torque, Δ and the lock angle of the spec.
LqrDesignOptions design_options(const ExperimentSpec& spec, double at);
/// The simulation options of the spec's run: t_f, Δ, the reference, feed-forward, torque limit,
/// integrator, fall criterion, on-failure action and ground (x0, touchdown: unset); feed-forward is on
/// for the MPC, whose command (u*, K = 0) is its whole input.
SimulationOptions simulation_options(const ExperimentSpec& spec);

/// The MPC's options of the spec: its horizon, re-solve period and torque limit (the box).
tvlqr::MpcOptions mpc_options(const ExperimentSpec& spec);

/// Runs the experiment. Throws InvalidArgument for a bad spec (unknown model or variant, a gait
/// that does not fit the phase, bad weights, sizes, t_f or Δ) and NoSolution when a controller has no stabilizing
/// solution (the message names the design, its time and γ). A run that falls is a result (sim.completed = false), not
/// an error; a numerical failure of a fixed-step integrator says which step would be stable for the fastest closed-loop
/// eigenvalue of the designs.
ExperimentResult run_experiment(const ExperimentSpec& spec);

}  // namespace bipedlqr
