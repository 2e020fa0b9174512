#include "runtime/tune/tune_report.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "runtime/plot/line_plot.h"
#include "runtime/report/json_values.h"

namespace bipedlqr::tune {

namespace {

using nlohmann::json;

json scenarios_json(const Evaluation& e) {
  json list = json::array();
  for (const ScenarioOutcome& s : e.scenarios) {
    json peaks = json::object();
    for (const auto& [joint, u] : s.peak_torque) peaks[joint] = report::json_number(u);
    list.push_back({{"label", s.label},
                    {"status", s.status},
                    {"failure", s.failure.empty() ? json(nullptr) : json(s.failure)},
                    {"failed_at_s", s.status == "failed" ? json(s.failed_at) : json(nullptr)},
                    {"pi_position", report::json_number(s.pi_position)},
                    {"pi_velocity", report::json_number(s.pi_velocity)},
                    {"peak_torque_nm", peaks},
                    {"min_damping", report::json_number(s.min_damping)},
                    {"term", report::json_number(s.term)}});
  }
  return list;
}

std::string fmt(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace

json result_json(const TuneResult& r) {
  json params = json::object();
  for (std::size_t i = 0; i < r.parameter_names.size(); ++i)
    params[r.parameter_names[i]] = report::json_number(r.x_best[i]);
  json weights{{"gamma", report::json_number(r.weights_best.gamma)}};
  json K = nullptr;
  if (!r.best.scenarios.empty()) {
    const ScenarioOutcome& s0 = r.best.scenarios.front();
    weights["q_diag"] = report::json_vector(s0.q_diag);
    weights["r_diag"] = report::json_vector(s0.r_diag);
    weights["state_names"] = s0.state_names;
    weights["input_names"] = s0.input_names;
    if (s0.K.size()) K = report::json_matrix(s0.K);
  }
  json constraints = json::object();
  for (std::size_t i = 0; i < r.constraint_names.size(); ++i)
    constraints[r.constraint_names[i]] = report::json_number(r.best.constraints[i]);
  json starts = json::array();
  for (const StartOutcome& s : r.starts)
    starts.push_back({{"x_start", s.x_start},
                      {"x_best", s.x_best},
                      {"objective_best", report::json_number(s.objective_best)},
                      {"feasible", s.feasible},
                      {"evaluations", s.evaluations},
                      {"result", s.result},
                      {"message", s.message}});
  return {{"objective_start", report::json_number(r.objective_start)},
          {"objective_best", report::json_number(r.objective_best)},
          {"evaluations", r.evaluations},
          {"result", r.result},
          {"message", r.message},
          {"algorithm", r.algorithm},
          {"feasible", r.feasible},
          {"parameters", params},
          {"weights", weights},
          {"K", K},
          {"constraints", constraints},
          {"scenarios", scenarios_json(r.best)},
          {"scenarios_start", scenarios_json(r.start)},
          {"starts", starts},
          {"wall_time_s", r.wall_time_s},
          {"stopped", r.stopped}};
}

std::string history_csv(const TuneResult& r) {
  std::string out = "start,evaluation";
  for (const std::string& n : r.parameter_names) out += ",log10_" + n;
  out += ",objective";
  for (const std::string& n : r.constraint_names) out += "," + n;
  out += ",feasible\n";
  for (const HistoryEntry& h : r.history) {
    out += std::to_string(h.start) + "," + std::to_string(h.evaluation);
    for (double v : h.x) out += "," + fmt(v);
    out += "," + fmt(h.objective);
    for (double c : h.constraints) out += "," + fmt(c);
    out += h.feasible ? ",1\n" : ",0\n";
  }
  return out;
}

std::string convergence_svg(const TuneResult& r, const std::string& title) {
  plot::Panel best;
  best.title = "best feasible objective so far";
  plot::Panel each;
  each.title = "every evaluation";
  for (plot::Panel* p : {&best, &each}) p->x_label = "evaluation", p->y_label = "log10 objective";
  for (std::size_t s = 0; s < r.starts.size(); ++s) {
    std::vector<double> x, yb, ye;
    double so_far = std::numeric_limits<double>::infinity();
    for (const HistoryEntry& h : r.history) {
      if (h.start != static_cast<int>(s)) continue;
      if (h.feasible) so_far = std::min(so_far, h.objective);
      x.push_back(static_cast<double>(h.evaluation));
      yb.push_back(std::isfinite(so_far) && so_far > 0 ? std::log10(so_far) : std::numeric_limits<double>::quiet_NaN());
      ye.push_back(h.objective > 0 ? std::log10(h.objective) : std::numeric_limits<double>::quiet_NaN());
    }
    if (x.empty()) continue;
    const std::string label = "start " + std::to_string(s);
    const Eigen::VectorXd vx = Eigen::Map<Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
    best.series.push_back(
        {label, vx, Eigen::Map<Eigen::VectorXd>(yb.data(), static_cast<Eigen::Index>(yb.size())), {}, false});
    each.series.push_back(
        {label, vx, Eigen::Map<Eigen::VectorXd>(ye.data(), static_cast<Eigen::Index>(ye.size())), {}, true});
  }
  if (best.series.empty()) {
    best.series.push_back({"",
                           Eigen::VectorXd::Zero(1),
                           Eigen::VectorXd::Constant(1, std::log10(std::max(r.objective_start, 1e-300))),
                           {},
                           false});
    each.series = best.series;
  }
  plot::FigureOptions o;
  o.title = title;
  o.columns = 2;
  return plot::render_line_plots({best, each}, o);
}

}  // namespace bipedlqr::tune
