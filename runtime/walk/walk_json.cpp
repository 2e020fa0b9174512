#include "runtime/walk/walk_json.h"

#include "runtime/experiment/experiment_json.h"
#include "runtime/report/json_values.h"

namespace bipedlqr {

using nlohmann::json;
using report::json_number;

namespace {
json optional_number(const std::optional<double>& v) { return v ? json_number(*v) : json(nullptr); }
}  // namespace

json walk_step_json(const WalkStep& s, bool transitioned) {
  json j;
  j["phase"] = s.phase;
  j["start_s"] = json_number(s.start_time);
  j["duration_s"] = json_number(s.duration);
  j["stance_foot_x_m"] = json_number(s.stance_foot.x());
  j["touched_down"] = s.touched_down;
  j["step_length_m"] = s.touched_down ? json_number(s.step_length) : json(nullptr);
  j["touchdown_error_m"] = s.touched_down ? json_number(s.touchdown_error) : json(nullptr);
  j["touchdown_height_m"] = s.touched_down ? json_number(s.touchdown_point.y()) : json(nullptr);
  j["kinetic_energy_before_j"] = transitioned ? json_number(s.kinetic_energy_before) : json(nullptr);
  j["kinetic_energy_after_j"] = transitioned ? json_number(s.kinetic_energy_after) : json(nullptr);
  j["impact_energy_loss_j"] =
      transitioned ? json_number(s.kinetic_energy_before - s.kinetic_energy_after) : json(nullptr);
  j["impulse_ns"] =
      transitioned ? json::array({json_number(s.impulse.x()), json_number(s.impulse.y())}) : json(nullptr);
  j["pi_position"] = s.pi ? json_number(s.pi->position) : json(nullptr);
  j["pi_velocity"] = s.pi ? json_number(s.pi->velocity) : json(nullptr);
  json torque = json::object();
  for (std::size_t i = 0; i < s.joint_names.size(); ++i)
    torque[s.joint_names[i]] = json_number(s.peak_torque[static_cast<Eigen::Index>(i)]);
  j["peak_torque_nm"] = torque;
  j["min_normal_force_n"] = json_number(s.min_normal_force);
  j["max_friction_ratio"] = json_number(s.max_friction_ratio);
  j["foot_lift_at_s"] = optional_number(s.foot_lift_time);
  j["foot_slip_at_s"] = optional_number(s.foot_slip_time);
  j["hip_progress_m"] = json_number(s.hip_progress);
  j["deepest_penetration"] = s.deepest_penetration ? json{{"point", s.deepest_penetration->point},
                                                          {"depth_m", json_number(s.deepest_penetration->depth)},
                                                          {"at_s", json_number(s.deepest_penetration_time)}}
                                                   : json(nullptr);
  j["plant_variants"] = s.run.plant_variants;
  j["integrator_steps"] = s.run.steps;
  j["failure"] = s.failure.empty() ? json(nullptr) : json(s.failure);
  j["failure_kind"] = s.failure_kind == WalkFailure::none ? json(nullptr) : json(to_string(s.failure_kind));
  return j;
}

json walk_json(const WalkResult& w) {
  const WalkSpec& s = w.spec;
  json j;
  j["model"] = s.step.model;
  j["first_phase"] = s.step.phase;
  j["steps_requested"] = s.steps;
  add_controller_json(j, s.step);
  j["gamma"] = json_number(s.step.gamma);
  j["ssp_s"] = json_number(s.step.ssp);
  j["step_s"] = json_number(s.step.step);
  j["touchdown"] = to_string(s.touchdown);
  j["dsp"] = to_string(s.dsp);
  j["min_step_fraction"] = json_number(s.min_step_fraction);
  j["max_overrun"] = json_number(s.max_overrun);
  j["friction"] = optional_number(s.friction);
  j["fault_step"] = s.step.faults.empty() ? json(nullptr) : json(s.fault_step + 1);
  j["ground"] = ground_json(s.step.ground);
  j["status"] = w.completed ? "completed" : "failed";
  j["steps_completed"] = w.steps_completed;
  j["failure"] = w.completed ? json(nullptr) : json(w.failure);
  j["failure_kind"] = w.completed ? json(nullptr) : json(to_string(w.failure_kind));
  j["failed_step"] = w.failed_step < 0 ? json(nullptr) : json(w.failed_step + 1);
  json steps = json::array();
  double progress = 0;
  for (std::size_t k = 0; k < w.steps.size(); ++k) {
    const bool transitioned = static_cast<int>(k) < w.steps_completed;
    steps.push_back(walk_step_json(w.steps[k], transitioned));
    progress += w.steps[k].hip_progress;
  }
  j["steps"] = steps;
  j["hip_progress_m"] = json_number(progress);
  j["designs"] = w.designs;
  if (s.step.controller_kind != ControllerKind::lqr) j["cycle_sweeps"] = w.cycle_sweeps;
  if (w.mpc)
    j["mpc"] = json{{"solves", w.mpc->solves},
                    {"unconstrained_solves", w.mpc->unconstrained_solves},
                    {"active_set_solves", w.mpc->active_set_solves},
                    {"iterations_mean", json_number(w.mpc->iterations_per_constrained_solve())},
                    {"iterations_max", w.mpc->max_iterations},
                    {"unconverged", w.mpc->unconverged},
                    {"max_stationarity", json_number(w.mpc->max_stationarity)},
                    {"max_complementarity", json_number(w.mpc->max_complementarity)},
                    {"max_abs_command_nm", json_number(w.mpc->max_abs_command)},
                    {"max_solve_time_s", json_number(w.mpc->max_solve_time_s)},
                    {"cpu_per_control_step_s",
                     json_number(w.mpc->solve_time_s / static_cast<double>(std::max(1L, w.mpc->control_steps)))}};
  j["wall_time_s"] = json_number(w.wall_time_s);
  return j;
}

json poincare_json(const PoincareResult& p) {
  json j;
  j["map_steps"] = p.map_steps;
  j["fixed_point_found"] = p.fixed_point_found;
  j["iterations"] = p.iterations;
  j["map_evaluations"] = p.map_evaluations;
  j["residual"] = p.map_evaluations > 0 ? json_number(p.residual) : json(nullptr);
  json x = json::object();
  for (std::size_t i = 0; i < p.state_names.size() && static_cast<Eigen::Index>(i) < p.fixed_point.size(); ++i)
    x[p.state_names[i]] = json_number(p.fixed_point[static_cast<Eigen::Index>(i)]);
  j["fixed_point"] = p.fixed_point_found ? x : json(nullptr);
  json mult = json::array();
  for (const auto& l : p.multipliers) mult.push_back(json::array({json_number(l.real()), json_number(l.imag())}));
  j["floquet_multipliers"] = mult;
  j["spectral_radius"] = p.multipliers.empty() ? json(nullptr) : json_number(p.spectral_radius);
  j["stable"] = p.fixed_point_found ? json(p.stable) : json(nullptr);
  j["message"] = p.message.empty() ? json(nullptr) : json(p.message);
  j["wall_time_s"] = json_number(p.wall_time_s);
  return j;
}

}  // namespace bipedlqr
