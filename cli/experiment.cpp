#include "cli/experiment.h"

#include <cmath>


#include "runtime/common/error.h"
#include "runtime/plot/line_plot.h"
#include "runtime/plot/stick_figure.h"
#include "runtime/report/trajectory_csv.h"

namespace bipedlqr::cli {

ExperimentResult run_experiment(const ExperimentSpec& s) {
  ExperimentResult out;
  out.spec = s;
  const Model& m = find_model(s.model);
  gait::Gait g = default_gait(m, s.phase, s.ssp);
  const std::string cv = s.controller_variant.empty() ? s.phase : s.controller_variant;
  std::vector<ScheduledController> schedule;
  for (double t : s.schedule) {
    LqrDesignOptions o;
    o.gamma = s.gamma;
    o.at = t;
    o.reduced = s.reduced;
    o.linearization.torque = s.torque;
    o.linearization.step = s.step;
    o.linearization.lock_angle = s.lock_angle;
    try {
      out.designs.push_back(design_lqr(m, cv, g, o));
    } catch (const NoSolution& e) {
      throw NoSolution("designing the controller for " + cv + (s.reduced ? " (reduced)" : "") + " of " + s.model +
                       " at t = " + std::to_string(t) + " s, gamma = " + std::to_string(s.gamma) + ": " + e.what());
    }
    schedule.push_back({t, out.designs.back().controller});
  }
  SimulationOptions so;
  so.duration = s.ssp;
  so.step = s.step;
  so.reference = s.reference;
  so.feedforward = s.feedforward;
  so.torque_limit = s.torque_limit;
  so.integrator = s.integrator;
  out.sim = simulate(m, s.phase, g, schedule, s.faults, so);

  const Variant& full = find_variant(m, s.phase);
  for (int i = 0; i < full.num_q; ++i) {
    bool dead = false;
    for (const FaultEvent& f : s.faults) dead |= f.joint == full.coordinate_names[i];
    if (!dead) out.actuated.push_back(full.coordinate_names[i]);
  }
  // Score over the step instants reached.
  const double reached = out.sim.completed ? s.ssp : out.sim.failed_at;
  const int k = static_cast<int>(std::floor(reached / s.step + 1e-9));
  if (k >= 1) {
    metrics::MetricsOptions mo;
    mo.duration = out.sim.completed ? s.ssp : k * s.step;
    mo.step = s.step;
    mo.subset = out.actuated;
    out.metrics = metrics::ComputeMetrics(out.sim.trajectory, mo);
  }
  // Swing foot at the end against the reference's final pose.
  const auto& tr = out.sim.trajectory;
  const int last = tr.num_samples() - 1;
  std::vector<double> P(2 * full.num_points), Pr(2 * full.num_points);
  Eigen::VectorXd q = tr.state.row(last).head(full.num_q).transpose(), qr = tr.reference.row(last).head(full.num_q).transpose();
  full.joint_positions(q.data(), nullptr, P.data());
  full.joint_positions(qr.data(), nullptr, Pr.data());
  const int sw = full.num_points - 1;
  out.swing_foot_error_m = std::hypot(P[2 * sw] - Pr[2 * sw], P[2 * sw + 1] - Pr[2 * sw + 1]);
  return out;
}


namespace {
std::vector<plot::Segment> pose_segments(const Variant& v, const Eigen::VectorXd& q) {
  std::vector<double> E(4 * v.num_links);
  v.link_endpoints(q.data(), nullptr, E.data());
  std::vector<plot::Segment> s;
  for (int l = 0; l < v.num_links; ++l) s.push_back(plot::Segment{{E[4 * l], E[4 * l + 1]}, {E[4 * l + 2], E[4 * l + 3]}, {}});
  return s;
}
}  // namespace

std::string trajectory_csv(const ExperimentResult& r) { return report::trajectory_csv(r.sim.trajectory); }

std::string error_plot_svg(const ExperimentResult& r, const std::string& title) {
  const auto& tr = r.sim.trajectory;
  Eigen::MatrixXd ep = metrics::PositionErrorDeg(tr), ev = metrics::VelocityErrorDegPerS(tr);
  return plot::RenderJointErrors(tr.time, ep, ev, tr.joint_names, plot::JointErrorLayout::kPanelPerJoint, title);
}

std::pair<std::string, std::string> stick_svgs(const ExperimentResult& r, const std::string& title) {
  const Variant& v = find_variant(find_model(r.spec.model), r.spec.phase);
  const auto& tr = r.sim.trajectory;
  std::vector<plot::StickFrame> frames;
  double next = 0;
  for (int i = 0; i < tr.num_samples(); ++i)
    if (tr.time[i] >= next - 1e-9) {
      frames.push_back(pose_segments(v, tr.state.row(i).head(v.num_q).transpose()));
      next += r.spec.step;
    }
  plot::StickFigureOptions so;
  so.title = title;
  const int last = tr.num_samples() - 1;
  return {plot::RenderStickSequence(frames, so),
          plot::RenderPoseComparison(pose_segments(v, tr.reference.row(last).head(v.num_q).transpose()),
                                     pose_segments(v, tr.state.row(last).head(v.num_q).transpose()), "ideal (regulator)",
                                     "simulated", so)};
}

nlohmann::json summary_json(const ExperimentResult& r) {
  using nlohmann::json;
  json o{{"status", r.sim.completed ? "completed" : "failed"},
         {"failed_at", r.sim.completed ? json(nullptr) : json(r.sim.failed_at)},
         {"failure", r.sim.failure},
         {"wall_time_s", r.sim.wall_time_s},
         {"steps", r.sim.steps},
         {"plant_variants", r.sim.plant_variants},
         {"swing_foot_error_m", r.swing_foot_error_m},
         {"scored_until_s", r.metrics ? json(r.metrics->grid.duration) : json(nullptr)}};
  auto per_joint = [&](const Eigen::VectorXd& v, const std::vector<std::string>& names) {
    json j = json::object();
    for (size_t i = 0; i < names.size(); ++i) j[names[i]] = v[i];
    return j;
  };
  if (r.metrics) {
    const auto& m = *r.metrics;
    o["pi_position"] = m.all.position, o["pi_velocity"] = m.all.velocity;
    o["pi_position_actuated"] = m.subset.position, o["pi_velocity_actuated"] = m.subset.velocity;
    o["peak_position_error_deg"] = per_joint(m.peak_position_error_deg, m.joint_names);
    o["end_position_error_deg"] = per_joint(m.end_position_error_deg, m.joint_names);
    o["peak_velocity_error_deg_s"] = per_joint(m.peak_velocity_error_deg_per_s, m.joint_names);
    o["end_velocity_error_deg_s"] = per_joint(m.end_velocity_error_deg_per_s, m.joint_names);
    o["dense_peak_position_error_deg"] = per_joint(m.dense_peak_position_error_deg, m.joint_names);
    o["peak_torque"] = per_joint(m.peak_abs_torque, m.torque_names);
  } else {
    for (const char* k : {"pi_position", "pi_velocity", "pi_position_actuated", "pi_velocity_actuated", "peak_position_error_deg",
                          "end_position_error_deg", "peak_velocity_error_deg_s", "end_velocity_error_deg_s",
                          "dense_peak_position_error_deg", "peak_torque"})
      o[k] = nullptr;
  }
  return o;
}

}  // namespace bipedlqr::cli
