#include "runtime/report/run_plots.h"

#include <algorithm>
#include <cstdio>

#include "runtime/common/error.h"
#include "runtime/gait/gait_samples.h"
#include "runtime/metrics/trajectory.h"
#include "runtime/plot/line_plot.h"
#include "runtime/report/atomic_file.h"

namespace bipedlqr::report {

namespace {

const Variant& phase_variant(const Model& model, const std::string& phase, const metrics::Trajectory& t,
                             const char* caller) {
  const Variant& v = find_variant(model, phase);
  if (v.kind != VariantKind::full)
    throw InvalidArgument(std::string(caller) + ": '" + phase + "' is a passive-joint variant, not a support phase");
  if (v.num_p != 0)
    throw InvalidArgument(std::string(caller) + ": the kernels of '" + phase + "' need run-time parameters");
  metrics::validate_trajectory(t, caller);
  bool ok = t.num_joints() == v.num_q;
  for (int i = 0; ok && i < v.num_q; ++i) ok = t.joint_names[i] == v.coordinate_names[i];
  if (!ok) throw InvalidArgument(std::string(caller) + ": the trajectory's joints are not the coordinates of " + phase);
  return v;
}

std::string title_of(const SimulationResult& r, const PlotOptions& o, const std::string& fallback,
                     const std::string& what) {
  std::string t = (o.title.empty() ? fallback : o.title) + ": " + what;
  if (!r.completed) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, " (failed at %.4g s)", r.failed_at);
    t += buffer;
  }
  return t;
}

Eigen::VectorXd row_q(const Eigen::MatrixXd& m, int row, int n) { return m.row(row).head(n).transpose(); }

}  // namespace

plot::StickFrame stick_frame(const Variant& phase, const double* q) {
  std::string foot = phase.phase;
  if (foot.size() > 4 && foot.compare(foot.size() - 4, 4, "_ssp") == 0) foot.resize(foot.size() - 4);
  std::vector<double> E(4 * static_cast<size_t>(phase.num_links));
  phase.link_endpoints(q, nullptr, E.data());
  plot::StickFrame frame;
  for (int l = 0; l < phase.num_links; ++l) {
    const std::string name = phase.link_names[l];
    plot::Segment s;
    s.from = {E[4 * l], E[4 * l + 1]};
    s.to = {E[4 * l + 2], E[4 * l + 3]};
    s.style = name == "torso" ? 0 : name.find(foot) != std::string::npos ? 1 : 2;
    frame.push_back(s);
  }
  return frame;
}

std::vector<int> stick_frame_rows(const metrics::Trajectory& t, const PlotOptions& o) {
  const gait::StepGrid grid = gait::make_step_grid(o.duration, o.step, "stick_frame_rows");
  std::vector<int> rows;
  const int T = t.num_samples();
  if (T == 0) return rows;
  const double tol = 1e-9;
  const double* begin = t.time.data();
  for (int k = 0; k <= grid.count; ++k) {
    const double tk = grid.time(k);
    const double* after = std::upper_bound(begin, begin + T, tk + tol);
    if (after == begin || *(after - 1) < tk - tol) break;  // not reached
    rows.push_back(static_cast<int>(after - 1 - begin));
  }
  if (rows.empty() || rows.back() != T - 1) rows.push_back(T - 1);
  return rows;
}

std::string render_joint_errors(const SimulationResult& r, const PlotOptions& o) {
  const metrics::Trajectory& t = r.trajectory;
  metrics::validate_trajectory(t, "render_joint_errors");
  return plot::render_joint_errors(
      t.time, metrics::position_error_deg(t), metrics::velocity_error_deg_per_s(t), t.joint_names,
      plot::JointErrorLayout::panel_per_joint,
      title_of(r, o, r.plant_variants.empty() ? std::string("run") : r.plant_variants.front(),
               "joint errors e = r − x"));
}

std::string render_stick_sequence(const Model& model, const std::string& phase, const SimulationResult& r,
                                  const PlotOptions& o) {
  const metrics::Trajectory& t = r.trajectory;
  const Variant& v = phase_variant(model, phase, t, "render_stick_sequence");
  std::vector<plot::StickFrame> frames;
  for (int row : stick_frame_rows(t, o)) frames.push_back(stick_frame(v, row_q(t.state, row, v.num_q).data()));
  plot::StickFigureOptions so;
  char every[64];
  std::snprintf(every, sizeof every, "the SSP every %.4g s", o.step);
  so.title = title_of(r, o, phase, every);
  return plot::render_stick_sequence(frames, so);
}

std::string render_final_pose(const Model& model, const std::string& phase, const SimulationResult& r,
                              const PlotOptions& o) {
  const metrics::Trajectory& t = r.trajectory;
  const Variant& v = phase_variant(model, phase, t, "render_final_pose");
  const int last = t.num_samples() - 1;
  char when[64];
  std::snprintf(when, sizeof when, "t = %.4g s", t.time[last]);
  plot::StickFigureOptions so;
  so.title = title_of(r, o, phase, "final pose against the ideal");
  return plot::render_pose_comparison(stick_frame(v, row_q(t.reference, last, v.num_q).data()),
                                      stick_frame(v, row_q(t.state, last, v.num_q).data()),
                                      std::string("Ideal: reference at ") + when,
                                      std::string(r.completed ? "Final pose at " : "State at failure, ") + when, so);
}

PlotFiles write_plots(const std::string& directory, const Model& model, const std::string& phase,
                      const SimulationResult& result, const PlotOptions& options) {
  // Render everything before touching the disk: bad input writes nothing.
  const std::string errors = render_joint_errors(result, options);
  const std::string sequence = render_stick_sequence(model, phase, result, options);
  const std::string pose = render_final_pose(model, phase, result, options);
  ensure_directory(directory);
  PlotFiles files{directory + "/joint_errors.svg", directory + "/stick_sequence.svg", directory + "/final_pose.svg"};
  write_file_atomic(files.joint_errors, errors);
  write_file_atomic(files.stick_sequence, sequence);
  write_file_atomic(files.final_pose, pose);
  return files;
}

}  // namespace bipedlqr::report
