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
  out += ",feasible,penalized\n";
  for (const HistoryEntry& h : r.history) {
    out += std::to_string(h.start) + "," + std::to_string(h.evaluation);
    for (double v : h.x) out += "," + fmt(v);
    out += "," + fmt(h.objective);
    for (double c : h.constraints) out += "," + fmt(c);
    out += h.feasible ? ",1" : ",0";
    out += h.penalized ? ",1\n" : ",0\n";
  }
  return out;
}

std::string convergence_svg(const TuneResult& r, const std::string& title) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto log_of = [nan](double v) { return v > 0 && std::isfinite(v) ? std::log10(v) : nan; };
  auto vec = [](const std::vector<double>& v) {
    return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
  };
  auto series = [](std::string label, Eigen::VectorXd x, Eigen::VectorXd y, std::string color) {
    plot::Series s;
    s.label = std::move(label);
    s.x = std::move(x);
    s.y = std::move(y);
    s.color = std::move(color);
    return s;
  };
  plot::Panel best;
  best.title = "best feasible objective so far";
  plot::Panel each;
  each.title = "every evaluation";
  for (plot::Panel* p : {&best, &each}) {
    p->x_label = "evaluation", p->y_label = "log10 objective";
    p->off_scale_label = "penalty";
    p->legend_at = plot::LegendCorner::best_fit;
  }
  // The penalty evaluations of every start, and each start's last evaluation when stopped.
  std::vector<double> penalty_x, penalty_y, stop_x, stop_best, stop_each;
  for (std::size_t s = 0; s < r.starts.size(); ++s) {
    // The best feasible objective so far among the evaluations that scored a PI; a start that has
    // none shows its best penalty instead (how long its runs survived).
    double scored_best = std::numeric_limits<double>::infinity(), penalty_best = scored_best;
    std::vector<double> x, best_y, penalty_best_y, scored_x, scored_y;
    double last = nan;
    for (const HistoryEntry& h : r.history) {
      if (h.start != static_cast<int>(s)) continue;
      double& so_far = h.penalized ? penalty_best : scored_best;
      if (h.feasible) so_far = std::min(so_far, h.objective);
      const double e = static_cast<double>(h.evaluation);
      x.push_back(e);
      best_y.push_back(log_of(scored_best));
      penalty_best_y.push_back(log_of(penalty_best));
      (h.penalized ? penalty_x : scored_x).push_back(e);
      (h.penalized ? penalty_y : scored_y).push_back(log_of(h.objective));
      last = log_of(h.objective);
    }
    if (x.empty()) continue;
    const std::vector<double>& best_line = std::isfinite(scored_best) ? best_y : penalty_best_y;
    const std::string label = "start " + std::to_string(s);
    const std::string color = plot::series_color(static_cast<int>(s));
    best.series.push_back(series(label, vec(x), vec(best_line), color));
    best.series.back().sets_range = std::isfinite(scored_best);  // a penalty line would flatten the others
    plot::Series dots = series(label, vec(scored_x), vec(scored_y), color);
    dots.line = false;
    dots.marker = plot::PointMarker::dot;
    each.series.push_back(dots);
    stop_x.push_back(x.back());
    stop_best.push_back(best_line.back());
    stop_each.push_back(last);
  }
  if (!penalty_x.empty()) {
    plot::Series crosses = series("fell or no CARE solution (penalty)", vec(penalty_x), vec(penalty_y), "#d62728");
    crosses.line = false;
    crosses.marker = plot::PointMarker::cross;
    crosses.sets_range = false;
    each.series.push_back(crosses);
  }
  if (r.stopped && !stop_x.empty()) {
    plot::Series stop = series("interrupted here", vec(stop_x), vec(stop_best), "#111111");
    stop.line = false;
    stop.marker = plot::PointMarker::square;
    stop.sets_range = false;
    best.series.push_back(stop);
    stop.y = vec(stop_each);
    each.series.push_back(stop);
  }
  if (best.series.empty()) {
    best.series.push_back(series({}, Eigen::VectorXd::Zero(1),
                                 Eigen::VectorXd::Constant(1, std::log10(std::max(r.objective_start, 1e-300))), {}));
    each.series = best.series;
  }
  plot::FigureOptions o;
  o.title = title;
  if (r.stopped) o.title += title.empty() ? "interrupted" : " (interrupted)";
  o.columns = 2;
  return plot::render_line_plots({best, each}, o);
}

}  // namespace bipedlqr::tune
