// An experiment as JSON: the inputs that made it and the documented summary of its run — the
// document `bipedlqr simulate --json` prints, a row of `sweep`, a run of `reproduce`.
#pragma once

#include <nlohmann/json.hpp>

#include "runtime/experiment/experiment.h"

namespace bipedlqr {

/// The spec, every field with its unit in the key (lower-case enum values; non-finite → null):
///   model, phase, controller ("full" | "reduced" | "tvlqr" | "mpc"; with "tvlqr" and "mpc" also
///   control_period_s and terminal_weight ("dare" | "zero"), with "mpc" mpc_horizon_s and
///   mpc_resolve_period_s), controller_variant (the variant designed on),
///   gamma, q_by_state, r_by_input (weights by name; absent names weigh 1), ssp_s, step_s,
///   operating_torque, reference, schedule_s [linearization times], faults [{kind, joint, time_s,
///   lock_angle_rad (null: its angle then)}], feedforward, torque_limit_nm (null: none),
///   integrator {kind, rtol, atol, dt_s (rk4's step)}, lock_angle_rad, fall_detection, min_hip_height_m (null: the
///   model's own default), on_failure ("stop" | "continue"), ground (ground_json), gait {joint_names,
///   q0_rad, qf_rad, qd0_rad_s, qdf_rad_s}.
nlohmann::json spec_json(const ExperimentSpec& spec);
/// spec_json's keys of the controller into `j`: controller, and for tvlqr and mpc control_period_s
/// and terminal_weight, for mpc mpc_horizon_s and mpc_resolve_period_s (a walk's and a fault study's
/// document name their controller with them).
void add_controller_json(nlohmann::json& j, const ExperimentSpec& spec);

/// The ground of a run: {kind: "rigid"} (unset), or {kind: "compliant", stiffness_n_m,
/// damping_n_s_m, friction, slip_velocity_m_s}.
nlohmann::json ground_json(const std::optional<CompliantGround>& ground);

/// report::summary_json of the run (README, "bipedlqr simulate") with "inputs": spec_json(spec); a
/// TV-LQR run adds cpu_per_control_step_s and "tvlqr": {knots, design_time_s, max_abs_gain,
/// max_abs_feedforward_nm, terminal_nres}.
nlohmann::json experiment_json(const ExperimentResult& result);

}  // namespace bipedlqr
