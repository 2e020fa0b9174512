#include "runtime/tune/start_result_json.h"

#include <string>
#include <utility>
#include <vector>

#include "runtime/common/error.h"
#include "runtime/report/json_values.h"

namespace bipedlqr::tune {

namespace {

using nlohmann::json;

json numbers(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(report::json_exact(x));
  return a;
}

json numbers(const Eigen::VectorXd& v) { return numbers(std::vector<double>(v.data(), v.data() + v.size())); }

json rows(const Eigen::MatrixXd& M) {
  json a = json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) a.push_back(numbers(Eigen::VectorXd(M.row(i).transpose())));
  return a;
}

[[noreturn]] void malformed(const std::string& key, const std::string& what) {
  throw InvalidArgument("tune: start result: " + (key.empty() ? std::string("the document") : "'" + key + "'") + " " +
                        what);
}

// A value of the document and its key, for the messages ("history[2].objective").
class Node {
 public:
  Node(const json& value, std::string key) : value_(&value), key_(std::move(key)) {}

  Node operator[](const char* name) const {
    if (!value_->is_object()) malformed(key_, "is not an object");
    const std::string key = key_.empty() ? std::string(name) : key_ + "." + name;
    const auto it = value_->find(name);
    if (it == value_->end()) malformed(key, "is missing");
    return {*it, key};
  }
  std::vector<Node> items() const {
    if (!value_->is_array()) malformed(key_, "is not a list");
    std::vector<Node> out;
    for (std::size_t i = 0; i < value_->size(); ++i)
      out.emplace_back((*value_)[i], key_ + "[" + std::to_string(i) + "]");
    return out;
  }
  std::vector<std::pair<std::string, Node>> entries() const {
    if (!value_->is_object()) malformed(key_, "is not an object");
    std::vector<std::pair<std::string, Node>> out;
    for (auto it = value_->begin(); it != value_->end(); ++it) out.emplace_back(it.key(), (*this)[it.key().c_str()]);
    return out;
  }
  bool is_null() const { return value_->is_null(); }

  double number() const {
    if (value_->is_number()) return value_->get<double>();
    if (value_->is_string()) {
      const std::string t = value_->get<std::string>();
      if (t == "nan" || t == "inf" || t == "-inf") return report::exact_double(*value_);
    }
    malformed(key_, "is not a number (nor \"nan\", \"inf\", \"-inf\")");
  }
  long integer() const {
    if (!value_->is_number_integer()) malformed(key_, "is not an integer");
    return value_->get<long>();
  }
  bool flag() const {
    if (!value_->is_boolean()) malformed(key_, "is not true or false");
    return value_->get<bool>();
  }
  std::string text() const {
    if (!value_->is_string()) malformed(key_, "is not a string");
    return value_->get<std::string>();
  }
  std::vector<double> numbers(std::size_t size = npos) const {
    std::vector<double> out;
    for (const Node& n : items()) out.push_back(n.number());
    if (size != npos && out.size() != size)
      malformed(key_, "has " + std::to_string(out.size()) + " values, not " + std::to_string(size));
    return out;
  }
  std::vector<std::string> texts() const {
    std::vector<std::string> out;
    for (const Node& n : items()) out.push_back(n.text());
    return out;
  }

  static constexpr std::size_t npos = static_cast<std::size_t>(-1);

 private:
  const json* value_;
  std::string key_;
};

Eigen::VectorXd vector_of(const Node& n) {
  const std::vector<double> v = n.numbers();
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

Eigen::MatrixXd matrix_of(const Node& n) {
  const std::vector<Node> list = n.items();
  std::vector<std::vector<double>> r;
  for (const Node& row : list) r.push_back(row.numbers(r.empty() ? Node::npos : r.front().size()));
  Eigen::MatrixXd M(static_cast<Eigen::Index>(r.size()), r.empty() ? 0 : static_cast<Eigen::Index>(r[0].size()));
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = 0; j < M.cols(); ++j) M(i, j) = r[i][j];
  return M;
}

Evaluation evaluation_of(const Node& n, std::size_t constraints) {
  Evaluation e;
  e.objective = n["objective"].number();
  e.constraints = n["constraints"].numbers(constraints);
  e.constraint_names = n["constraint_names"].texts();
  for (const Node& s : n["scenarios"].items()) {
    ScenarioOutcome o;
    o.label = s["label"].text();
    o.status = s["status"].text();
    o.failure = s["failure"].text();
    o.failed_at = s["failed_at"].number();
    o.pi_position = s["pi_position"].number();
    o.pi_velocity = s["pi_velocity"].number();
    o.term = s["term"].number();
    for (const auto& [joint, u] : s["peak_torque"].entries()) o.peak_torque[joint] = u.number();
    o.min_damping = s["min_damping"].number();
    o.K = matrix_of(s["K"]);
    o.state_names = s["state_names"].texts();
    o.input_names = s["input_names"].texts();
    o.q_diag = vector_of(s["q_diag"]);
    o.r_diag = vector_of(s["r_diag"]);
    o.penalized = s["penalized"].flag();
    e.scenarios.push_back(std::move(o));
  }
  return e;
}

}  // namespace

json evaluation_json(const Evaluation& e) {
  json scenarios = json::array();
  for (const ScenarioOutcome& s : e.scenarios) {
    json peaks = json::object();
    for (const auto& [joint, u] : s.peak_torque) peaks[joint] = report::json_exact(u);
    scenarios.push_back({{"label", s.label},
                         {"status", s.status},
                         {"failure", s.failure},
                         {"failed_at", report::json_exact(s.failed_at)},
                         {"pi_position", report::json_exact(s.pi_position)},
                         {"pi_velocity", report::json_exact(s.pi_velocity)},
                         {"term", report::json_exact(s.term)},
                         {"peak_torque", peaks},
                         {"min_damping", report::json_exact(s.min_damping)},
                         {"K", rows(s.K)},
                         {"state_names", s.state_names},
                         {"input_names", s.input_names},
                         {"q_diag", numbers(s.q_diag)},
                         {"r_diag", numbers(s.r_diag)},
                         {"penalized", s.penalized}});
  }
  return {{"objective", report::json_exact(e.objective)},
          {"constraints", numbers(e.constraints)},
          {"constraint_names", e.constraint_names},
          {"scenarios", scenarios}};
}

Evaluation evaluation_from_json(const json& j, const TunePlan& plan) {
  if (!plan.space) throw InvalidArgument("tune: evaluation_from_json: the plan is not one of plan_tuning");
  return evaluation_of(Node(j, ""), plan.start.constraints.size());
}

json start_result_json(const StartResult& r) {
  const StartOutcome& o = r.outcome;
  json history = json::array();
  for (const HistoryEntry& h : r.history)
    history.push_back({{"evaluation", h.evaluation},
                       {"x", numbers(h.x)},
                       {"objective", report::json_exact(h.objective)},
                       {"constraints", numbers(h.constraints)},
                       {"feasible", h.feasible},
                       {"penalized", h.penalized}});
  return {{"start", r.start},
          {"algorithm", r.algorithm},
          {"stopped", r.stopped},
          {"outcome",
           {{"x_start", numbers(o.x_start)},
            {"x_best", numbers(o.x_best)},
            {"objective_best", report::json_exact(o.objective_best)},
            {"feasible", o.feasible},
            {"evaluations", o.evaluations},
            {"nlopt_code", o.nlopt_code},
            {"result", o.result},
            {"message", o.message}}},
          {"history", history},
          {"best", r.best ? evaluation_json(*r.best) : json(nullptr)}};
}

StartResult start_result_from_json(const json& j, const TunePlan& plan) {
  if (!plan.space) throw InvalidArgument("tune: start_result_from_json: the plan is not one of plan_tuning");
  const Node doc(j, "");
  const std::size_t n = plan.space->size(), m = plan.start.constraints.size();
  StartResult r;
  const long start = doc["start"].integer();
  if (start < 0 || start >= static_cast<long>(plan.x0.size()))
    malformed("start", "is " + std::to_string(start) + ", not one of the run's starts 0 to " +
                           std::to_string(static_cast<long>(plan.x0.size()) - 1));
  r.start = static_cast<int>(start);
  r.algorithm = doc["algorithm"].text();
  r.stopped = doc["stopped"].flag();

  const Node out = doc["outcome"];
  StartOutcome& o = r.outcome;
  o.x_start = out["x_start"].numbers(n);
  if (o.x_start != plan.x0[r.start])
    malformed("outcome.x_start", "is not the run's first point of start " + std::to_string(r.start) +
                                     " (a result of another run: other bounds, start or seed)");
  o.x_best = out["x_best"].numbers(n);
  o.objective_best = out["objective_best"].number();
  o.feasible = out["feasible"].flag();
  o.evaluations = out["evaluations"].integer();
  o.nlopt_code = static_cast<int>(out["nlopt_code"].integer());
  o.result = out["result"].text();
  o.message = out["message"].text();

  for (const Node& h : doc["history"].items())
    r.history.push_back({r.start, h["evaluation"].integer(), h["x"].numbers(n), h["objective"].number(),
                         h["constraints"].numbers(m), h["feasible"].flag(), h["penalized"].flag()});
  const Node best = doc["best"];
  if (!best.is_null()) r.best = evaluation_of(best, m);
  return r;
}

}  // namespace bipedlqr::tune
