// The tuner's DE (TuneOptions::algorithm "DE"): a start is its start point and then whole
// generations, each handed to one BatchEvaluator call; the result does not depend on how (threads,
// order) a generation is evaluated; stops, budgets and bad options as for NLopt's algorithms.
#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <string>
#include <vector>

#include "runtime/common/error.h"
#include "runtime/tune/start_result_json.h"
#include "runtime/tune/tuner.h"
#include "tests/tune/tune_fixtures.h"

using namespace bipedlqr;
using namespace bipedlqr::tune;
using namespace bipedlqr::tune_test;

namespace {

TuneOptions de_options(int threads) {
  TuneOptions to;
  to.algorithm = "DE";
  to.population = 6;
  to.max_evals = 30;
  to.starts = 2;
  to.threads = threads;
  to.seed = 11;
  return to;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("tune DE: the start point, then whole generations; the same result on 1 and 2 threads") {
  const std::vector<Scenario> scenarios = default_scenarios();
  const WeightSpace space = shared_q_space();
  const TuneResult one = tune_weights(scenarios, space, ObjectiveOptions{}, de_options(1));
  const TuneResult two = tune_weights(scenarios, space, ObjectiveOptions{}, de_options(2));
  CHECK(result_bytes(one) == result_bytes(two));
  CHECK(contains(one.algorithm, "DE/rand/1/bin (population 6"));
  REQUIRE(one.starts.size() == 2);
  for (const StartOutcome& s : one.starts) {
    CHECK(s.evaluations == 30);
    CHECK(s.result == "MAXEVAL_REACHED");
  }
  CHECK(one.history.size() == 60);
  CHECK(one.history.front().x == one.x_start);        // start 0's first entry, not evaluated again
  CHECK(one.history[30].x == one.starts[1].x_start);  // member 0 of start 1 is its start point
  CHECK(one.objective_best < one.objective_start);
  CHECK(one.best.objective == one.objective_best);
  // Another seed searches elsewhere.
  TuneOptions other = de_options(1);
  other.seed = 12;
  CHECK(result_bytes(tune_weights(scenarios, space, ObjectiveOptions{}, other)) != result_bytes(one));
}

TEST_CASE("tune DE: each generation is one batch; evaluated in reverse order elsewhere, the start is the same") {
  const std::vector<Scenario> scenarios = default_scenarios();
  const WeightSpace space = shared_q_space();
  const ObjectiveOptions objective;
  const TuneOptions to = de_options(1);
  const TunePlan plan = plan_tuning(scenarios, space, objective, to);
  std::vector<std::size_t> sizes;
  const BatchEvaluator reversed = [&](const std::vector<std::vector<double>>& points) {
    sizes.push_back(points.size());
    std::vector<Evaluation> out(points.size());
    for (std::size_t k = points.size(); k-- > 0;) out[k] = evaluate(scenarios, space.weights_at(points[k]), objective);
    return out;
  };
  for (int s = 0; s < 2; ++s) {
    CAPTURE(s);
    sizes.clear();
    const StartResult mine = run_tuning_start(plan, s, reversed);
    CHECK(start_result_json(mine).dump() == start_result_json(run_tuning_start(plan, s)).dump());
    // Start 0's first generation lacks its start point (already evaluated); 30 evaluations in all.
    const std::vector<std::size_t> expected =
        s == 0 ? std::vector<std::size_t>{5, 6, 6, 6, 6} : std::vector<std::size_t>{6, 6, 6, 6, 6};
    CHECK(sizes == expected);
  }
  // An evaluator that returns more evaluations than points is refused.
  const BatchEvaluator too_many = [&](const std::vector<std::vector<double>>& points) {
    return std::vector<Evaluation>(points.size() + 1, plan.start);
  };
  CHECK_THROWS_AS(run_tuning_start(plan, 1, too_many), InvalidArgument);
}

TEST_CASE("tune DE: evaluate_batch gives the same evaluations to the bit on any number of threads") {
  const std::vector<Scenario> scenarios = default_scenarios();
  const WeightSpace space = shared_q_space();
  const TuneOptions to = de_options(1);
  const ObjectiveOptions objective;  // the plan points at it
  const TunePlan plan = plan_tuning(scenarios, space, objective, to);
  const std::vector<std::vector<double>> points = {space.start(), {-8, 1, -1}, {-6, -2, 2}, {-9, 0.5, 0.5}};
  const auto text = [&](int threads) {
    std::string t;
    for (const Evaluation& e : evaluate_batch(plan, points, threads)) t += evaluation_json(e).dump();
    return t;
  };
  CHECK(text(1) == text(3));
  CHECK(evaluation_json(evaluate_batch(plan, points, 2)[0]).dump() == evaluation_json(plan.start).dump());
}

TEST_CASE("tune DE: a stop request ends it between generations with the best point so far") {
  const std::vector<Scenario> scenarios = default_scenarios();
  const WeightSpace space = shared_q_space();
  std::atomic<bool> stop{false};
  TuneOptions to = de_options(1);
  to.starts = 1;
  to.stop = &stop;
  to.progress = [&stop](const Progress& p) {
    if (p.evaluations >= 8) stop = true;
  };
  const TuneResult r = tune_weights(scenarios, space, ObjectiveOptions{}, to);
  CHECK(r.stopped);
  CHECK(r.result == "FORCED_STOP");
  CHECK(r.evaluations == 12);  // the generation under way is finished: 6 + 6
  CHECK(r.objective_best <= r.objective_start);
}

TEST_CASE("tune DE: a population below 4, or F and CR out of range, are refused; DE is among the names") {
  const std::vector<Scenario> scenarios = default_scenarios();
  const WeightSpace space = shared_q_space();
  const auto refused = [&](const TuneOptions& to, const std::string& part) {
    CAPTURE(part);
    try {
      plan_tuning(scenarios, space, ObjectiveOptions{}, to);
      FAIL("accepted");
    } catch (const InvalidArgument& e) {
      CHECK(contains(e.what(), part));
    }
  };
  TuneOptions to = de_options(1);
  to.population = 3;
  refused(to, "at least 4");
  to = de_options(1), to.mutation = 2.5;
  refused(to, "mutation factor");
  to = de_options(1), to.crossover = -0.1;
  refused(to, "crossover");
  to = de_options(1), to.algorithm = "DEE";
  refused(to, "bipedlqr's DE");
  // NLopt's algorithms ignore the DE options.
  to = de_options(1), to.algorithm = "LN_BOBYQA", to.population = 3;
  CHECK_NOTHROW(plan_tuning(scenarios, space, ObjectiveOptions{}, to));
}
