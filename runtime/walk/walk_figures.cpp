#include "runtime/walk/walk_figures.h"

#include <algorithm>
#include <charconv>
#include <cstdio>

#include "runtime/report/run_plots.h"

namespace bipedlqr {

namespace {

void append_number(std::string& out, double v) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);  // shortest round trip
  out.append(buffer, r.ptr);
}

}  // namespace

std::string walk_csv(const Model& model, const WalkResult& w) {
  std::string out = "time_s,step,phase,stance_foot_x_m";
  if (w.steps.empty()) return out + "\n";
  const Variant& a = find_variant(model, w.steps.front().phase);
  const Variant* b = w.steps.size() > 1 ? &find_variant(model, w.steps[1].phase) : nullptr;
  const int n = a.num_q;
  for (const char* prefix : {"q", "qd", "r", "rd", "u"})
    for (int i = 0; i < n; ++i) {
      out += ",";
      out += prefix + std::to_string(i + 1) + ":" + a.coordinate_names[i];
      if (b && b->num_q == n) out += std::string("|") + b->coordinate_names[i];
    }
  out += "\n";
  for (std::size_t k = 0; k < w.steps.size(); ++k) {
    const WalkStep& st = w.steps[k];
    const metrics::Trajectory& tr = st.run.trajectory;
    for (int r = 0; r < tr.num_samples(); ++r) {
      append_number(out, st.start_time + tr.time[r]);
      out += "," + std::to_string(k + 1) + "," + st.phase + ",";
      append_number(out, st.stance_foot.x());
      for (int c = 0; c < 2 * n; ++c) out += ",", append_number(out, tr.state(r, c));
      for (int c = 0; c < 2 * n; ++c) out += ",", append_number(out, tr.reference(r, c));
      for (int c = 0; c < n; ++c) out += ",", append_number(out, tr.torque(r, c));
      out += "\n";
    }
  }
  return out;
}

plot::WalkFigureInput walk_figure_input(const Model& model, const WalkResult& w, const std::string& title) {
  plot::WalkFigureInput in;
  in.title = title;
  if (w.steps.empty()) return in;
  const Variant& first = find_variant(model, w.steps.front().phase);
  in.link_names.assign(first.link_names, first.link_names + first.num_links);
  const std::string trunk = model.trunk_link ? model.trunk_link : "";
  for (int l = 0; l < first.num_links; ++l)
    if (trunk == first.link_names[l]) in.trunk = l;
  std::vector<double> E;
  for (const WalkStep& st : w.steps) {
    const Variant& v = find_variant(model, st.phase);
    E.resize(4 * static_cast<std::size_t>(v.num_links));
    const metrics::Trajectory& tr = st.run.trajectory;
    in.step_starts.push_back(st.start_time);
    in.step_feet.push_back({st.stance_foot.x(), st.stance_foot.y()});
    for (int r = 0; r < tr.num_samples(); ++r) {
      const double t = st.start_time + tr.time[r];
      const Eigen::VectorXd q = tr.state.row(r).head(v.num_q).transpose();
      if (!q.allFinite()) break;
      v.link_endpoints(q.data(), nullptr, E.data());
      plot::WalkFrame f;
      f.time = t;
      for (int l = 0; l < v.num_links; ++l) {
        const std::size_t b = 4 * static_cast<std::size_t>(l);
        f.links.push_back({E[b] + st.stance_foot.x(), E[b + 1] + st.stance_foot.y(), E[b + 2] + st.stance_foot.x(),
                           E[b + 3] + st.stance_foot.y()});
      }
      if (!in.frames.empty() && !(t > in.frames.back().time)) in.frames.pop_back();
      in.frames.push_back(std::move(f));
    }
  }
  // A step start the frames do not reach (a step that failed at once) is dropped with its foot.
  while (!in.step_starts.empty() && in.step_starts.back() > in.frames.back().time)
    in.step_starts.pop_back(), in.step_feet.pop_back();
  return in;
}

std::string walk_strip(const Model& model, const WalkResult& w, const std::string& title) {
  plot::WalkStripOptions o;
  o.poses = std::clamp(4 * static_cast<int>(w.steps.size()), 12, 400);  // a long walk: fewer poses per step
  return plot::walk_strip_svg(walk_figure_input(model, w, title), o);
}

std::string walk_animation(const Model& model, const WalkResult& w, const std::string& title) {
  return plot::walk_animation_svg(walk_figure_input(model, w, title));
}

void write_walk_figures(const Model& model, const WalkResult& w, report::OutputSet& set) {
  const std::string title =
      std::string(model.name) + ": " + std::to_string(w.steps_completed) + " of " + std::to_string(w.spec.steps) +
      " steps, dsp " + to_string(w.spec.dsp) + ", touchdown " + to_string(w.spec.touchdown) +
      (w.completed ? ""
                   : " (failed in step " + std::to_string(w.failed_step + 1) + ": " + to_string(w.failure_kind) + ")");
  if (!w.steps.empty() && w.steps.front().run.trajectory.num_samples() > 1) {
    set.write("walk_strip.svg", walk_strip(model, w, title));
    set.write("walk_animation.svg", walk_animation(model, w, title));
  }
  for (std::size_t k = 0; k < w.steps.size(); ++k) {
    const WalkStep& st = w.steps[k];
    report::PlotOptions o;
    char title[64];
    std::snprintf(title, sizeof title, "step %zu (%s)", k + 1, st.phase.c_str());
    o.title = title;
    char name[48];
    std::snprintf(name, sizeof name, "step-%02zu-errors.svg", k + 1);
    set.write(name, report::render_joint_errors(st.run, o));
  }
}

}  // namespace bipedlqr
