#include "runtime/fault/fault_study.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/common/shard_range.h"
#include "runtime/experiment/experiment_json.h"
#include "runtime/fault/composed_supervisor.h"
#include "runtime/fault/fault_walk_json.h"
#include "runtime/plot/heat_map.h"
#include "runtime/report/json_values.h"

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

struct FaultStudyWorkspace::Impl {
  struct Thread {
    std::unique_ptr<Walker> walker;
    std::unique_ptr<ModeControllers> controllers;  // designs for `walker`
  };
  std::string inputs;  // fault_study_inputs_json of the options designed for; empty: none yet
  std::vector<std::string> joints;
  std::vector<MjlsReport> mjls;
  std::vector<std::unique_ptr<Thread>> threads;
};

FaultStudyWorkspace::FaultStudyWorkspace() : impl(std::make_unique<Impl>()) {}
FaultStudyWorkspace::~FaultStudyWorkspace() = default;

FaultStudyResult run_fault_study(const FaultStudyOptions& o) { return run_fault_study(o, FaultStudyProgress{}); }

FaultStudyResult run_fault_study(const FaultStudyOptions& o, const FaultStudyProgress& progress) {
  const auto wall0 = std::chrono::steady_clock::now();
  if (o.scenarios < 1 || o.scenarios > 1'000'000)
    throw InvalidArgument("faults: the number of scenarios must lie in [1, 10⁶] (got " + std::to_string(o.scenarios) +
                          ")");
  if (o.strategies.empty()) throw InvalidArgument("faults: no strategy to run");
  if (o.threads < 0 || o.threads > 256)
    throw InvalidArgument("faults: threads must lie in [0, 256] (got " + std::to_string(o.threads) + ")");
  if (o.time_bins < 1 || o.time_bins > 100) throw InvalidArgument("faults: time bins must lie in [1, 100]");
  const int begin = o.range_begin, end = o.range_end == 0 ? o.scenarios : o.range_end;
  if (begin < 0 || end > o.scenarios || begin >= end)
    throw InvalidArgument("faults: the range of scenarios [" + std::to_string(begin) + ", " + std::to_string(end) +
                          ") is empty or outside [0, " + std::to_string(o.scenarios) + ")");
  const int count = end - begin;
  FaultStudyResult res;
  res.options = o;
  // The fault-free designs, once, in this thread (or once per workspace): they check the walk and
  // report the MJLS solves.
  FaultStudyWorkspace local;
  FaultStudyWorkspace::Impl& ws = *(progress.workspace ? progress.workspace : &local)->impl;
  const std::string inputs = fault_study_inputs_json(o).dump();
  if (ws.inputs != inputs) {
    ws.inputs.clear(), ws.threads.clear();
    Walker walker(o.walk.walk);
    ws.joints = failable_joints(walker);
    if (ws.joints.empty()) throw InvalidArgument("faults: no joint of the walk is a joint of both phases");
    ModeControllers mc(walker, ws.joints, o.walk.lock_bucket, o.walk.mjls);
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
    ws.mjls = mc.mjls_reports();
    ws.inputs = inputs;
  }
  res.joints = ws.joints;
  res.mjls = ws.mjls;
  for (int i = begin; i < end; ++i)
    res.scenarios.push_back(draw(i, o.seed, res.joints, o.walk.walk.steps, o.walk.walk.step.ssp));
  res.outcomes.assign(res.scenarios.size(), std::vector<ScenarioOutcome>(o.strategies.size()));
  if (progress.chunk < 0) throw InvalidArgument("faults: a chunk of scenarios must be ≥ 1 (or 0: none)");
  int resumed = 0;
  if (const FaultStudyResult* done = progress.resume) {
    if (done->joints != res.joints || done->outcomes.size() != done->scenarios.size() ||
        done->scenarios.size() > res.scenarios.size())
      throw InvalidArgument("faults: the scenarios to resume are not of this study (joints or counts differ)");
    for (std::size_t i = 0; i < done->scenarios.size(); ++i) {
      if (done->scenarios[i].index != res.scenarios[i].index ||
          to_string(done->scenarios[i].fault) != to_string(res.scenarios[i].fault) ||
          done->outcomes[i].size() != o.strategies.size())
        throw InvalidArgument("faults: the scenarios to resume are not the first of the range (scenario " +
                              std::to_string(done->scenarios[i].index) + ")");
      res.outcomes[i] = done->outcomes[i];
    }
    resumed = static_cast<int>(done->scenarios.size());
    res.design_s = done->design_s, res.simulate_s = done->simulate_s, res.detect_s = done->detect_s;
  }
  res.resumed = resumed;

  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  res.threads = std::max(1, std::min(o.threads > 0 ? o.threads : static_cast<int>(hw), count - resumed));
  // Scenarios are taken in index order; `frontier` is the end of the prefix all done, and a chunk is
  // reported once the frontier passes its end, so the chunks are the same whatever the threads.
  std::atomic<int> next{resumed};
  std::mutex mutex;
  std::exception_ptr error;
  int error_index = count;
  std::vector<char> finished(static_cast<std::size_t>(count), 0);
  std::fill(finished.begin(), finished.begin() + resumed, 1);
  int frontier = resumed, reported = resumed, stopped_at = -1;
  const auto partial = [&](int done) {
    FaultStudyResult p;
    p.options = res.options, p.joints = res.joints, p.mjls = res.mjls, p.threads = res.threads;
    p.scenarios.assign(res.scenarios.begin(), res.scenarios.begin() + done);
    p.outcomes.assign(res.outcomes.begin(), res.outcomes.begin() + done);
    p.design_s = res.design_s, p.simulate_s = res.simulate_s, p.detect_s = res.detect_s;
    p.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count() +
               (progress.resume ? progress.resume->wall_s : 0.0);
    p.resumed = resumed;
    return p;
  };
  // Under the lock: marks scenario i done and reports the chunks it completes.
  const auto mark_done = [&](int i) {
    finished[static_cast<std::size_t>(i)] = 1;
    ++res.walked;
    while (frontier < count && finished[static_cast<std::size_t>(frontier)]) ++frontier;
    if (progress.chunk == 0 || !progress.on_chunk) return;
    while (stopped_at < 0 && reported < count && frontier >= std::min(reported + progress.chunk, count)) {
      reported = std::min(reported + progress.chunk, count);
      if (!progress.on_chunk(partial(reported))) stopped_at = reported, next = count;
    }
  };
  const auto stop_asked = [&] { return progress.stop && progress.stop->load(); };
  while (ws.threads.size() < static_cast<std::size_t>(res.threads)) {
    auto slot = std::make_unique<FaultStudyWorkspace::Impl::Thread>();
    slot->walker = std::make_unique<Walker>(o.walk.walk);
    slot->controllers = std::make_unique<ModeControllers>(*slot->walker, res.joints, o.walk.lock_bucket, o.walk.mjls);
    ws.threads.push_back(std::move(slot));
  }
  auto worker = [&](int t) {
    Walker& walker = *ws.threads[static_cast<std::size_t>(t)]->walker;
    ModeControllers& mc = *ws.threads[static_cast<std::size_t>(t)]->controllers;
    double design = 0, sim = 0, detect = 0;
    for (int i = stop_asked() ? count : next++; i < count; i = stop_asked() ? count : next++) {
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
        const std::lock_guard<std::mutex> lock(mutex);
        // The walks' times so far, for a checkpoint's; this thread's are added once, at its end.
        res.design_s += design, res.simulate_s += sim, res.detect_s += detect;
        design = sim = detect = 0;
        mark_done(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (i < error_index) error = std::current_exception(), error_index = i;
        next = count;
      }
    }
    const std::lock_guard<std::mutex> lock(mutex);
    res.design_s += design, res.simulate_s += sim, res.detect_s += detect;
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < res.threads; ++t) pool.emplace_back(worker, t);
  worker(0);
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  if ((stopped_at >= 0 && stopped_at < count) || frontier < count) {
    // Stopped: the prefix done (a scenario done beyond a gap is dropped: it is walked again on resumption).
    const int done = stopped_at >= 0 ? std::min(stopped_at, frontier) : frontier;
    res.stopped = true;
    res.scenarios.resize(static_cast<std::size_t>(done));
    res.outcomes.resize(static_cast<std::size_t>(done));
  }
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (progress.resume) res.wall_s += progress.resume->wall_s;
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

std::pair<int, int> fault_study_shard_range(int scenarios, int i, int n) {
  return shard_range(scenarios, i, n, "scenarios");
}

json fault_study_inputs_json(const FaultStudyOptions& o) {
  const FaultWalkSpec& f = o.walk;
  const WalkSpec& w = f.walk;
  json j;
  j["scenarios"] = o.scenarios;
  j["seed"] = o.seed;
  j["strategies"] = json::array();
  for (FaultStrategy s : o.strategies) j["strategies"].push_back(to_string(s));
  j["time_bins"] = o.time_bins;
  j["experiment"] = spec_json(w.step);
  j["walk"] = {{"steps", w.steps},
               {"fault_step", w.fault_step},
               {"touchdown", to_string(w.touchdown)},
               {"dsp", to_string(w.dsp)},
               {"min_step_fraction", w.min_step_fraction},
               {"max_overrun", w.max_overrun},
               {"friction", w.friction ? json(*w.friction) : json(nullptr)}};
  const DetectionOptions& d = f.detection;
  j["detection"] = {{"period_s", d.period},        {"observer_gain", d.observer_gain},
                    {"threshold_nm", d.threshold}, {"noise_margin", d.noise_margin},
                    {"dwell_s", d.dwell},          {"lock_rate", d.lock_rate},
                    {"blank_s", d.blank}};
  j["brakes"] = {{"lock_window_rad", f.brakes.lock_window},
                 {"release_error_rad", f.brakes.release_error},
                 {"touchdown_guard", f.brakes.touchdown_guard}};
  j["mjls"] = {{"fault_rate", f.mjls.fault_rate},       {"brake_rate", f.mjls.brake_rate},
               {"release_rate", f.mjls.release_rate},   {"fictitious_decay", f.mjls.fictitious_decay},
               {"tolerance", f.mjls.coupled.tolerance}, {"max_iterations", f.mjls.coupled.max_iterations}};
  j["bumpless_s"] = f.bumpless_time;
  j["lock_bucket_rad"] = f.lock_bucket;
  return j;
}

namespace {

ControllerKind parse_controller(const std::string& name, bool& reduced) {
  reduced = name == "reduced";
  if (name == "full" || reduced) return ControllerKind::lqr;
  for (ControllerKind k : {ControllerKind::tvlqr, ControllerKind::mpc})
    if (name == to_string(k)) return k;
  throw InvalidArgument("unknown controller \"" + name + "\"");
}

// A scenario's results, per strategy, as fault_study_part_json writes them.
std::vector<ScenarioOutcome> outcomes_of_json(const json& results) {
  std::vector<ScenarioOutcome> outs;
  for (const json& x : results) {
    ScenarioOutcome out;
    out.completed = x.at("completed").get<bool>();
    out.steps = x.at("steps").get<int>();
    out.failure = x.at("failure").get<std::string>();
    out.mean_pi_position = report::exact_optional(x.at("mean_pi_position"));
    out.worst_touchdown_error = report::exact_optional(x.at("worst_touchdown_error_m"));
    out.peak_torque = report::exact_double(x.at("peak_torque_nm"));
    out.detection_latency = report::exact_optional(x.at("detection_latency_s"));
    out.detected_correctly = x.at("detected_correctly").get<bool>();
    out.fault_reached = x.at("fault_reached").get<bool>();
    out.false_alarms = x.at("false_alarms").get<int>();
    outs.push_back(out);
  }
  return outs;
}

}  // namespace

json fault_study_part_json(const FaultStudyResult& r) {
  const FaultStudyOptions& o = r.options;
  json j;
  j["inputs"] = fault_study_inputs_json(o);
  const int begin = r.scenarios.empty() ? o.range_begin : r.scenarios.front().index;
  j["range"] = {begin, begin + static_cast<int>(r.scenarios.size())};
  j["joints"] = r.joints;
  j["mjls"] = json::array();
  for (const MjlsReport& m : r.mjls) {
    json e = mjls_report_json(m);
    e["at_s"] = report::json_exact(m.at), e["max_residual"] = report::json_exact(m.max_residual);
    j["mjls"].push_back(e);
  }
  j["outcomes"] = json::array();
  for (std::size_t i = 0; i < r.scenarios.size(); ++i) {
    json results = json::array();
    for (const ScenarioOutcome& out : r.outcomes[i])
      results.push_back({{"completed", out.completed},
                         {"steps", out.steps},
                         {"failure", out.failure},
                         {"mean_pi_position", report::json_exact(out.mean_pi_position)},
                         {"worst_touchdown_error_m", report::json_exact(out.worst_touchdown_error)},
                         {"peak_torque_nm", report::json_exact(out.peak_torque)},
                         {"detection_latency_s", report::json_exact(out.detection_latency)},
                         {"detected_correctly", out.detected_correctly},
                         {"fault_reached", out.fault_reached},
                         {"false_alarms", out.false_alarms}});
    j["outcomes"].push_back(
        {{"index", r.scenarios[i].index}, {"fault", to_string(r.scenarios[i].fault)}, {"results", results}});
  }
  j["timings"] = {{"wall_s", r.wall_s},
                  {"design_s", r.design_s},
                  {"simulate_s", r.simulate_s},
                  {"detect_s", r.detect_s},
                  {"threads", r.threads}};
  return j;
}

FaultStudyResult fault_study_from_parts(const std::vector<json>& parts) {
  if (parts.empty()) throw InvalidArgument("merge: no part to merge");
  auto part_name = [](std::size_t k) { return "merge: part " + std::to_string(k + 1); };
  // The parts in the order of their ranges; a gap or an overlap shows between neighbours.
  std::vector<std::pair<int, std::size_t>> order;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const json& p = parts[k];
    for (const char* key : {"inputs", "range", "joints", "mjls", "outcomes"})
      if (!p.is_object() || !p.contains(key))
        throw InvalidArgument(part_name(k) + ": not a part of a fault study (no " + key + ")");
    for (const char* key : {"inputs", "joints", "mjls"})
      if (p.at(key) != parts[0].at(key)) throw InvalidArgument(part_name(k) + ": its " + key + " differ from part 1's");
    if (!p.at("range").is_array() || p.at("range").size() != 2 || !p.at("range")[0].is_number_integer() ||
        !p.at("range")[1].is_number_integer())
      throw InvalidArgument(part_name(k) + ": its range is not [begin, end)");
    order.emplace_back(p.at("range")[0].get<int>(), k);
  }
  std::sort(order.begin(), order.end());

  FaultStudyResult res;
  FaultStudyOptions& o = res.options;
  try {
    const json& in = parts[0]["inputs"];
    o.scenarios = in.at("scenarios").get<int>();
    o.seed = in.at("seed").get<std::uint64_t>();
    o.strategies.clear();
    for (const json& s : in.at("strategies")) o.strategies.push_back(parse_fault_strategy(s.get<std::string>()));
    o.time_bins = in.at("time_bins").get<int>();
    o.walk.walk.steps = in.at("walk").at("steps").get<int>();
    const json& e = in.at("experiment");
    ExperimentSpec& step = o.walk.walk.step;
    step.model = e.at("model").get<std::string>();
    step.ssp = e.at("ssp_s").get<double>();
    step.controller_kind = parse_controller(e.at("controller").get<std::string>(), step.reduced);
    if (step.controller_kind != ControllerKind::lqr) {
      step.control_period = e.at("control_period_s").get<double>();
      step.terminal = tvlqr::parse_terminal_weight(e.at("terminal_weight").get<std::string>());
    }
    if (step.controller_kind == ControllerKind::mpc) {
      step.mpc_horizon = e.at("mpc_horizon_s").get<double>();
      step.mpc_resolve_period = e.at("mpc_resolve_period_s").get<double>();
    }
    res.joints = parts[0].at("joints").get<std::vector<std::string>>();
    for (const json& m : parts[0].at("mjls"))
      res.mjls.push_back({m.at("phase").get<std::string>(), report::exact_double(m.at("at_s")),
                          m.at("brakes").get<bool>(), m.at("modes").get<std::vector<std::string>>(),
                          m.at("iterations").get<int>(), report::exact_double(m.at("max_residual"))});
  } catch (const json::exception& e) {
    throw InvalidArgument(part_name(0) + ": malformed inputs (" + e.what() + ")");
  }
  if (res.joints.empty()) throw InvalidArgument(part_name(0) + ": no joints");

  int expected = 0;
  for (const auto& [begin, k] : order) {
    const json& p = parts[k];
    try {
      const int end = p.at("range").at(1).get<int>();
      if (begin != expected)
        throw InvalidArgument(
            part_name(k) + ": its scenarios [" + std::to_string(begin) + ", " + std::to_string(end) + ") " +
            (begin > expected ? "leave [" : "overlap [") + std::to_string(std::min(begin, expected)) + ", " +
            std::to_string(std::max(begin, expected)) + ") " + (begin > expected ? "to no part" : "of another part"));
      if (end <= begin || end > o.scenarios || p.at("outcomes").size() != static_cast<std::size_t>(end - begin))
        throw InvalidArgument(part_name(k) + ": its range and its outcomes do not agree");
      for (const json& sc : p.at("outcomes")) {
        const int index = sc.at("index").get<int>();
        if (index != expected) throw InvalidArgument(part_name(k) + ": its outcomes are not in the range's order");
        res.scenarios.push_back(draw(index, o.seed, res.joints, o.walk.walk.steps, o.walk.walk.step.ssp));
        if (to_string(res.scenarios.back().fault) != sc.at("fault").get<std::string>())
          throw InvalidArgument(part_name(k) + ": scenario " + std::to_string(index) + "'s fault is " +
                                sc.at("fault").get<std::string>() + ", the seed draws " +
                                to_string(res.scenarios.back().fault));
        const json& results = sc.at("results");
        if (results.size() != o.strategies.size())
          throw InvalidArgument(part_name(k) + ": scenario " + std::to_string(index) + " has " +
                                std::to_string(results.size()) + " results for " + std::to_string(o.strategies.size()) +
                                " strategies");
        res.outcomes.push_back(outcomes_of_json(results));
        ++expected;
      }
      if (const auto t = p.find("timings"); t != p.end()) {
        res.wall_s += t->value("wall_s", 0.0), res.design_s += t->value("design_s", 0.0);
        res.simulate_s += t->value("simulate_s", 0.0), res.detect_s += t->value("detect_s", 0.0);
        res.threads = std::max(res.threads, t->value("threads", 1));
      }
    } catch (const json::exception& e) {
      throw InvalidArgument(part_name(k) + ": malformed (" + e.what() + ")");
    }
  }
  if (expected != o.scenarios)
    throw InvalidArgument("merge: the parts end at scenario " + std::to_string(expected) + " of " +
                          std::to_string(o.scenarios) + ": scenarios [" + std::to_string(expected) + ", " +
                          std::to_string(o.scenarios) + ") are in no part");
  return res;
}

json fault_study_join_parts(const std::vector<json>& parts) {
  if (parts.empty()) throw InvalidArgument("faults: no part to join");
  json whole = parts.front();
  try {
    for (std::size_t k = 1; k < parts.size(); ++k) {
      const json& p = parts[k];
      const std::string name = "faults: part " + std::to_string(k + 1);
      for (const char* key : {"inputs", "joints", "mjls"})
        if (p.value(key, json()) != whole.value(key, json()))
          throw InvalidArgument(name + "'s " + key + " differ from part 1's");
      const int from = p.at("range").at(0).get<int>(), end = whole.at("range").at(1).get<int>();
      if (from != end)
        throw InvalidArgument(name + " begins at scenario " + std::to_string(from) + ", the parts before it end at " +
                              std::to_string(end));
      for (const json& o : p.at("outcomes")) whole["outcomes"].push_back(o);
      whole["range"][1] = p.at("range").at(1);
      json& t = whole["timings"];
      const json& pt = p.at("timings");
      for (const char* key : {"wall_s", "design_s", "simulate_s", "detect_s"})
        t[key] = t.value(key, 0.0) + pt.value(key, 0.0);
      t["threads"] = std::max(t.value("threads", 1), pt.value("threads", 1));
    }
  } catch (const json::exception& e) {
    throw InvalidArgument(std::string("faults: a malformed part (") + e.what() + ")");
  }
  return whole;
}

FaultStudyResult fault_study_resume_part(const json& p, const FaultStudyOptions& o, const std::string& what) {
  const auto refuse = [&](const std::string& why) { return InvalidArgument(what + ": " + why); };
  for (const char* key : {"inputs", "range", "joints", "outcomes"})
    if (!p.is_object() || !p.contains(key)) throw refuse(std::string("not a part of a fault study (no ") + key + ")");
  const json inputs = fault_study_inputs_json(o);
  for (auto it = inputs.begin(); it != inputs.end(); ++it)
    if (!p.at("inputs").is_object() || p.at("inputs").value(it.key(), json()) != *it)
      throw refuse("its inputs." + it.key() + " differ from this study's");
  const int begin = o.range_begin, end = o.range_end == 0 ? o.scenarios : o.range_end;
  FaultStudyResult res;
  res.options = o;
  try {
    const int from = p.at("range").at(0).get<int>(), to = p.at("range").at(1).get<int>();
    if (from != begin || to < from || to > end)
      throw refuse("its scenarios [" + std::to_string(from) + ", " + std::to_string(to) +
                   ") are not the first of this study's [" + std::to_string(begin) + ", " + std::to_string(end) + ")");
    if (p.at("outcomes").size() != static_cast<std::size_t>(to - from))
      throw refuse("its range and its outcomes do not agree");
    res.joints = p.at("joints").get<std::vector<std::string>>();
    if (res.joints.empty()) throw refuse("no joints");
    int expected = from;
    for (const json& sc : p.at("outcomes")) {
      const int index = sc.at("index").get<int>();
      if (index != expected++) throw refuse("its outcomes are not in the range's order");
      res.scenarios.push_back(draw(index, o.seed, res.joints, o.walk.walk.steps, o.walk.walk.step.ssp));
      if (to_string(res.scenarios.back().fault) != sc.at("fault").get<std::string>())
        throw refuse("scenario " + std::to_string(index) + "'s fault is " + sc.at("fault").get<std::string>() +
                     ", the seed draws " + to_string(res.scenarios.back().fault));
      if (sc.at("results").size() != o.strategies.size())
        throw refuse("scenario " + std::to_string(index) + " has " + std::to_string(sc.at("results").size()) +
                     " results for " + std::to_string(o.strategies.size()) + " strategies");
      res.outcomes.push_back(outcomes_of_json(sc.at("results")));
    }
    if (const auto t = p.find("timings"); t != p.end() && t->is_object()) {
      res.wall_s = t->value("wall_s", 0.0), res.design_s = t->value("design_s", 0.0);
      res.simulate_s = t->value("simulate_s", 0.0), res.detect_s = t->value("detect_s", 0.0);
    }
  } catch (const json::exception& e) {
    throw refuse(std::string("malformed (") + e.what() + ")");
  }
  return res;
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
