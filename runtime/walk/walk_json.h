// The JSON of a walk and of its Poincaré analysis: the document `bipedlqr walk --json` prints.
#pragma once

#include <nlohmann/json.hpp>

#include "runtime/walk/poincare.h"
#include "runtime/walk/walk.h"

namespace bipedlqr {

/// One step (README, "bipedlqr walk"): phase, start_s, duration_s, stance_foot_x_m, touched_down,
/// step_length_m, touchdown_error_m, touchdown_height_m (null unless touched_down), kinetic_energy_before_j,
/// kinetic_energy_after_j, impact_energy_loss_j, impulse_ns [x, y] (the last three null for a step
/// without a transition), pi_position, pi_velocity (null before Δ), peak_torque_nm {joint: N·m},
/// min_normal_force_n, max_friction_ratio, foot_lift_at_s, foot_slip_at_s (null unless it happened),
/// hip_progress_m, deepest_penetration (null, or {point, depth_m, at_s}), plant_variants,
/// integrator_steps, failure and failure_kind (null, or why the step ends the walk). `transitioned`: the step was
/// followed by a transition (its impact figures are set).
nlohmann::json walk_step_json(const WalkStep& step, bool transitioned);
/// The walk: its inputs (model, first_phase, steps_requested, the controller's keys of
/// experiment_json.h's add_controller_json, gamma, ssp_s, step_s, touchdown, dsp,
/// min_step_fraction, max_overrun, friction, fault_step, ground: experiment_json.h's ground_json), status ("completed"
/// | "failed"), steps_completed, failure (null or the cause), failure_kind (null or "fall", "integrator",
/// "no-touchdown", "foot-lift", "foot-slip", "backward-step"), failed_step (1-based, null), steps [...],
/// hip_progress_m (the walk's total), designs, wall_time_s.
nlohmann::json walk_json(const WalkResult& walk);
/// The Poincaré analysis: map_steps, fixed_point_found, iterations, map_evaluations, residual,
/// fixed_point {state: value} (null unless found), floquet_multipliers [[re, im], …],
/// spectral_radius, stable (null unless a fixed point was found), message (null or text),
/// wall_time_s; residual is null when the map was never evaluated.
nlohmann::json poincare_json(const PoincareResult& poincare);

}  // namespace bipedlqr
