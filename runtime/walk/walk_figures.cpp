#include "runtime/walk/walk_figures.h"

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

void write_walk_figures(const Model& /*model*/, const WalkResult& w, report::OutputSet& set) {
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
