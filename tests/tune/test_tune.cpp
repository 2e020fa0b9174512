// The tuner: it improves on the thesis' weights, keeps torque limits, is reproducible by seed,
// stops on request, and refuses bad input with a message.
#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <string>

#include "runtime/common/error.h"
#include "runtime/preset/thesis.h"
#include "runtime/tune/start_result_json.h"
#include "runtime/tune/tune_report.h"
#include "runtime/tune/tuner.h"
#include "tests/gait/svg_render_check.h"
#include "tests/tune/tune_fixtures.h"

using namespace bipedlqr;
using namespace bipedlqr::tune;
using namespace bipedlqr::tune_test;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

double peak_torque(const Evaluation& e, const std::string& joint) {
  double peak = 0;
  for (const ScenarioOutcome& s : e.scenarios) peak = std::max(peak, s.peak_torque.at(joint));
  return peak;
}

}  // namespace

TEST_CASE("WeightSpace: log10 parameters by name, groups, bounds and start") {
  const std::vector<std::string> joints = right_ssp_joints();
  WeightSpaceOptions o = from_thesis();
  o.r = true;
  WeightSpace space(joints, joints, o);
  REQUIRE(space.size() == 1 + 2 * joints.size() + joints.size());
  CHECK(space.parameters()[0].name == "gamma");
  CHECK(space.start()[0] == -7);
  std::vector<double> x = space.start();
  x[0] = -5;
  x[1] = 1;  // q:<first joint>
  const Weights w = space.weights_at(x);
  CHECK(w.gamma == doctest::Approx(1e-5));
  CHECK(w.q_by_state.at("q:" + joints[0]) == doctest::Approx(10));
  CHECK(w.q_by_state.at("qd:" + joints[0]) == doctest::Approx(1));
  CHECK(w.r_by_input.at(joints[1]) == doctest::Approx(1));

  space.set_bounds("qd", -1, 1);  // a whole group
  for (const WeightParameter& p : space.parameters())
    if (p.name.rfind("qd:", 0) == 0) CHECK(p.upper == 1);
  CHECK_THROWS_WITH_AS(space.set_bounds("gamma", -3, -9), doctest::Contains("not below upper bound"), InvalidArgument);
  CHECK_THROWS_WITH_AS(space.set_start("gamma", 3), doctest::Contains("outside"), InvalidArgument);
  CHECK_THROWS_WITH_AS(space.set_start("q:no_such_joint", 0), doctest::Contains("names no tuned parameter"),
                       InvalidArgument);

  WeightSpaceOptions shared = from_thesis();
  shared.q = QGrouping::shared;
  WeightSpace s2(joints, joints, shared);
  REQUIRE(s2.size() == 3);
  const Weights w2 = s2.weights_at({-7, 1, 0});
  for (const std::string& j : joints) CHECK(w2.q_by_state.at("q:" + j) == doctest::Approx(10));

  WeightSpaceOptions nothing = from_thesis();
  nothing.gamma = false, nothing.q = QGrouping::none;
  CHECK_THROWS_WITH_AS(WeightSpace(joints, joints, nothing), doctest::Contains("nothing to tune"), InvalidArgument);
  WeightSpaceOptions bad = from_thesis();
  bad.gamma_lower = 1;  // above the upper bound 0
  CHECK_THROWS_WITH_AS(WeightSpace(joints, joints, bad), doctest::Contains("gamma"), InvalidArgument);
}

TEST_CASE("WeightSpace and Weights have no default γ: a space without gamma_start, weights without γ, are refused") {
  const std::vector<std::string> joints = right_ssp_joints();
  for (bool tuned : {true, false}) {
    CAPTURE(tuned);
    WeightSpaceOptions o;  // gamma_start not given
    o.gamma = tuned;
    CHECK_THROWS_WITH_AS(WeightSpace(joints, joints, o), doctest::Contains("tune: gamma_start, the log10 gamma"),
                         InvalidArgument);
  }
  const WeightSpace space(joints, joints, from_thesis());
  CHECK(space.start()[0] == -7);  // log10 of the thesis' 1e-7, exactly
  CHECK(space.weights_at(space.start()).gamma == thesis::kGamma);
  CHECK_THROWS_WITH_AS(evaluate(default_scenarios(), Weights{}, ObjectiveOptions{}),
                       doctest::Contains("gamma must be positive (got 0)"), InvalidArgument);
}

TEST_CASE("WeightSpace: log10 bounds stay within ±kMaxLog10Weight, where every evaluation scores") {
  // Regression: gamma=-1e308:1e308 was accepted, and the first evaluation at 10^308 = inf aborted the run.
  const std::vector<std::string> joints = right_ssp_joints();
  WeightSpaceOptions o = from_thesis();
  o.r = true;
  WeightSpace space(joints, joints, o);
  CHECK_THROWS_WITH_AS(space.set_bounds("gamma", -1e308, 1e308),
                       doctest::Contains("parameter gamma: bounds [-1e+308, 1e+308] leave the log10 range [-20, 20]"),
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(space.set_bounds("q", -3, 21), doctest::Contains("parameter q:"), InvalidArgument);
  CHECK_THROWS_AS(space.set_bounds("r", -20.5, 0), InvalidArgument);
  WeightSpaceOptions fixed = from_thesis();
  fixed.gamma = false, fixed.gamma_start = -400;
  CHECK_THROWS_WITH_AS(WeightSpace(joints, joints, fixed), doctest::Contains("fixed log10 gamma"), InvalidArgument);
  // The range's corners: each evaluation designs or scores the failure penalty, none throws.
  space.set_bounds("gamma", -kMaxLog10Weight, kMaxLog10Weight);
  space.set_bounds("q", -kMaxLog10Weight, kMaxLog10Weight);
  space.set_bounds("qd", -kMaxLog10Weight, kMaxLog10Weight);
  space.set_bounds("r", -kMaxLog10Weight, kMaxLog10Weight);
  const std::vector<Scenario> scenarios = default_scenarios();
  for (double g : {-kMaxLog10Weight, kMaxLog10Weight})
    for (double q : {-kMaxLog10Weight, kMaxLog10Weight})
      for (double r : {-kMaxLog10Weight, kMaxLog10Weight}) {
        CAPTURE(g);
        CAPTURE(q);
        CAPTURE(r);
        std::vector<double> x(space.size(), q);
        for (std::size_t i = 0; i < space.size(); ++i)
          if (space.parameters()[i].kind == WeightKind::gamma)
            x[i] = g;
          else if (space.parameters()[i].kind == WeightKind::r)
            x[i] = r;
        double objective = NAN;
        auto score = [&] { objective = evaluate(scenarios, space.weights_at(x), ObjectiveOptions{}).objective; };
        CHECK_NOTHROW(score());
        CHECK(std::isfinite(objective));
      }
}

TEST_CASE("objective: the thesis' weights score PI_position + w·PI_velocity, a fall scores by how early") {
  const std::vector<Scenario> scenarios = default_scenarios();
  ObjectiveOptions o;
  o.velocity_weight = 0.5;
  Weights thesis_weights;  // Q = I, R = γI
  thesis_weights.gamma = thesis::kGamma;
  const Evaluation e = evaluate(scenarios, thesis_weights, o);
  REQUIRE(e.scenarios.size() == 1);
  const ScenarioOutcome& s = e.scenarios[0];
  CHECK(s.status == "completed");
  CHECK(e.objective == doctest::Approx(s.pi_position + 0.5 * s.pi_velocity).epsilon(1e-15));
  CHECK(s.K.rows() == 5);
  CHECK(s.K.cols() == 10);
  CHECK(s.r_diag[0] == doctest::Approx(1e-7));

  // Larger γ falls, and the larger the earlier: the penalty must rank them.
  Weights soft, softer;
  soft.gamma = 1e-4, softer.gamma = 1e-1;
  const Evaluation f1 = evaluate(scenarios, soft, o), f2 = evaluate(scenarios, softer, o);
  REQUIRE(f1.scenarios[0].status == "failed");
  REQUIRE(f2.scenarios[0].status == "failed");
  CHECK(f1.scenarios[0].failed_at > f2.scenarios[0].failed_at);
  CHECK(f1.objective == doctest::Approx(o.failure_penalty * (2 - f1.scenarios[0].failed_at / 0.9)));
  CHECK(f2.objective > f1.objective);
  CHECK(f1.objective > e.objective);
}

TEST_CASE("tune: BOBYQA from the thesis' start improves the objective, and the best re-evaluates to itself") {
  const std::vector<Scenario> scenarios = default_scenarios();
  WeightSpaceOptions wo = from_thesis();
  wo.q = QGrouping::shared;  // γ, one position and one velocity weight
  const WeightSpace space(right_ssp_joints(), right_ssp_joints(), wo);
  TuneOptions to;
  to.algorithm = "LN_BOBYQA";
  to.max_evals = 30;
  const TuneResult r = tune_weights(scenarios, space, ObjectiveOptions{}, to);
  CHECK(r.x_start[0] == -7);
  CHECK(r.objective_best < r.objective_start);
  CHECK(r.algorithm == "LN_BOBYQA");
  CHECK(r.history.size() <= 30);
  // The start point is evaluated once: start 0's first entry, not again when BOBYQA begins there.
  CHECK(r.evaluations == static_cast<long>(r.history.size()));
  REQUIRE(!r.history.empty());
  CHECK(r.history[0].x == r.x_start);
  CHECK(r.history[0].objective == r.objective_start);
  for (size_t i = 1; i < r.history.size(); ++i) CHECK(r.history[i].x != r.x_start);
  // The reported best is the history's best, and a fresh evaluation of its weights gives it again.
  double best = r.objective_start;
  for (const HistoryEntry& h : r.history) best = std::min(best, h.objective);
  CHECK(r.objective_best == best);
  const Evaluation again = evaluate(scenarios, space.weights_at(r.x_best), ObjectiveOptions{});
  CHECK(again.objective == r.objective_best);
  CHECK(r.best.scenarios[0].status == "completed");
  CHECK(!r.result.empty());
  CHECK(!r.message.empty());
}

TEST_CASE("model torque limits: the link table's, by joint, and none for a table without them") {
  const std::map<std::string, double> walker = model_torque_limits(find_model("five-link-walker"));
  CHECK(walker.size() == 6);
  CHECK(walker.at("right_knee") == 150.0);
  CHECK(walker.at("left_ankle") == 200.0);
  CHECK(model_torque_limits(find_model("leines2010")).empty());
}

TEST_CASE("tune: a torque limit below the start's peak is kept by the constrained result") {
  const std::vector<Scenario> scenarios = default_scenarios();
  const std::vector<std::string> joints = right_ssp_joints();
  ObjectiveOptions oo;
  for (const std::string& j : joints) oo.torque_limits[j] = 300;
  WeightSpaceOptions wo = from_thesis();
  wo.q = QGrouping::none;  // γ alone
  const WeightSpace space(joints, joints, wo);
  const Evaluation start = evaluate(scenarios, space.weights_at(space.start()), oo);
  REQUIRE(peak_torque(start, "right_ankle") > 300);  // the thesis' γ = 1e-7 needs more
  REQUIRE(start.max_violation() > 0);

  for (const char* algorithm : {"LN_COBYLA", "LN_BOBYQA"}) {
    CAPTURE(algorithm);
    TuneOptions to;
    to.algorithm = algorithm;
    to.max_evals = 40;
    const TuneResult r = tune_weights(scenarios, space, oo, to);
    CHECK(r.algorithm == (std::string(algorithm) == "LN_COBYLA" ? "LN_COBYLA" : "AUGLAG(LN_BOBYQA)"));
    // Re-simulated: the reported feasibility is what the weights do.
    const Evaluation check = evaluate(scenarios, space.weights_at(r.x_best), oo);
    bool within = true;
    for (const std::string& j : joints) within &= peak_torque(check, j) <= 300 * (1 + to.constraint_tolerance);
    CHECK(r.feasible == within);
    if (std::string(algorithm) == "LN_COBYLA") {
      CHECK(r.feasible);  // COBYLA takes the constraint itself and finds γ ≈ 7e-6 in a dozen steps
      CHECK(check.scenarios[0].status == "completed");
    }
  }
}

TEST_CASE("tune: the same seed gives the same history, also with starts on threads") {
  const std::vector<Scenario> scenarios = default_scenarios();
  WeightSpaceOptions wo = from_thesis();
  wo.q = QGrouping::shared;
  const WeightSpace space(right_ssp_joints(), right_ssp_joints(), wo);
  TuneOptions to;
  to.algorithm = "GN_CRS2_LM";  // randomized
  to.max_evals = 15;
  to.starts = 2;
  to.threads = 2;
  to.seed = 42;
  const TuneResult ra = tune_weights(scenarios, space, ObjectiveOptions{}, to);
  const std::string a = history_csv(ra);
  const std::string b = history_csv(tune_weights(scenarios, space, ObjectiveOptions{}, to));
  CHECK(a == b);
  // Every evaluation is counted once: in its start, in the total and in the history (start 0's
  // first entry is the start point, evaluated before the optimizers run); each start keeps its budget.
  REQUIRE(ra.starts.size() == 2);
  CHECK(ra.starts[0].evaluations + ra.starts[1].evaluations == ra.evaluations);
  CHECK(ra.evaluations == static_cast<long>(ra.history.size()));
  for (const StartOutcome& st : ra.starts) CHECK(st.evaluations <= to.max_evals);
  CHECK(ra.history.front().start == 0);
  CHECK(ra.history.front().x == ra.x_start);
  to.seed = 43;
  const std::string c = history_csv(tune_weights(scenarios, space, ObjectiveOptions{}, to));
  CHECK(a != c);
  CHECK(contains(a, "start,evaluation,log10_gamma,log10_q:*,log10_qd:*,objective,feasible,penalized\n"));
}

TEST_CASE("tune: a stop request ends every start cleanly with the best point so far") {
  const std::vector<Scenario> scenarios = default_scenarios();
  WeightSpaceOptions wo = from_thesis();
  wo.q = QGrouping::none;
  const WeightSpace space(right_ssp_joints(), right_ssp_joints(), wo);
  std::atomic<bool> stop{false};
  TuneOptions to;
  to.max_evals = 200;
  to.xtol_rel = to.ftol_rel = 0;
  to.stop = &stop;
  to.progress = [&stop](const Progress& p) {
    if (p.evaluations >= 6) stop = true;
  };
  const TuneResult r = tune_weights(scenarios, space, ObjectiveOptions{}, to);
  CHECK(r.stopped);
  CHECK(r.result == "FORCED_STOP");
  CHECK(contains(r.message, "stopped on request"));
  CHECK(r.evaluations == 6);     // the start's evaluation counts as the first
  CHECK(r.history.size() == 6);  // and is start 0's first entry
  CHECK(r.objective_best <= r.objective_start);
}

TEST_CASE("tune: unknown or gradient algorithms, bad budgets and an empty scenario list are refused") {
  const std::vector<Scenario> scenarios = default_scenarios();
  const WeightSpace space(right_ssp_joints(), right_ssp_joints(), from_thesis());
  TuneOptions to;
  to.algorithm = "LN_NOSUCH";
  CHECK_THROWS_WITH_AS(tune_weights(scenarios, space, ObjectiveOptions{}, to),
                       doctest::Contains("unknown algorithm 'LN_NOSUCH' (NLopt's names: "), InvalidArgument);
  to.algorithm = "LD_LBFGS";
  CHECK_THROWS_WITH_AS(tune_weights(scenarios, space, ObjectiveOptions{}, to), doctest::Contains("needs gradients"),
                       InvalidArgument);
  to.algorithm = "G_MLSL_LDS";
  to.local_algorithm = "AUGLAG";
  CHECK_THROWS_WITH_AS(tune_weights(scenarios, space, ObjectiveOptions{}, to), doctest::Contains("itself needs one"),
                       InvalidArgument);
  to = TuneOptions{};
  to.max_evals = 0;
  CHECK_THROWS_WITH_AS(tune_weights(scenarios, space, ObjectiveOptions{}, to), doctest::Contains("budget"),
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(tune_weights({}, space, ObjectiveOptions{}, TuneOptions{}),
                       doctest::Contains("scenario list is empty"), InvalidArgument);
  ObjectiveOptions oo;
  oo.torque_limits["no_such_joint"] = 100;
  CHECK_THROWS_WITH_AS(tune_weights(scenarios, space, oo, TuneOptions{}), doctest::Contains("no_such_joint"),
                       InvalidArgument);
  oo = ObjectiveOptions{};
  oo.torque_limits["right_knee"] = -1;
  CHECK_THROWS_WITH_AS(tune_weights(scenarios, space, oo, TuneOptions{}), doctest::Contains("positive"),
                       InvalidArgument);
  std::vector<Scenario> bad = scenarios;
  bad[0].weight = 0;
  CHECK_THROWS_WITH_AS(tune_weights(bad, space, ObjectiveOptions{}, TuneOptions{}), doctest::Contains("weight"),
                       InvalidArgument);
}

TEST_CASE("tune report: JSON keys, CSV rows per evaluation, an SVG") {
  const std::vector<Scenario> scenarios = default_scenarios();
  WeightSpaceOptions wo = from_thesis();
  wo.q = QGrouping::none;
  const WeightSpace space(right_ssp_joints(), right_ssp_joints(), wo);
  TuneOptions to;
  to.max_evals = 8;
  const TuneResult r = tune_weights(scenarios, space, ObjectiveOptions{}, to);
  const nlohmann::json j = result_json(r);
  for (const char* k : {"objective_start", "objective_best", "evaluations", "result", "weights", "K", "scenarios"})
    CHECK_MESSAGE(j.contains(k), k);
  for (const char* k : {"gamma", "q_diag", "r_diag"}) CHECK_MESSAGE(j["weights"].contains(k), k);
  for (const char* k : {"pi_position", "pi_velocity", "peak_torque_nm", "status"})
    CHECK_MESSAGE(j["scenarios"][0].contains(k), k);
  CHECK(j["K"].size() == 5);
  CHECK(j["weights"]["r_diag"][0].get<double>() == doctest::Approx(r.weights_best.gamma));
  const std::string csv = history_csv(r);
  CHECK(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')) == r.history.size() + 1);
  const std::string svg = convergence_svg(r, "test");
  CHECK(contains(svg, "<svg"));
  CHECK(contains(svg, "</svg>"));
  plot::testing::check_renders(svg, "convergence");
}

namespace {

std::size_t count(const std::string& s, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t at = s.find(part); at != std::string::npos; at = s.find(part, at + 1)) ++n;
  return n;
}

// The largest y tick label of the document's panels (right-aligned numbers left of the axes).
double top_y_tick(const std::string& svg) {
  const std::string key = "text-anchor=\"end\" fill=\"#444444\">";
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t at = svg.find(key); at != std::string::npos; at = svg.find(key, at + 1)) {
    const char* text = svg.c_str() + at + key.size();
    char* end = nullptr;
    const double v = std::strtod(text, &end);
    if (end != text && *end == '<') top = std::max(top, v);
  }
  return top;
}

// A made-up history of one start: objectives in the hundreds, two evaluations that fell (scored
// failure_penalty · (2 − t/t_f) with the default 10⁶).
TuneResult made_up_history(bool penalized_flags, bool stopped) {
  TuneResult r;
  r.parameter_names = {"gamma"};
  r.starts.resize(1);
  const std::vector<double> objective = {500, 300, 1.5e6, 250, 1.9e6, 200, 180};
  for (std::size_t i = 0; i < objective.size(); ++i) {
    HistoryEntry h;
    h.evaluation = static_cast<long>(i) + 1;
    h.x = {-7.0 + 0.1 * static_cast<double>(i)};
    h.objective = objective[i];
    h.penalized = penalized_flags && objective[i] >= 1e6;
    r.history.push_back(h);
  }
  r.evaluations = static_cast<long>(r.history.size());
  r.objective_start = objective.front();
  r.stopped = stopped;
  return r;
}

}  // namespace

TEST_CASE("tune: an evaluation whose run falls is flagged penalized, in the history and its CSV") {
  const std::vector<Scenario> scenarios = default_scenarios();
  WeightSpaceOptions wo = from_thesis();
  wo.q = QGrouping::none;
  const WeightSpace space(right_ssp_joints(), right_ssp_joints(), wo);
  Weights falls;
  falls.gamma = 1e-1;  // the right SSP falls at about 0.32 s
  const Evaluation fell = evaluate(scenarios, falls, ObjectiveOptions{});
  REQUIRE(fell.scenarios[0].status == "failed");
  CHECK(fell.scenarios[0].penalized);
  CHECK(fell.penalized());
  Weights thesis_weights;
  thesis_weights.gamma = thesis::kGamma;
  const Evaluation walked = evaluate(scenarios, thesis_weights, ObjectiveOptions{});
  REQUIRE(walked.scenarios[0].status == "completed");
  CHECK_FALSE(walked.penalized());

  WeightSpace from_falling = space;
  from_falling.set_start("gamma", -1);
  TuneOptions to;
  to.max_evals = 3;
  const TuneResult r = tune_weights(scenarios, from_falling, ObjectiveOptions{}, to);
  REQUIRE_FALSE(r.history.empty());
  CHECK(r.history.front().penalized);  // the start point falls
  const std::string csv = history_csv(r);
  const std::string first_row = csv.substr(csv.find('\n') + 1, csv.find('\n', csv.find('\n') + 1) - csv.find('\n') - 1);
  CHECK(first_row.substr(first_row.size() - 2) == ",1");
}

TEST_CASE("convergence plot: penalty evaluations are marked crosses off the scale the other evaluations set") {
  const std::string svg = convergence_svg(made_up_history(true, false), "made-up run");
  CHECK(svg == convergence_svg(made_up_history(true, false), "made-up run"));
  // Two crosses (two strokes each) and the legend's sample, in the penalty color.
  CHECK(count(svg, "stroke=\"#d62728\" fill=\"none\" stroke-width=\"1.60\"") == 3 * 2);
  CHECK(count(svg, ">fell or no CARE solution (penalty)</text>") == 1);
  CHECK(count(svg, ">penalty</text>") == 1);  // the band above the axis
  // The y axes are those of log10 180 … 500 (2.26 … 2.70), not stretched to the penalty's 6.2.
  CHECK(top_y_tick(svg) == doctest::Approx(2.7));
  CHECK(count(svg, "interrupted") == 0);
  plot::testing::check_renders(svg, "convergence_penalty");
  // The same evaluations unflagged are ordinary points that stretch the axis to the penalty.
  const std::string flat = convergence_svg(made_up_history(false, false), "made-up run");
  CHECK(count(flat, "fell or no CARE solution") == 0);
  CHECK(top_y_tick(flat) >= 6.2);
}

TEST_CASE("convergence plot: an interrupted run says so and squares the last evaluation") {
  const std::string svg = convergence_svg(made_up_history(true, true), "made-up run");
  CHECK(count(svg, ">made-up run (interrupted)</text>") == 1);
  CHECK(count(svg, ">interrupted here</text>") == 2);  // one legend entry per panel
  // The squares: at the last evaluation in each panel and in each legend.
  CHECK(count(svg, "stroke=\"#111111\" fill=\"none\" stroke-width=\"1.80\"") == 4);
  plot::testing::check_renders(svg, "convergence_interrupted");
  CHECK(count(convergence_svg(made_up_history(true, false), "made-up run"), "stroke-width=\"1.80\"") == 0);
}

// The starts run apart: plan_tuning, run_tuning_start, assemble_tuning and a start's JSON.
namespace {

TuneOptions three_starts(const std::string& algorithm) {
  TuneOptions to;
  to.algorithm = algorithm;
  to.max_evals = 12;
  to.starts = 3;
  to.threads = 1;
  to.seed = 5;
  to.population = 5;  // DE's: 5 + 5 + 2 evaluations per start (NLopt's algorithms ignore it)
  return to;
}

// Each start on a plan of its own (as another process would make it), the last start first.
std::vector<StartResult> run_apart(const std::vector<Scenario>& scenarios, const WeightSpace& space,
                                   const ObjectiveOptions& objective, const TuneOptions& to) {
  std::vector<StartResult> results(to.starts);
  for (int s = to.starts - 1; s >= 0; --s)
    results[s] = run_tuning_start(plan_tuning(scenarios, space, objective, to), s);
  return results;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST_CASE("tune starts: run apart in reverse order and assembled, they give tune_weights' result to the byte") {
  const std::vector<Scenario> scenarios = default_scenarios();
  const WeightSpace space = shared_q_space();
  const ObjectiveOptions objective;
  for (const std::string algorithm : {"LN_BOBYQA", "GN_CRS2_LM", "DE"}) {
    CAPTURE(algorithm);
    const TuneOptions to = three_starts(algorithm);
    const TuneResult whole = tune_weights(scenarios, space, objective, to);
    REQUIRE(whole.starts.size() == 3);
    for (const StartOutcome& s : whole.starts) CHECK(s.evaluations > 1);
    // The best is the first evaluation of the least objective (every point is feasible here).
    const HistoryEntry* first_least = &whole.history.front();
    for (const HistoryEntry& h : whole.history)
      if (h.objective < first_least->objective) first_least = &h;
    CHECK(whole.x_best == first_least->x);
    CHECK(whole.result == whole.starts[first_least->start].result);

    const TunePlan plan = plan_tuning(scenarios, space, objective, to);
    const TuneResult apart = assemble_tuning(plan, run_apart(scenarios, space, objective, to));
    CHECK(result_bytes(apart) == result_bytes(whole));
    CHECK(apart.evaluations == static_cast<long>(apart.history.size()));
    CHECK(apart.best.objective == apart.objective_best);
  }
}

TEST_CASE("tune starts: each start's JSON reads back to the bit, and the assembled result is the same bytes") {
  const std::vector<Scenario> scenarios = default_scenarios();
  const WeightSpace space = shared_q_space();
  const ObjectiveOptions objective;
  const TuneOptions to = three_starts("LN_BOBYQA");
  const TunePlan plan = plan_tuning(scenarios, space, objective, to);
  const std::vector<StartResult> results = run_apart(scenarios, space, objective, to);
  std::vector<StartResult> read;
  for (const StartResult& r : results) {
    const std::string text = start_result_json(r).dump();
    read.push_back(start_result_from_json(nlohmann::json::parse(text), plan));
    CHECK(start_result_json(read.back()).dump() == text);
    REQUIRE(read.back().best);
    CHECK(read.back().best->scenarios[0].K == r.best->scenarios[0].K);
  }
  CHECK(result_bytes(assemble_tuning(plan, read)) == result_bytes(assemble_tuning(plan, results)));

  // A start stopped before its first evaluation: no best, a NaN objective.
  std::atomic<bool> stop{true};
  TuneOptions stopped = to;
  stopped.stop = &stop;
  const StartResult none = run_tuning_start(plan_tuning(scenarios, space, objective, stopped), 1);
  REQUIRE(none.history.empty());
  CHECK(none.stopped);
  CHECK(none.outcome.result == "FORCED_STOP");
  const nlohmann::json j = start_result_json(none);
  CHECK(j["outcome"]["objective_best"] == "nan");
  CHECK(j["best"].is_null());
  const StartResult none_read = start_result_from_json(nlohmann::json::parse(j.dump()), plan);
  CHECK(std::isnan(none_read.outcome.objective_best));
  CHECK_FALSE(none_read.best);
  CHECK(none_read.stopped);

  // Numbers JSON has no text for, and those at the ends of double's range, keep their bits.
  StartResult odd = results[2];
  const double values[] = {std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::max(),
                           std::numeric_limits<double>::denorm_min(),
                           -0.0,
                           0.1};
  odd.history.resize(1);
  odd.history[0].constraints.assign(std::begin(values), std::end(values));
  odd.best->constraints = odd.history[0].constraints;
  odd.outcome.objective_best = std::numeric_limits<double>::quiet_NaN();
  const nlohmann::json oj = start_result_json(odd);
  CHECK(oj["history"][0]["constraints"][1] == "inf");
  CHECK(oj["history"][0]["constraints"][2] == "-inf");
  // The plan's run has no constraints: read back on one with seven of them.
  TunePlan seven = plan;
  seven.start.constraints.resize(7);
  const StartResult odd_read = start_result_from_json(nlohmann::json::parse(oj.dump()), seven);
  REQUIRE(odd_read.history[0].constraints.size() == 7);
  for (std::size_t i = 0; i < 7; ++i) {
    CAPTURE(i);
    CHECK(same_bits(odd_read.history[0].constraints[i], values[i]));
    CHECK(same_bits(odd_read.best->constraints[i], values[i]));
  }
  CHECK(std::isnan(odd_read.outcome.objective_best));
}

TEST_CASE("tune starts: malformed JSON, or a start of another run, is refused naming the key") {
  const std::vector<Scenario> scenarios = default_scenarios();
  const WeightSpace space = shared_q_space();
  const ObjectiveOptions objective;
  TuneOptions to = three_starts("LN_BOBYQA");
  to.max_evals = 3;
  const TunePlan plan = plan_tuning(scenarios, space, objective, to);
  const nlohmann::json good = start_result_json(run_tuning_start(plan, 1));
  CHECK_NOTHROW(start_result_from_json(good, plan));
  auto refused = [&](const std::function<void(nlohmann::json&)>& spoil) {
    nlohmann::json j = good;
    spoil(j);
    std::string message;
    try {
      start_result_from_json(j, plan);
    } catch (const InvalidArgument& e) {
      message = e.what();
    }
    return message;
  };
  CHECK(refused([](nlohmann::json& j) { j["outcome"].erase("x_best"); }) ==
        "tune: start result: 'outcome.x_best' is missing");
  CHECK(refused([](nlohmann::json& j) { j["history"][1]["objective"] = "fast"; }) ==
        "tune: start result: 'history[1].objective' is not a number (nor \"nan\", \"inf\", \"-inf\")");
  CHECK(refused([](nlohmann::json& j) { j["best"]["scenarios"][0]["K"][2][1] = nullptr; }) ==
        "tune: start result: 'best.scenarios[0].K[2][1]' is not a number (nor \"nan\", \"inf\", \"-inf\")");
  CHECK(refused([](nlohmann::json& j) { j["best"]["scenarios"][0]["K"][3].erase(0); }) ==
        "tune: start result: 'best.scenarios[0].K[3]' has 9 values, not 10");
  CHECK(refused([](nlohmann::json& j) { j["stopped"] = 0; }) == "tune: start result: 'stopped' is not true or false");
  CHECK(refused([](nlohmann::json& j) { j["history"] = nlohmann::json::object(); }) ==
        "tune: start result: 'history' is not a list");
  CHECK(refused([](nlohmann::json& j) { j["history"][0]["x"].erase(0); }) ==
        "tune: start result: 'history[0].x' has 2 values, not 3");
  CHECK(refused([](nlohmann::json& j) { j["start"] = 3; }) ==
        "tune: start result: 'start' is 3, not one of the run's starts 0 to 2");
  CHECK(contains(refused([](nlohmann::json& j) { j["start"] = 2; }),
                 "'outcome.x_start' is not the run's first point of start 2 (a result of another run"));
  CHECK(refused([](nlohmann::json& j) { j = nlohmann::json::array(); }) ==
        "tune: start result: the document is not an object");

  // assemble_tuning takes one result per start, in start order.
  std::vector<StartResult> results;
  for (int s = 0; s < 3; ++s) results.push_back(run_tuning_start(plan, s));
  std::vector<StartResult> two(results.begin(), results.begin() + 2);
  CHECK_THROWS_WITH_AS(assemble_tuning(plan, two), "tune: 2 start results for a run of 3 starts", InvalidArgument);
  std::vector<StartResult> swapped = results;
  std::swap(swapped[1], swapped[2]);
  CHECK_THROWS_WITH_AS(assemble_tuning(plan, swapped),
                       "tune: start result 1 is start 2's (the results go in start order)", InvalidArgument);
  CHECK_THROWS_WITH_AS(run_tuning_start(plan, 3), "tune: start 3 is not one of the plan's 0 to 2", InvalidArgument);
}

TEST_CASE("tune starts: the best is the start point's or the first best in start order, ties to the earlier start") {
  // Made-up starts on a real plan whose start point is infeasible (the thesis' γ needs more than 300 N·m).
  const std::vector<Scenario> scenarios = default_scenarios();
  const WeightSpace space = shared_q_space();
  ObjectiveOptions objective;
  objective.torque_limits["right_ankle"] = 300;
  const TuneOptions to = three_starts("LN_COBYLA");
  const TunePlan plan = plan_tuning(scenarios, space, objective, to);
  REQUIRE(plan.start.max_violation() > 0.01);
  // (objective, constraint) per evaluation; `own` is the start's best (its outcome and Evaluation).
  auto made_up = [&](int start, const std::vector<std::pair<double, double>>& points, std::size_t own) {
    StartResult r;
    r.start = start;
    r.outcome.x_start = plan.x0[start];
    r.outcome.result = "start " + std::to_string(start);
    for (const auto& [f, c] : points) {
      const long k = static_cast<long>(r.history.size()) + 1;
      const std::vector<double> x = {-7.0 + start, static_cast<double>(k), 0};
      r.history.push_back({start, k, x, f, {c}, c <= to.constraint_tolerance, false});
    }
    r.outcome.x_best = r.history[own].x;
    r.best = Evaluation{};
    r.best->objective = r.history[own].objective;
    r.best->constraints = r.history[own].constraints;
    r.best->constraint_names = plan.start.constraint_names;
    return r;
  };
  auto assembled = [&](std::vector<StartResult> results, int start, long evaluation) {
    const TuneResult r = assemble_tuning(plan, std::move(results));
    CHECK(r.result == "start " + std::to_string(start));
    CHECK(r.x_best == std::vector<double>{-7.0 + start, static_cast<double>(evaluation), 0});
    return r;
  };
  // An exact tie between starts 1 and 2: start 1's.
  TuneResult r = assembled(
      {made_up(0, {{200, -1}}, 0), made_up(1, {{300, -1}, {50, -1}}, 1), made_up(2, {{50, -1}, {50, -1}}, 0)}, 1, 2);
  CHECK(r.objective_best == 50);
  CHECK(r.feasible);
  // A feasible point beats every infeasible one, whatever their objectives.
  r = assembled({made_up(0, {{200, 0.5}}, 0), made_up(1, {{10, 1e-3}}, 0), made_up(2, {{60, -1}, {70, -1}}, 0)}, 2, 1);
  CHECK(r.feasible);
  // None feasible: the least violation, then the least objective; the same tie goes to start 1.
  r = assembled({made_up(0, {{100, 2e-3}}, 0), made_up(1, {{500, 1e-3}, {300, 1e-3}}, 1),
                 made_up(2, {{300, 1e-3}, {200, 1.5e-3}}, 0)},
                1, 2);
  CHECK_FALSE(r.feasible);
  CHECK(r.objective_best == 300);
  // Nothing beats the start point (x0[0] = {-7, 0, 0}; start 0's entry only ties it): start 0's, and
  // its evaluation made afresh (start 0's own best is elsewhere), the same as the plan's.
  r = assembled({made_up(0, {{plan.start.objective, plan.start.constraints[0]}}, 0),
                 made_up(1, {{1, plan.start.constraints[0] + 0.01}}, 0), made_up(2, {{1, 2}}, 0)},
                0, 0);
  CHECK(r.objective_best == plan.start.objective);
  REQUIRE(r.best.scenarios.size() == 1);
  CHECK(r.best.scenarios[0].K == plan.start.scenarios[0].K);
}

TEST_CASE("tune starts: two threads give one thread's result to the byte, progress counting every start") {
  const std::vector<Scenario> scenarios = default_scenarios();
  const WeightSpace space = shared_q_space();
  const ObjectiveOptions objective;
  for (const std::string algorithm : {"LN_BOBYQA", "GN_CRS2_LM"}) {
    CAPTURE(algorithm);
    TuneOptions to = three_starts(algorithm);
    const TuneResult one = tune_weights(scenarios, space, objective, to);
    to.threads = 2;
    long calls = 0, last = 0;
    to.progress = [&](const Progress& p) {
      ++calls;
      last = p.evaluations;
      CHECK(p.budget == 3 * to.max_evals);
    };
    const TuneResult two = tune_weights(scenarios, space, objective, to);
    CHECK(result_bytes(two) == result_bytes(one));
    CHECK(last == two.evaluations);
    CHECK(calls == two.evaluations - 1);  // every evaluation but the start point's, made before the starts
  }
}
