#include "cli/tune_args.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "cli/cli_common.h"
#include "cli/experiment.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/experiment/experiment_json.h"
#include "runtime/tune/differential_evolution.h"
#include "runtime/tune/tune_report.h"

namespace bipedlqr::cli {

namespace {

// "variant=right_ssp_free_left_knee,controller=reduced,at=0/0.45,weight=2": the options of
// `simulate` as keys (the same names without the dashes' prefix), plus weight and label.
tune::Scenario parse_scenario(const std::string& text, int index, const std::string& default_model) {
  const std::string where = "--scenario " + std::to_string(index + 1) + " ('" + text + "')";
  ExperimentArgs a;
  a.model = default_model;
  tune::Scenario s;
  std::string label;
  const std::map<std::string, std::string*> keys = {{"model", &a.model},
                                                    {"variant", &a.variant},
                                                    {"gamma", &a.gamma},
                                                    {"ssp", &a.ssp},
                                                    {"gait", &a.gait_file},
                                                    {"step", &a.step},
                                                    {"controller", &a.controller},
                                                    {"reference", &a.reference},
                                                    {"operating-torque", &a.torque},
                                                    {"integrator", &a.integrator},
                                                    {"dt", &a.dt},
                                                    {"on-failure", &a.on_failure},
                                                    {"saturation", &a.torque_limit},
                                                    {"min-hip-height", &a.min_hip_height},
                                                    {"fall-detection", &a.fall_detection},
                                                    {"label", &label}};
  std::string weight;
  for (const std::string& item : split(text, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw InvalidArgument(where + ": '" + item + "' is not key=value");
    const std::string k = item.substr(0, eq), v = item.substr(eq + 1);
    if (v.empty()) throw InvalidArgument(where + ": the key '" + k + "' has no value");
    if (k == "at") {
      std::string list;
      for (const std::string& t : split(v, '/')) list += (list.empty() ? "" : ",") + t;
      a.schedule = list;
    } else if (k == "feedforward") {
      if (v != "true" && v != "false") throw InvalidArgument(where + ": feedforward is true or false");
      a.feedforward = v == "true";
    } else if (k == "fault") {
      a.faults.push_back(v);  // repeatable, like --fault
    } else if (k == "weight") {
      weight = v;
    } else if (keys.count(k)) {
      *keys.at(k) = v;
      // A designed gait's duration and reference are the defaults of ssp and reference.
      if (k == "ssp") a.ssp_given = true;
      if (k == "reference") a.reference_given = true;
    } else {
      std::string known = "at, fault, feedforward, weight";
      for (const auto& entry : keys) known += ", " + entry.first;
      throw InvalidArgument(where + ": unknown key '" + k + "' (keys: " + known + ")");
    }
  }
  try {
    s.spec = make_spec(a);
    if (s.spec.controller_kind != ControllerKind::lqr)
      throw InvalidArgument("controller=" + a.controller +
                            " is not tuned (tune tunes the LQR's weights: controller=full or reduced)");
    if (!weight.empty()) s.weight = parse_number(weight, "weight", kPositive);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(where + ": " + e.what());
  }
  s.label = label.empty() ? (text.empty() ? a.variant : text) : label;
  return s;
}

// The link tables' limits of these joints, then the command line's: "300" (every joint),
// "right_ankle=250,right_knee=200", or both: "300,right_ankle=250".
std::map<std::string, double> parse_torque_limits(const std::string& text, const std::vector<std::string>& joints,
                                                  const std::vector<tune::Scenario>& scenarios) {
  std::map<std::string, double> limits;
  for (const tune::Scenario& s : scenarios)
    for (const auto& [joint, limit] : model_torque_limits(find_model(s.spec.model)))
      if (std::find(joints.begin(), joints.end(), joint) != joints.end()) limits[joint] = limit;
  if (text.empty()) return limits;
  std::map<std::string, double> specific;
  for (const std::string& item : split(text, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) {
      const double l = parse_number(item, "--torque-limit", kPositive);
      for (const std::string& j : joints) limits[j] = l;
      continue;
    }
    const std::string joint = item.substr(0, eq);
    if (std::find(joints.begin(), joints.end(), joint) == joints.end()) {
      std::string known;
      for (const std::string& j : joints) known += (known.empty() ? "" : ", ") + j;
      throw InvalidArgument("--torque-limit: '" + joint + "' is not an actuated joint of the scenarios (" + known +
                            ")");
    }
    specific[joint] = parse_number(item.substr(eq + 1), "--torque-limit " + joint, kPositive);
  }
  for (const auto& [j, l] : specific) limits[j] = l;
  return limits;
}

}  // namespace

nlohmann::json tune_inputs_json(const TuneArgs& a, const TuneProblem& p) {
  const tune::WeightSpace& space = p.space;
  const tune::ObjectiveOptions& oo = p.objective;
  const tune::TuneOptions& to = p.options;
  nlohmann::json bounds = nlohmann::json::object();
  for (const tune::WeightParameter& p : space.parameters())
    bounds[p.name] = {{"lower", p.lower}, {"upper", p.upper}, {"start", p.start}};
  nlohmann::json limits = nlohmann::json::object();
  for (const auto& [joint, limit] : oo.torque_limits) limits[joint] = limit;
  nlohmann::json scenario_list = nlohmann::json::array();
  for (const tune::Scenario& s : p.scenarios)
    scenario_list.push_back({{"label", s.label}, {"weight", s.weight}, {"spec", spec_json(s.spec)}});
  nlohmann::json in = {{"algorithm_requested", a.algorithm},
                       {"algorithm", to.algorithm},
                       {"local_algorithm", to.local_algorithm},
                       {"tune", a.tune},
                       {"q_grouping", a.q_grouping},
                       {"parameters_log10", bounds},
                       {"max_evals", to.max_evals},
                       {"max_time_s", to.max_time},
                       {"ftol_rel", to.ftol_rel},
                       {"xtol_rel", to.xtol_rel},
                       {"seed", to.seed},
                       {"starts", to.starts},
                       {"threads", to.threads},
                       {"velocity_weight", oo.velocity_weight},
                       {"failure_penalty", oo.failure_penalty},
                       {"pi", oo.actuated_only ? "actuated" : "all"},
                       {"torque_limits_nm", limits},
                       {"min_damping", oo.min_damping ? nlohmann::json(*oo.min_damping) : nlohmann::json(nullptr)},
                       {"scenarios", scenario_list}};
  if (tune::evaluates_in_generations(to)) {
    tune::DifferentialEvolutionOptions de;
    de.population = to.population;
    in["population"] = tune::differential_evolution_population(de, space.size());
    in["mutation"] = to.mutation, in["crossover"] = to.crossover;
  }
  return in;
}

nlohmann::json tune_options_json(const TuneArgs& a) {
  return {{"scenario", a.scenarios},
          {"model", a.model},
          {"model_file", a.model_file},
          {"model_lib", a.model_lib},
          {"algorithm", a.algorithm},
          {"local_algorithm", a.local_algorithm},
          {"tune", a.tune},
          {"q_grouping", a.q_grouping},
          {"bounds", a.bounds},
          {"start", a.starts_at},
          {"max_evals", a.max_evals},
          {"max_time", a.max_time},
          {"ftol_rel", a.ftol_rel},
          {"xtol_rel", a.xtol_rel},
          {"torque_limit", a.torque_limit},
          {"min_damping", a.min_damping},
          {"velocity_weight", a.velocity_weight},
          {"failure_penalty", a.failure_penalty},
          {"pi", a.pi},
          {"seed", a.seed},
          {"starts", a.starts},
          {"threads", a.threads},
          {"population", a.population},
          {"mutation", a.mutation},
          {"crossover", a.crossover}};
}

TuneArgs tune_args_of_json(const nlohmann::json& j) {
  TuneArgs a;
  const auto get = [&](const char* key, auto& field) {
    try {
      j.at(key).get_to(field);
    } catch (const nlohmann::json::exception&) {
      throw InvalidArgument(std::string("options.") + key + ": " + (j.contains(key) ? "of the wrong type" : "missing"));
    }
  };
  get("scenario", a.scenarios), get("model", a.model), get("model_file", a.model_file);
  get("model_lib", a.model_lib), get("algorithm", a.algorithm), get("local_algorithm", a.local_algorithm);
  get("tune", a.tune), get("q_grouping", a.q_grouping), get("bounds", a.bounds), get("start", a.starts_at);
  get("max_evals", a.max_evals), get("max_time", a.max_time), get("ftol_rel", a.ftol_rel);
  get("xtol_rel", a.xtol_rel), get("torque_limit", a.torque_limit), get("min_damping", a.min_damping);
  get("velocity_weight", a.velocity_weight), get("failure_penalty", a.failure_penalty), get("pi", a.pi);
  get("seed", a.seed), get("starts", a.starts), get("threads", a.threads);
  // DE's options came later: a shard written before them ran at their defaults.
  for (const auto& [key, field] : {std::pair{"mutation", &a.mutation}, std::pair{"crossover", &a.crossover}})
    if (j.contains(key)) get(key, *field);
  if (j.contains("population")) get("population", a.population);
  return a;
}

void add_tune_options(CLI::App* c, TuneArgs& a) {
  c->add_option("--scenario", a.scenarios,
                "key=value,…: model, variant, ssp, step, controller (full|reduced), at (t1/t2/…), fault "
                "(free:<joint>@<t>), gait (a gait file), reference, operating-torque (default inverse-dynamics), "
                "integrator, dt, on-failure, fall-detection (on|off), min-hip-height, feedforward, saturation (N·m), "
                "weight, label; repeatable (default: the "
                "right SSP of 0.9 s)");
  add_model_options(c, a.model, a.model_file, a.model_lib);
  c->add_option("--algorithm", a.algorithm,
                "NLopt algorithm (LN_BOBYQA, LN_SBPLX, LN_NELDERMEAD, LN_COBYLA, "
                "GN_DIRECT_L, GN_CRS2_LM, GN_ISRES, G_MLSL_LDS, …), or DE (bipedlqr's differential evolution: "
                "each generation evaluated at once, over the threads or the --mpi ranks); auto: LN_BOBYQA, "
                "or LN_COBYLA under constraints")
      ->capture_default_str();
  c->add_option("--local-algorithm", a.local_algorithm, "the local algorithm of G_MLSL_LDS / AUGLAG")
      ->capture_default_str();
  c->add_option("--tune", a.tune, "what to tune, comma-separated: gamma, q, r")->capture_default_str();
  c->add_option("--q-grouping", a.q_grouping, "per-joint (a position and a velocity weight per joint) | shared")
      ->capture_default_str();
  c->add_option("--bounds", a.bounds, "<parameter or group>=<lo>:<hi> in log10, e.g. gamma=-12:-3; repeatable");
  c->add_option("--start", a.starts_at, "<parameter or group>=<log10 value>, e.g. gamma=-7; repeatable");
  add_number_option(c, "--max-evals", a.max_evals, "evaluations per start", {1})->capture_default_str();
  add_number_option(c, "--max-time", a.max_time, "s for the whole run (0: none)", kNonNegative)->capture_default_str();
  add_number_option(c, "--ftol-rel", a.ftol_rel, "relative objective tolerance (0: off)", kNonNegative)
      ->capture_default_str();
  add_number_option(c, "--xtol-rel", a.xtol_rel, "relative parameter tolerance (0: off)", kNonNegative)
      ->capture_default_str();
  c->add_option("--torque-limit", a.torque_limit,
                "constraint peak |u| ≤ limit, N·m: 300, or joint=limit,… (default: the limits the link table gives, "
                "if any; the default model gives none)");
  add_number_option(c, "--min-damping", a.min_damping, "constraint: closed-loop damping ratio ≥ this, 0 … 1 (0: none)",
                    {0, 1});
  add_number_option(c, "--velocity-weight", a.velocity_weight, "objective = PI position + w · PI velocity",
                    kNonNegative)
      ->capture_default_str();
  add_number_option(c, "--failure-penalty", a.failure_penalty, "a fall at t scores penalty · (2 − t/t_f)", kPositive)
      ->capture_default_str();
  c->add_option("--pi", a.pi, "joints of the PI: all | actuated")->capture_default_str();
  add_number_option(c, "--seed", a.seed, "seed of NLopt's random algorithms and of the extra starts", kNonNegative)
      ->capture_default_str();
  add_number_option(c, "--starts", a.starts, "starts (the first at --start, the others random in the bounds)", {1})
      ->capture_default_str();
  add_number_option(c, "--threads", a.threads,
                    "threads for the starts, or for DE's evaluations of a generation (0: one per core)", kNonNegative)
      ->capture_default_str();
  add_number_option(c, "--population", a.population, "DE: the population, ≥ 4 (0: 10 × the parameters, at least 5)",
                    kNonNegative)
      ->capture_default_str();
  add_number_option(c, "--mutation", a.mutation, "DE: the mutation factor F, in (0, 2]", {0, 2, true})
      ->capture_default_str();
  add_number_option(c, "--crossover", a.crossover, "DE: the crossover probability CR, in [0, 1]", {0, 1})
      ->capture_default_str();
}

TuneProblem make_tune_problem(const TuneArgs& a) {
  std::vector<tune::Scenario> scenarios;
  if (a.scenarios.empty()) scenarios.push_back(parse_scenario("", 0, a.model));
  for (std::size_t i = 0; i < a.scenarios.size(); ++i)
    scenarios.push_back(parse_scenario(a.scenarios[i], static_cast<int>(i), a.model));

  // The joints and actuators any scenario has, in order of appearance.
  std::vector<std::string> joints, actuators;
  auto add = [](std::vector<std::string>& list, const std::string& name) {
    if (std::find(list.begin(), list.end(), name) == list.end()) list.push_back(name);
  };
  for (const tune::Scenario& s : scenarios) {
    const Variant& v = find_variant(find_model(s.spec.model), s.spec.phase);
    for (int i = 0; i < v.num_q; ++i) add(joints, v.coordinate_names[i]);
    for (int i = 0; i < v.num_u; ++i) add(actuators, v.input_names[i]);
  }

  tune::WeightSpaceOptions wo;
  wo.gamma_start = std::log10(thesis::kGamma);  // from the thesis' weights (−7 exactly)
  wo.gamma = false, wo.q = tune::QGrouping::none, wo.r = false;
  for (const std::string& g : split(a.tune, ',')) {
    if (g == "gamma")
      wo.gamma = true;
    else if (g == "q")
      wo.q = tune::QGrouping::per_joint;
    else if (g == "r")
      wo.r = true;
    else
      throw InvalidArgument("--tune: '" + g + "' is not gamma, q or r");
  }
  if (wo.q != tune::QGrouping::none) {
    if (a.q_grouping == "shared")
      wo.q = tune::QGrouping::shared;
    else if (a.q_grouping != "per-joint")
      throw InvalidArgument("--q-grouping: '" + a.q_grouping + "' is not per-joint or shared");
  }
  tune::WeightSpace space(joints, actuators, wo);
  // The starts --start gives, by parameter: a parameter given one may take bounds that exclude its
  // old start (--bounds gamma=-20:-13 --start gamma=-15), its start moved inside them first.
  std::map<std::string, double> new_starts;
  for (const std::string& s : a.starts_at) {
    const auto eq = s.find('=');
    if (eq == std::string::npos) throw InvalidArgument("--start: '" + s + "' is not <parameter>=<value>");
    const double start = parse_number(s.substr(eq + 1), "--start " + s);
    try {
      for (std::size_t i : space.parameters_matching(s.substr(0, eq))) new_starts[space.parameters()[i].name] = start;
    } catch (const InvalidArgument& e) {
      throw InvalidArgument("--start " + s + ": " + e.what());
    }
  }
  for (const std::string& b : a.bounds) {
    const auto eq = b.find('='), colon = b.find(':', eq == std::string::npos ? 0 : eq);
    if (eq == std::string::npos || colon == std::string::npos)
      throw InvalidArgument("--bounds: '" + b + "' is not <parameter>=<lo>:<hi>");
    const double lower = parse_number(b.substr(eq + 1, colon - eq - 1), "--bounds " + b);
    const double upper = parse_number(b.substr(colon + 1), "--bounds " + b);
    try {
      for (std::size_t i : space.parameters_matching(b.substr(0, eq))) {
        const tune::WeightParameter p = space.parameters()[i];
        const bool valid = lower < upper && lower >= -tune::kMaxLog10Weight && upper <= tune::kMaxLog10Weight;
        if (!valid || (p.start >= lower && p.start <= upper)) continue;  // set_bounds says what is wrong
        if (!new_starts.count(p.name))
          throw InvalidArgument("parameter " + p.name + ": its start " + format_number(p.start, 6) +
                                " lies outside the bounds: give --start " + p.name + "=<value> with them");
        // Through the union of the old and new bounds, which holds the old start and the new bounds.
        space.set_bounds(p.name, std::min(p.lower, lower), std::max(p.upper, upper));
        space.set_start(p.name, std::clamp(new_starts[p.name], lower, upper));
      }
      space.set_bounds(b.substr(0, eq), lower, upper);
    } catch (const InvalidArgument& e) {
      throw InvalidArgument("--bounds " + b + ": " + e.what());
    }
  }
  for (const std::string& s : a.starts_at) {
    const auto eq = s.find('=');
    if (eq == std::string::npos) throw InvalidArgument("--start: '" + s + "' is not <parameter>=<value>");
    const double start = parse_number(s.substr(eq + 1), "--start " + s);
    try {
      space.set_start(s.substr(0, eq), start);
    } catch (const InvalidArgument& e) {
      throw InvalidArgument("--start " + s + ": " + e.what());
    }
  }

  tune::ObjectiveOptions oo;
  oo.velocity_weight = a.velocity_weight;
  oo.failure_penalty = a.failure_penalty;
  if (a.pi != "all" && a.pi != "actuated") throw InvalidArgument("--pi: '" + a.pi + "' is not all or actuated");
  oo.actuated_only = a.pi == "actuated";
  oo.torque_limits = parse_torque_limits(a.torque_limit, actuators, scenarios);
  if (a.min_damping > 0) oo.min_damping = a.min_damping;

  tune::TuneOptions to;
  const bool constrained = !oo.torque_limits.empty() || oo.min_damping.has_value();
  to.algorithm = a.algorithm == "auto" ? (constrained ? "LN_COBYLA" : "LN_BOBYQA") : a.algorithm;
  to.local_algorithm = a.local_algorithm;
  to.max_evals = a.max_evals, to.max_time = a.max_time;
  to.ftol_rel = a.ftol_rel, to.xtol_rel = a.xtol_rel;
  to.seed = a.seed, to.starts = a.starts, to.threads = a.threads;
  to.population = a.population, to.mutation = a.mutation, to.crossover = a.crossover;
  const TuneArgs defaults;
  const char* stray = a.population != defaults.population ? "--population"
                      : a.mutation != defaults.mutation   ? "--mutation"
                      : a.crossover != defaults.crossover ? "--crossover"
                                                          : nullptr;
  if (stray && !tune::evaluates_in_generations(to))
    throw InvalidArgument(std::string(stray) + ": an option of --algorithm DE (not of " + to.algorithm + ")");
  return {std::move(scenarios), std::move(space), std::move(oo), std::move(to)};
}

nlohmann::json tune_json(const TuneArgs& args, const TuneProblem& p, const tune::TuneResult& result) {
  nlohmann::json doc = tune::result_json(result);
  doc["inputs"] = tune_inputs_json(args, p);
  return doc;
}

}  // namespace bipedlqr::cli
