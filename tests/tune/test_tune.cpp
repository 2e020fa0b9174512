// The tuner: it improves on the thesis' weights, keeps torque limits, is reproducible by seed,
// stops on request, and refuses bad input with a message.
#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <string>

#include "runtime/common/error.h"
#include "runtime/preset/thesis.h"
#include "runtime/tune/tune_report.h"
#include "runtime/tune/tuner.h"
#include "tests/gait/svg_render_check.h"

using namespace bipedlqr;
using namespace bipedlqr::tune;

namespace {

std::vector<std::string> right_ssp_joints() {
  const Variant& v = find_variant(find_model("leines2010"), "right_ssp");
  return {v.coordinate_names, v.coordinate_names + v.num_q};
}

std::vector<Scenario> default_scenarios() {
  Scenario s;
  s.label = "right_ssp 0.9 s";
  s.spec = thesis::experiment();  // leines2010, right SSP, t_f = 0.9 s, Δ = 0.1 s, thesis torque
  return {s};
}

// The library has no default γ: the tests start from the thesis' (log₁₀ 10⁻⁷ = −7), the rest at
// the search space's defaults.
WeightSpaceOptions from_thesis() {
  WeightSpaceOptions o;
  o.gamma_start = std::log10(thesis::kGamma);
  return o;
}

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
