#include "runtime/experiment/experiment_json.h"

#include <algorithm>

#include "runtime/report/json_values.h"
#include "runtime/report/run_summary.h"

namespace bipedlqr {

using nlohmann::json;
using report::json_number;
using report::json_vector;

namespace {
json optional_number(const std::optional<double>& v) { return v ? json_number(*v) : json(nullptr); }
}  // namespace

void add_controller_json(json& j, const ExperimentSpec& s) {
  j["controller"] = s.controller_kind != ControllerKind::lqr ? to_string(s.controller_kind)
                    : s.reduced                              ? "reduced"
                                                             : "full";
  if (s.controller_kind != ControllerKind::lqr) {
    j["control_period_s"] = json_number(s.control_period);
    j["terminal_weight"] = tvlqr::to_string(s.terminal);
  }
  if (s.controller_kind == ControllerKind::mpc) {
    j["mpc_horizon_s"] = json_number(s.mpc_horizon);
    j["mpc_resolve_period_s"] = json_number(s.mpc_resolve_period.value_or(s.control_period));
  }
}

json spec_json(const ExperimentSpec& s) {
  json j = json::object();
  j["model"] = s.model;
  j["phase"] = s.phase;
  add_controller_json(j, s);
  j["controller_variant"] = s.controller_variant.empty() ? s.phase : s.controller_variant;
  j["gamma"] = json_number(s.gamma);
  json q = json::object(), r = json::object();
  for (const auto& [name, w] : s.q_by_state) q[name] = json_number(w);
  for (const auto& [name, w] : s.r_by_input) r[name] = json_number(w);
  j["q_by_state"] = q;
  j["r_by_input"] = r;
  j["ssp_s"] = json_number(s.ssp);
  j["step_s"] = json_number(s.step);
  j["operating_torque"] = to_string(s.torque);
  j["reference"] = gait::to_string(s.reference);
  json schedule = json::array();
  for (double t : s.schedule) schedule.push_back(json_number(t));
  j["schedule_s"] = schedule;
  json faults = json::array();
  for (const FaultEvent& f : s.faults)
    faults.push_back(json{{"kind", to_string(f.kind)},
                          {"joint", f.joint},
                          {"time_s", json_number(f.time)},
                          {"lock_angle_rad", optional_number(f.lock_angle)}});
  j["faults"] = faults;
  j["feedforward"] = s.feedforward;
  j["torque_limit_nm"] = optional_number(s.torque_limit);
  j["integrator"] = json{{"kind", to_string(s.integrator.kind)},
                         {"rtol", json_number(s.integrator.rtol)},
                         {"atol", json_number(s.integrator.atol)},
                         {"dt_s", json_number(s.integrator.step)}};
  j["lock_angle_rad"] = optional_number(s.lock_angle);
  j["fall_detection"] = s.detect_falls;
  j["min_hip_height_m"] = optional_number(s.min_hip_height);
  j["on_failure"] = to_string(s.on_failure);
  j["ground"] = ground_json(s.ground);
  j["gait"] = json{{"joint_names", s.gait.joint_names},
                   {"q0_rad", json_vector(s.gait.q0)},
                   {"qf_rad", json_vector(s.gait.qf)},
                   {"qd0_rad_s", json_vector(s.gait.qd0)},
                   {"qdf_rad_s", json_vector(s.gait.qdf)}};
  j["gait"]["kind"] = s.gait.is_bezier() ? "bezier" : "cubic";
  if (s.gait.is_bezier()) {
    j["gait"]["bezier_rad"] = report::json_matrix(s.gait.bezier);
    j["gait"]["duration_s"] = json_number(s.gait.duration);
  }
  j["next_gait"] = nullptr;
  if (s.next_gait)
    j["next_gait"] = json{{"joint_names", s.next_gait->joint_names},
                          {"kind", s.next_gait->is_bezier() ? "bezier" : "cubic"},
                          {"bezier_rad", report::json_matrix(s.next_gait->bezier)}};
  return j;
}

json ground_json(const std::optional<CompliantGround>& g) {
  if (!g) return json{{"kind", to_string(GroundKind::rigid)}};
  return json{{"kind", to_string(GroundKind::compliant)},
              {"stiffness_n_m", json_number(g->stiffness)},
              {"damping_n_s_m", json_number(g->damping)},
              {"friction", json_number(g->friction)},
              {"slip_velocity_m_s", json_number(g->slip_velocity)}};
}

json experiment_json(const ExperimentResult& r) {
  json j = report::summary_json(r.sim, r.score);
  j["inputs"] = spec_json(r.spec);
  if (r.tvlqr) {
    j["cpu_per_control_step_s"] = json_number(*r.cpu_per_control_step_s);
    const tvlqr::TvlqrDesign& d = *r.tvlqr;
    double peak_gain = 0, peak_feedforward = 0;
    for (const Eigen::MatrixXd& K : d.policy.K) peak_gain = std::max(peak_gain, K.cwiseAbs().maxCoeff());
    for (const Eigen::VectorXd& k : d.policy.feedforward)
      peak_feedforward = std::max(peak_feedforward, k.cwiseAbs().maxCoeff());
    j["tvlqr"] = json{{"knots", d.policy.K.size()},
                      {"design_time_s", json_number(d.design_time_s)},
                      {"max_abs_gain", json_number(peak_gain)},
                      {"max_abs_feedforward_nm", json_number(peak_feedforward)},
                      {"terminal_nres", d.terminal ? json_number(d.terminal->nres) : json(nullptr)}};
  }
  if (r.mpc) {
    const tvlqr::MpcStats& m = *r.mpc;
    j["mpc"] = json{{"solves", m.solves},
                    {"unconstrained_solves", m.unconstrained_solves},
                    {"active_set_solves", m.active_set_solves},
                    {"iterations_mean", json_number(m.iterations_per_constrained_solve())},
                    {"iterations_max", m.max_iterations},
                    {"unconverged", m.unconverged},
                    {"max_stationarity", json_number(m.max_stationarity)},
                    {"max_complementarity", json_number(m.max_complementarity)},
                    {"max_abs_command_nm", json_number(m.max_abs_command)},
                    {"solve_time_s", json_number(m.solve_time_s)},
                    {"max_solve_time_s", json_number(m.max_solve_time_s)},
                    {"control_steps", m.control_steps}};
  }
  return j;
}

}  // namespace bipedlqr
