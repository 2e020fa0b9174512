#include "runtime/report/run_plots.h"

#include <algorithm>
#include <cstdio>

#include "runtime/common/error.h"
#include "runtime/common/format.h"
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

// "right" for right_ssp: the part of the phase's name that the stance leg's link names contain.
std::string stance_foot(const Variant& phase) {
  std::string foot = phase.phase;
  if (foot.size() > 4 && foot.compare(foot.size() - 4, 4, "_ssp") == 0) foot.resize(foot.size() - 4);
  return foot;
}

std::string printf_string(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
const char* const kFaultColor = "#b5179e";  // apart from the joints' palette colors
const char* const kFailureColor = "#111111";

// "fell at 0.495 s" for the failure marker; empty for a completed run.
std::string failure_label(const SimulationResult& r) {
  if (r.completed) return {};
  const char* what = r.failure_kind == FailureKind::fall         ? "fell at "
                     : r.failure_kind == FailureKind::integrator ? "integration failed at "
                                                                 : "failed at ";
  return what + printf_string("%.3f s", r.failed_at);
}

// The faults and the failure as vertical markers, for every panel over time.
std::vector<plot::Marker> event_markers(const SimulationResult& r, const PlotOptions& o) {
  std::vector<plot::Marker> markers;
  const metrics::Trajectory& t = r.trajectory;
  for (const FaultEvent& f : o.faults) {
    if (f.time <= t.time[t.num_samples() - 1]) markers.push_back({f.time, fault_label(f), kFaultColor, true});
  }
  if (!r.completed) markers.push_back({r.failed_at, failure_label(r), kFailureColor, false});
  return markers;
}

std::string title_of(const SimulationResult& r, const PlotOptions& o, const std::string& fallback,
                     const std::string& what) {
  std::string t = (o.title.empty() ? fallback : o.title) + ": " + what;
  if (!r.completed) t += " (" + failure_label(r) + ")";
  return t;
}

// The stick figures' shared options: the run's subtitle and the legend of stick_frame's styles.
plot::StickFigureOptions stick_options(const Model& m, const Variant& v, const SimulationResult& r,
                                       const PlotOptions& o) {
  plot::StickFigureOptions so;
  so.height = 480.0;
  so.subtitle = run_description(r, o);
  so.legend = {{1, "stance leg (" + stance_foot(v) + ")", false}, {2, "swing leg", false}};
  if (*m.trunk_link) so.legend.push_back({0, m.trunk_link, false});
  return so;
}

Eigen::VectorXd row_q(const Eigen::MatrixXd& m, int row, int n) { return m.row(row).head(n).transpose(); }

}  // namespace

plot::StickFrame stick_frame(const Variant& phase, const double* q, const std::string& trunk_link) {
  const std::string foot = stance_foot(phase);
  std::vector<double> E(4 * static_cast<size_t>(phase.num_links));
  phase.link_endpoints(q, nullptr, E.data());
  plot::StickFrame frame;
  for (int l = 0; l < phase.num_links; ++l) {
    const std::string name = phase.link_names[l];
    plot::Segment s;
    s.from = {E[4 * l], E[4 * l + 1]};
    s.to = {E[4 * l + 2], E[4 * l + 3]};
    s.style = name == trunk_link ? 0 : name.find(foot) != std::string::npos ? 1 : 2;
    frame.push_back(s);
  }
  return frame;
}

std::vector<int> stick_frame_rows(const SimulationResult& r) {
  const metrics::Trajectory& t = r.trajectory;
  const gait::StepGrid grid = run_step_grid(r, "stick_frame_rows");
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

std::string fault_label(const FaultEvent& f) {
  std::string label = f.joint + " " + to_string(f.kind) + " at " + printf_string("%.2f s", f.time);
  if (f.lock_angle) label += ", at " + printf_string("%.1f°", *f.lock_angle * kRadToDeg);
  return label;
}

std::string controller_label(bool reduced, const std::string& design_variant, double gamma,
                             const std::vector<double>& schedule) {
  std::string label =
      std::string(reduced ? "reduced" : "full") + " (" + design_variant + "), γ = " + format_number(gamma, 4);
  if (schedule.size() > 1) {
    label += ", " + std::to_string(schedule.size()) + " gains scheduled from " + format_number(schedule.front(), 4) +
             " to " + format_number(schedule.back(), 4) + " s";
  }
  return label;
}

std::string run_description(const SimulationResult& r, const PlotOptions& o) {
  std::vector<std::string> parts;
  const double last = r.trajectory.time.size() ? r.trajectory.time[r.trajectory.time.size() - 1] : 0.0;
  for (const FaultEvent& f : o.faults) parts.push_back(fault_label(f) + (f.time > last ? " (not reached)" : ""));
  if (!o.controller.empty()) {
    if (o.faults.empty()) parts.push_back("no fault");
    parts.push_back("controller: " + o.controller);
  }
  if (!r.completed) parts.push_back(failure_label(r) + (r.failure.empty() ? "" : ": " + r.failure));
  std::string line;
  for (const std::string& p : parts) line += (line.empty() ? "" : " — ") + p;
  return line;
}

std::string render_joint_errors(const SimulationResult& r, const PlotOptions& o) {
  const metrics::Trajectory& t = r.trajectory;
  metrics::validate_trajectory(t, "render_joint_errors");
  const double t_f = run_step_grid(r, "render_joint_errors").duration;
  const Eigen::MatrixXd ep = metrics::position_error_deg(t);
  const Eigen::MatrixXd ev = metrics::velocity_error_deg_per_s(t);
  const std::vector<plot::Marker> markers = event_markers(r, o);
  const int n = t.num_joints();
  auto panel = [&](std::string title, std::string y_label) {
    plot::Panel p;
    p.title = std::move(title);
    p.x_label = "t (s)";
    p.y_label = std::move(y_label);
    p.markers = markers;
    // 0 … t_f, so that a run that ended early shows where it stopped.
    if (t.time[t.num_samples() - 1] <= t_f) p.x_min = 0.0, p.x_max = t_f;
    return p;
  };
  auto series = [&](std::string label, Eigen::VectorXd y, std::string color, bool dashed) {
    return plot::Series{std::move(label), t.time, std::move(y), std::move(color), dashed};
  };
  std::vector<plot::Panel> panels;
  for (int j = 0; j < n; ++j) {
    const std::string& name = t.joint_names[static_cast<std::size_t>(j)];
    const std::string color = plot::series_color(j);
    plot::Panel tracking = panel(name + ": reference r (dashed), state x", "angle (deg)");
    tracking.legend = j == 0;  // the same two styles in every row
    tracking.legend_at = plot::LegendCorner::best_fit;
    tracking.series.push_back(series("r", t.reference.col(j) * kRadToDeg, "#555555", true));
    tracking.series.push_back(series("x", t.state.col(j) * kRadToDeg, color, false));
    plot::Panel position = panel(name + ": position error r − x", "error (deg)");
    position.series.push_back(series({}, ep.col(j), color, false));
    plot::Panel velocity = panel(name + ": velocity error", "error (deg/s)");
    velocity.series.push_back(series({}, ev.col(j), color, false));
    const auto it = std::find(t.torque_names.begin(), t.torque_names.end(), name);
    plot::Panel torque =
        panel(name + (it == t.torque_names.end() ? ": torque (not recorded)" : ": torque u"), "u (N·m)");
    if (it != t.torque_names.end())
      torque.series.push_back(series({}, t.torque.col(it - t.torque_names.begin()), color, false));
    for (plot::Panel* p : {&tracking, &position, &velocity, &torque}) panels.push_back(std::move(*p));
  }
  plot::FigureOptions fo;
  fo.title = title_of(r, o, r.plant_variants.empty() ? std::string("run") : r.plant_variants.front(),
                      "reference, errors e = r − x and torques by joint");
  fo.subtitle = run_description(r, o);
  fo.columns = 4;
  fo.panel_width = 330.0;
  fo.panel_height = 190.0;
  return plot::render_line_plots(panels, fo);
}

std::string render_stick_sequence(const Model& model, const std::string& phase, const SimulationResult& r,
                                  const PlotOptions& o) {
  const metrics::Trajectory& t = r.trajectory;
  const Variant& v = phase_variant(model, phase, t, "render_stick_sequence");
  run_step_grid(r, "render_stick_sequence");  // refused here, under this name, rather than in stick_frame_rows
  plot::StickFigureOptions so = stick_options(model, v, r, o);
  std::vector<plot::StickFrame> frames;
  for (int row : stick_frame_rows(r)) {
    frames.push_back(stick_frame(v, row_q(t.state, row, v.num_q).data(), model.trunk_link));
    so.frame_labels.push_back(format_number(t.time[row], 3) + " s");
  }
  so.title = title_of(r, o, phase, "the SSP every " + format_number(r.step, 4) + " s");
  return plot::render_stick_sequence(frames, so);
}

std::string render_final_pose(const Model& model, const std::string& phase, const SimulationResult& r,
                              const PlotOptions& o) {
  const metrics::Trajectory& t = r.trajectory;
  const Variant& v = phase_variant(model, phase, t, "render_final_pose");
  const int last = t.num_samples() - 1;
  // A completed run ends at t_f; a failed one at the failure, which the titles say instead.
  const std::string at = r.completed ? "t_f" : "t";
  const std::string when = r.completed ? ", t_f = " + format_number(t.time[last], 3) + " s"
                                       : " at the failure, t = " + format_number(t.time[last], 3) + " s";
  plot::StickFigureOptions so = stick_options(model, v, r, o);
  so.title = title_of(r, o, phase, "final pose x(" + at + ") against the reference r(" + at + ")");
  so.legend.push_back({0, "the reference pose r(" + at + ")", true});
  return plot::render_pose_comparison(stick_frame(v, row_q(t.reference, last, v.num_q).data(), model.trunk_link),
                                      stick_frame(v, row_q(t.state, last, v.num_q).data(), model.trunk_link),
                                      "Reference pose r(" + at + ")" + when,
                                      "Simulated pose x(" + at + "), with r(" + at + ") dashed", so);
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
