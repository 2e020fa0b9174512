#include "runtime/fault/fault_study.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/experiment/experiment_json.h"
#include "runtime/fault/composed_supervisor.h"
#include "runtime/fault/fault_walk_json.h"
#include "runtime/plot/heat_map.h"

namespace bipedlqr {

using nlohmann::json;

namespace {

// SplitMix64: the scenario's own stream from the study's seed, and uniform doubles from 53 bits
// (the same on every platform, unlike the standard distributions).
std::uint64_t splitmix(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
double uniform(std::uint64_t& s) { return static_cast<double>(splitmix(s) >> 11) * 0x1.0p-53; }

FaultScenario draw(int index, std::uint64_t seed, const std::vector<std::string>& joints, int steps, double ssp) {
  std::uint64_t s = seed ^ (0xD1B54A32D192ED03ULL * static_cast<std::uint64_t>(index + 1));
  splitmix(s);
  FaultScenario sc;
  sc.index = index;
  sc.fault.joint = joints[static_cast<std::size_t>(uniform(s) * static_cast<double>(joints.size()))];
  sc.fault.kind = uniform(s) < 0.5 ? FaultKind::free : FaultKind::locked;
  // Anywhere from the first step's first tenth to 80 % of the nominal walk.
  sc.fault.time = ssp * (0.1 + uniform(s) * (0.8 * steps - 0.1));
  sc.detection = uniform(s) < 0.75 ? DetectionKind::observer : DetectionKind::delay;
  sc.delay = sc.detection == DetectionKind::delay ? 0.005 + 0.045 * uniform(s) : 0.0;
  const double level[] = {0.0, 1e-3, 1e-2};
  sc.noise_qd = level[std::min<std::size_t>(2, static_cast<std::size_t>(uniform(s) * 3))];
  sc.noise_q = sc.noise_qd / 10;
  sc.noise_seed = splitmix(s);
  return sc;
}

ScenarioOutcome outcome_of(const FaultWalkResult& r) {
  ScenarioOutcome o;
  o.completed = r.walk.completed;
  o.steps = r.walk.steps_completed;
  o.failure = r.walk.failure;
  o.mean_pi_position = r.mean_pi_position;
  o.worst_touchdown_error = r.worst_touchdown_error;
  o.peak_torque = r.peak_torque;
  o.detection_latency = r.detection_latency;
  o.detected_correctly = r.detected_correctly;
  o.fault_reached = r.fault_time.has_value();
  o.false_alarms = r.false_alarms;
  return o;
}

}  // namespace

FaultStudyResult run_fault_study(const FaultStudyOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  if (o.scenarios < 1 || o.scenarios > 1'000'000)
    throw InvalidArgument("faults: the number of scenarios must lie in [1, 10⁶] (got " + std::to_string(o.scenarios) +
                          ")");
  if (o.strategies.empty()) throw InvalidArgument("faults: no strategy to run");
  if (o.threads < 0 || o.threads > 256)
    throw InvalidArgument("faults: threads must lie in [0, 256] (got " + std::to_string(o.threads) + ")");
  if (o.time_bins < 1 || o.time_bins > 100) throw InvalidArgument("faults: time bins must lie in [1, 100]");
  FaultStudyResult res;
  res.options = o;
  // The fault-free designs, once, in this thread: they check the walk and report the MJLS solves.
  {
    Walker walker(o.walk.walk);
    res.joints = failable_joints(walker);
    if (res.joints.empty()) throw InvalidArgument("faults: no joint of the walk is a joint of both phases");
    ModeControllers mc(walker, res.joints, o.walk.lock_bucket, o.walk.mjls);
    check_detection_options(o.walk.detection, "faults");
    check_brake_options(o.walk.brakes, "faults");
    if (o.walk.walk.step.controller_kind == ControllerKind::mpc)
      ComposedSupervisor::check_periods(o.walk.walk.step.control_period, o.walk.detection.period);
    for (FaultStrategy s : o.strategies)
      for (int k = 0; k < std::min(2, o.walk.walk.steps); ++k) {
        if (uses_mjls(s))
          mc.mjls(k, FaultMode{}, uses_brakes(s));
        else
          mc.lqr(k, FaultMode{});
      }
    res.mjls = mc.mjls_reports();
  }
  for (int i = 0; i < o.scenarios; ++i)
    res.scenarios.push_back(draw(i, o.seed, res.joints, o.walk.walk.steps, o.walk.walk.step.ssp));
  res.outcomes.assign(res.scenarios.size(), std::vector<ScenarioOutcome>(o.strategies.size()));

  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  res.threads = std::min(o.threads > 0 ? o.threads : static_cast<int>(hw), o.scenarios);
  std::atomic<int> next{0};
  std::mutex mutex;
  std::exception_ptr error;
  int error_index = o.scenarios;
  auto worker = [&] {
    Walker walker(o.walk.walk);
    ModeControllers mc(walker, res.joints, o.walk.lock_bucket, o.walk.mjls);
    double design = 0, sim = 0, detect = 0;
    for (int i = next++; i < o.scenarios; i = next++) {
      const FaultScenario& sc = res.scenarios[static_cast<std::size_t>(i)];
      try {
        for (std::size_t s = 0; s < o.strategies.size(); ++s) {
          FaultWalkSpec spec = o.walk;
          spec.faults = {sc.fault};
          spec.strategy = o.strategies[s];
          spec.detection.kind = sc.detection;
          spec.detection.delay = sc.delay;
          spec.detection.noise_q = sc.noise_q, spec.detection.noise_qd = sc.noise_qd;
          spec.detection.seed = sc.noise_seed;
          try {
            const FaultWalkResult r = run_fault_walk(spec, walker, mc);
            design += r.design_s, sim += r.simulate_s, detect += r.detect_s;
            res.outcomes[static_cast<std::size_t>(i)][s] = outcome_of(r);
          } catch (const NoSolution& e) {
            // A mode's design has no stabilizing solution: the strategy has no controller for it.
            ScenarioOutcome& out = res.outcomes[static_cast<std::size_t>(i)][s];
            out.failure = std::string("no controller: ") + e.what();
          }
        }
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (i < error_index) error = std::current_exception(), error_index = i;
        next = o.scenarios;
      }
    }
    const std::lock_guard<std::mutex> lock(mutex);
    res.design_s += design, res.simulate_s += sim, res.detect_s += detect;
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < res.threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

namespace {

struct Tally {
  int walks = 0, completed = 0, steps = 0, detected = 0, correct = 0, false_alarms = 0, reached = 0;
  int with_pi = 0, with_td = 0;
  double pi_sum = 0, pi_worst = 0, td_sum = 0, td_worst = 0, peak = 0, latency_sum = 0;
  void add(const ScenarioOutcome& o) {
    ++walks;
    completed += o.completed;
    steps += o.steps;
    reached += o.fault_reached;
    if (o.mean_pi_position)
      ++with_pi, pi_sum += *o.mean_pi_position, pi_worst = std::max(pi_worst, *o.mean_pi_position);
    if (o.worst_touchdown_error)
      ++with_td, td_sum += *o.worst_touchdown_error, td_worst = std::max(td_worst, *o.worst_touchdown_error);
    peak = std::max(peak, o.peak_torque);
    false_alarms += o.false_alarms;
    if (o.detection_latency) ++detected, latency_sum += *o.detection_latency, correct += o.detected_correctly;
  }
  json to_json() const {
    json j;
    j["walks"] = walks;
    j["walks_completed"] = completed;
    j["steps_completed"] = steps;
    j["faults_reached"] = reached;
    // Means over the walks that have the figure; null where none has (a group without walks, walks
    // that ended before Δ or before any touchdown).
    auto or_null = [](int n, double v) { return n ? json(v) : json(nullptr); };
    j["mean_pi_position"] = or_null(with_pi, with_pi ? pi_sum / with_pi : 0);
    j["worst_pi_position"] = or_null(with_pi, pi_worst);
    j["mean_touchdown_error_m"] = or_null(with_td, with_td ? td_sum / with_td : 0);
    j["worst_touchdown_error_m"] = or_null(with_td, td_worst);
    j["peak_torque_nm"] = or_null(walks, peak);
    j["faults_detected"] = detected;
    j["detections_classified_correctly"] = correct;
    j["mean_detection_latency_s"] = detected ? json(latency_sum / detected) : json(nullptr);
    j["false_alarms"] = false_alarms;
    return j;
  }
};

}  // namespace

json fault_study_json(const FaultStudyResult& r) {
  const FaultStudyOptions& o = r.options;
  json j;
  j["scenarios"] = static_cast<int>(r.scenarios.size());
  j["seed"] = o.seed;
  j["steps"] = o.walk.walk.steps;
  j["model"] = o.walk.walk.step.model;
  add_controller_json(j, o.walk.walk.step);  // the nominal controller, before a detection
  j["joints"] = r.joints;
  j["strategies"] = json::array();
  for (std::size_t s = 0; s < o.strategies.size(); ++s) {
    Tally all;
    std::vector<std::pair<std::string, Tally>> by;  // "<joint>:<kind>", in joint then kind order
    for (const std::string& jn : r.joints)
      for (const char* k : {"free", "locked"}) by.emplace_back(jn + ":" + k, Tally{});
    for (std::size_t i = 0; i < r.scenarios.size(); ++i) {
      const ScenarioOutcome& out = r.outcomes[i][s];
      all.add(out);
      const std::string key = r.scenarios[i].fault.joint + ":" + to_string(r.scenarios[i].fault.kind);
      for (auto& [name, t] : by)
        if (name == key) t.add(out);
    }
    json e = all.to_json();
    e["name"] = to_string(o.strategies[s]);
    e["by_fault"] = json::array();
    for (const auto& [name, t] : by) {
      json b = t.to_json();
      const std::size_t c = name.find(':');
      b["joint"] = name.substr(0, c), b["kind"] = name.substr(c + 1);
      e["by_fault"].push_back(b);
    }
    j["strategies"].push_back(e);
  }
  j["mjls"] = json::array();
  for (const MjlsReport& m : r.mjls) j["mjls"].push_back(mjls_report_json(m));
  j["scenario_list"] = json::array();
  for (std::size_t i = 0; i < r.scenarios.size(); ++i) {
    const FaultScenario& sc = r.scenarios[i];
    json e{{"index", sc.index},
           {"fault", to_string(sc.fault)},
           {"detection", sc.detection == DetectionKind::delay ? "delay:" + format_number(sc.delay, 6) : "observer"},
           {"noise_q", sc.noise_q},
           {"noise_qd", sc.noise_qd}};
    for (std::size_t s = 0; s < o.strategies.size(); ++s) {
      const ScenarioOutcome& out = r.outcomes[i][s];
      e["results"][to_string(o.strategies[s])] = {
          {"completed", out.completed},
          {"steps_completed", out.steps},
          {"mean_pi_position", out.mean_pi_position ? json(*out.mean_pi_position) : json(nullptr)},
          {"detection_latency_s", out.detection_latency ? json(*out.detection_latency) : json(nullptr)},
          {"failure", out.failure}};
    }
    j["scenario_list"].push_back(e);
  }
  return j;
}

std::string fault_heat_map_svg(const FaultStudyResult& r, std::size_t s) {
  const FaultStudyOptions& o = r.options;
  const int B = o.time_bins;
  const double span = 0.8 * o.walk.walk.steps * o.walk.walk.step.ssp;
  plot::HeatMap m;
  m.title = "Walks completed: strategy " + std::string(to_string(o.strategies.at(s))) + ", " +
            std::to_string(r.scenarios.size()) + " scenarios, " + std::to_string(o.walk.walk.steps) + " steps";
  m.x_label = "fault time in the walk, s";
  m.y_label = "failed joint";
  for (int b = 0; b < B; ++b)
    m.columns.push_back(format_number(span * b / B, 2) + "–" + format_number(span * (b + 1) / B, 2));
  for (const std::string& jn : r.joints)
    for (const char* k : {"free", "locked"}) m.rows.push_back(jn + " " + k);
  std::vector<std::vector<int>> done(m.rows.size(), std::vector<int>(static_cast<std::size_t>(B), 0)), all = done;
  for (std::size_t i = 0; i < r.scenarios.size(); ++i) {
    const FaultScenario& sc = r.scenarios[i];
    const auto jr =
        static_cast<std::size_t>(std::find(r.joints.begin(), r.joints.end(), sc.fault.joint) - r.joints.begin());
    const std::size_t row = 2 * jr + (sc.fault.kind == FaultKind::locked ? 1 : 0);
    const auto col = static_cast<std::size_t>(std::clamp(static_cast<int>(sc.fault.time / span * B), 0, B - 1));
    ++all[row][col];
    done[row][col] += r.outcomes[i][s].completed;
  }
  m.values.assign(m.rows.size(), std::vector<std::optional<double>>(static_cast<std::size_t>(B)));
  m.cell_text.assign(m.rows.size(), std::vector<std::string>(static_cast<std::size_t>(B)));
  for (std::size_t a = 0; a < m.rows.size(); ++a)
    for (std::size_t b = 0; b < static_cast<std::size_t>(B); ++b)
      if (all[a][b]) {
        m.values[a][b] = static_cast<double>(done[a][b]) / all[a][b];
        m.cell_text[a][b] = std::to_string(done[a][b]) + "/" + std::to_string(all[a][b]);
      }
  return plot::heat_map_svg(m);
}

}  // namespace bipedlqr
