#include "runtime/report/run_summary.h"

#include <algorithm>
#include <cmath>

#include "runtime/common/error.h"
#include "runtime/gait/gait_samples.h"
#include "runtime/report/json_values.h"

namespace bipedlqr::report {

namespace {

using nlohmann::json;

// Phase variant lookup with the checks every report function needs.
const Variant& phase_variant(const Model& model, const std::string& phase, const char* caller) {
  const Variant& v = find_variant(model, phase);
  if (v.kind != VariantKind::full)
    throw InvalidArgument(std::string(caller) + ": '" + phase + "' is a passive-joint variant, not a support phase");
  if (v.num_p != 0)
    throw InvalidArgument(std::string(caller) + ": the kernels of '" + phase + "' need run-time parameters");
  return v;
}

void check_fits(const Variant& v, const metrics::Trajectory& t, const char* caller) {
  metrics::validate_trajectory(t, caller);
  bool ok = t.num_joints() == v.num_q;
  for (int i = 0; ok && i < v.num_q; ++i) ok = t.joint_names[i] == v.coordinate_names[i];
  if (!ok)
    throw InvalidArgument(std::string(caller) + ": the trajectory's joints are not the coordinates of " + v.name);
}

json per_joint(const std::vector<std::string>& names, const Eigen::VectorXd& values) {
  json o = json::object();
  for (size_t j = 0; j < names.size(); ++j) o[names[j]] = json_number(values[static_cast<Eigen::Index>(j)]);
  return o;
}

}  // namespace

RunScore score_run(const Model& model, const std::string& phase, const SimulationResult& result,
                   const ScoreOptions& options) {
  const Variant& full = phase_variant(model, phase, "score_run");
  const metrics::Trajectory& traj = result.trajectory;
  check_fits(full, traj, "score_run");
  const gait::StepGrid grid = run_step_grid(result, "score_run");
  const int n = full.num_q;

  RunScore s;
  if (!options.actuated.empty()) {
    for (const std::string& j : options.actuated) traj.joint_index(j);  // throws for an unknown joint
    s.actuated = options.actuated;
  } else {
    // The joints that are an input of every plant variant of the run.
    for (int i = 0; i < n; ++i) {
      const std::string joint = full.coordinate_names[i];
      bool driven = true;
      for (const std::string& name : result.plant_variants) {
        const Variant& pv = find_variant(model, name);
        driven = driven &&
                 std::any_of(pv.input_names, pv.input_names + pv.num_u, [&](const char* in) { return joint == in; });
      }
      if (driven) s.actuated.push_back(joint);
    }
  }

  // The step instants reached: all of them for a completed run, else those up to the last sample.
  const double t_end = traj.time[traj.num_samples() - 1];
  int K = 0;
  while (K < grid.count && grid.time(K + 1) <= t_end + 1e-9 * grid.step) ++K;
  if (result.completed && K != grid.count)
    throw InvalidArgument("score_run: the run is marked completed but its trajectory ends at " + std::to_string(t_end) +
                          " s, before t_f = " + std::to_string(grid.duration) + " s");
  if (K >= 1) {
    metrics::MetricsOptions mo;
    mo.duration = K == grid.count ? grid.duration : K * grid.step;
    mo.step = grid.step;
    mo.subset = s.actuated;
    s.metrics = metrics::compute_metrics(traj, mo);
    if (s.actuated.empty()) s.metrics->subset = {}, s.metrics->subset_names.clear();  // not the default subset
    s.scored_duration = mo.duration;
    s.scored_instants = K + 1;
  }
  s.dense_peak_position_error_deg = metrics::column_peak_abs(metrics::position_error_deg(traj));
  s.peak_abs_torque = metrics::column_peak_abs(traj.torque);

  s.reached_end = K == grid.count;
  if (s.reached_end) {
    const int last = traj.num_samples() - 1;
    Eigen::VectorXd q = traj.state.row(last).head(n).transpose(),
                    q_ideal = traj.reference.row(last).head(n).transpose();
    std::vector<double> P(2 * static_cast<size_t>(full.num_points)), P_ideal(P.size());
    full.joint_positions(q.data(), nullptr, P.data());
    full.joint_positions(q_ideal.data(), nullptr, P_ideal.data());
    const size_t foot = 2 * static_cast<size_t>(full.num_points - 1);
    s.swing_foot_error_m = std::hypot(P[foot] - P_ideal[foot], P[foot + 1] - P_ideal[foot + 1]);
  }
  return s;
}

json summary_json(const SimulationResult& result, const RunScore& score) {
  const metrics::Trajectory& t = result.trajectory;
  if (score.dense_peak_position_error_deg.size() != t.num_joints() ||
      score.peak_abs_torque.size() != static_cast<Eigen::Index>(t.torque_names.size()))
    throw InvalidArgument("summary_json: the score was not computed from this result (score_run)");
  json j = json::object();
  j["status"] = result.completed ? "completed" : "failed";
  j["failed_at_s"] = result.completed ? json(nullptr) : json_number(result.failed_at);
  j["failure"] = result.completed ? json(nullptr) : json(result.failure);
  j["failure_kind"] = result.completed ? json(nullptr) : json(to_string(result.failure_kind));
  const std::optional<metrics::TrajectoryMetrics>& m = score.metrics;
  j["pi_position"] = m ? json_number(m->all.position) : json(nullptr);
  j["pi_velocity"] = m ? json_number(m->all.velocity) : json(nullptr);
  j["pi_position_actuated"] = m ? json_number(m->subset.position) : json(nullptr);
  j["pi_velocity_actuated"] = m ? json_number(m->subset.velocity) : json(nullptr);
  j["peak_position_error_deg"] = m ? per_joint(m->joint_names, m->peak_position_error_deg) : json(nullptr);
  j["peak_velocity_error_deg_s"] = m ? per_joint(m->joint_names, m->peak_velocity_error_deg_per_s) : json(nullptr);
  const bool end = m && score.reached_end;
  j["end_position_error_deg"] = end ? per_joint(m->joint_names, m->end_position_error_deg) : json(nullptr);
  j["end_velocity_error_deg_s"] = end ? per_joint(m->joint_names, m->end_velocity_error_deg_per_s) : json(nullptr);
  j["dense_peak_position_error_deg"] = per_joint(t.joint_names, score.dense_peak_position_error_deg);
  j["peak_torque_nm"] = per_joint(t.torque_names, score.peak_abs_torque);
  j["swing_foot_error_m"] = score.swing_foot_error_m ? json_number(*score.swing_foot_error_m) : json(nullptr);
  j["scored_until_s"] = m ? json_number(score.scored_duration) : json(nullptr);
  j["wall_time_s"] = json_number(result.wall_time_s);
  j["steps"] = result.steps;
  j["plant_variants"] = result.plant_variants;
  return j;
}

}  // namespace bipedlqr::report
