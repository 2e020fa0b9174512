// Differential evolution on test functions: it finds the minimum of a bowl and of a constrained
// one, spends exactly its budget, scores a whole generation per batch, converges by tolerance,
// stops on request and refuses bad input.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "runtime/common/error.h"
#include "runtime/tune/differential_evolution.h"

using namespace bipedlqr;
using namespace bipedlqr::tune;

namespace {

using Points = std::vector<std::vector<double>>;

// Records every batch and its points, scores them with f.
struct Recorder {
  std::vector<Points> batches;
  std::function<PointScore(const std::vector<double>&)> f;
  PointScore best{0, 0, false};
  bool any = false;
  ScoreBatch scorer() {
    return [this](const Points& points) {
      batches.push_back(points);
      std::vector<PointScore> out;
      for (const std::vector<double>& x : points) {
        out.push_back(f(x));
        if (!any || better_by_feasibility(out.back(), best)) best = out.back(), any = true;
      }
      return out;
    };
  }
  long scored() const {
    long n = 0;
    for (const Points& b : batches) n += static_cast<long>(b.size());
    return n;
  }
};

PointScore sphere(const std::vector<double>& x) {
  double s = 0;
  for (double v : x) s += (v - 1) * (v - 1);  // the minimum at (1, …, 1), off the box's centre
  return {s, 0, true};
}

}  // namespace

TEST_CASE("differential evolution: Deb's rules order feasible, then objective or violation") {
  const PointScore feasible_high{10, 0, true}, feasible_low{1, 0, true};
  const PointScore slightly{0.5, 0.1, false}, badly{0.1, 2, false}, slightly_higher{0.9, 0.1, false};
  CHECK(better_by_feasibility(feasible_low, feasible_high));
  CHECK(better_by_feasibility(feasible_high, slightly));           // feasible beats any infeasible
  CHECK(better_by_feasibility(slightly, badly));                   // less violation first
  CHECK(better_by_feasibility(slightly, slightly_higher));         // same violation: the objective
  CHECK_FALSE(better_by_feasibility(feasible_low, feasible_low));  // a tie is not better
}

TEST_CASE("differential evolution: the minimum of a bowl, every point in the box, whole generations per batch") {
  const std::vector<double> lower(3, -5), upper(3, 5), first(3, -4);
  Recorder rec;
  rec.f = sphere;
  DifferentialEvolutionOptions o;
  o.population = 15, o.max_evals = 3000, o.seed = 7;
  const DifferentialEvolutionEnd end = differential_evolution(lower, upper, first, std::nullopt, o, rec.scorer());
  CHECK(end == DifferentialEvolutionEnd::budget);
  CHECK(rec.scored() == 3000);
  CHECK(rec.best.objective < 1e-8);
  REQUIRE(rec.batches.size() == 200);
  CHECK(rec.batches[0][0] == first);  // member 0 is the given point
  for (const Points& b : rec.batches) {
    CHECK(b.size() == 15);
    for (const std::vector<double>& x : b)
      for (std::size_t j = 0; j < x.size(); ++j) CHECK((x[j] >= lower[j] && x[j] <= upper[j]));
  }
  // The same seed gives the same points; another seed other ones.
  Recorder again, other;
  again.f = other.f = sphere;
  differential_evolution(lower, upper, first, std::nullopt, o, again.scorer());
  CHECK(again.batches == rec.batches);
  o.seed = 8;
  differential_evolution(lower, upper, first, std::nullopt, o, other.scorer());
  CHECK(other.batches != rec.batches);
}

TEST_CASE("differential evolution: a given first score counts, the budget is spent to the evaluation") {
  Recorder rec;
  rec.f = sphere;
  DifferentialEvolutionOptions o;
  o.population = 10, o.max_evals = 37;
  const std::vector<double> lower{-1, -1}, upper{2, 2}, first{0, 0};
  const DifferentialEvolutionEnd end = differential_evolution(lower, upper, first, sphere(first), o, rec.scorer());
  CHECK(end == DifferentialEvolutionEnd::budget);
  REQUIRE(rec.batches.size() == 4);
  CHECK(rec.batches[0].size() == 9);  // members 1…9: member 0 was scored
  CHECK(rec.batches[1].size() == 10);
  CHECK(rec.batches[2].size() == 10);
  CHECK(rec.batches[3].size() == 7);  // 1 + 9 + 10 + 10 + 7 = 37
  // The default population shrinks to a small budget (10 × 2 = 20 members for a budget of 7), not
  // below 4: then the budget scores part of the first generation and ends there.
  Recorder small, smaller;
  small.f = smaller.f = sphere;
  o.population = 0, o.max_evals = 7;
  CHECK(differential_evolution_population(o, 2) == 7);
  CHECK(differential_evolution(lower, upper, first, std::nullopt, o, small.scorer()) ==
        DifferentialEvolutionEnd::budget);
  CHECK(small.scored() == 7);
  REQUIRE(small.batches.size() == 1);
  o.max_evals = 2;
  CHECK(differential_evolution_population(o, 2) == 4);
  CHECK(differential_evolution(lower, upper, first, std::nullopt, o, smaller.scorer()) ==
        DifferentialEvolutionEnd::budget);
  CHECK(smaller.scored() == 2);
}

TEST_CASE("differential evolution: a constraint by feasibility, from an infeasible start") {
  // min x² + y² subject to x + y ≥ 1: the minimum is 1/2 at (1/2, 1/2).
  Recorder rec;
  rec.f = [](const std::vector<double>& x) {
    const double v = std::max(0.0, 1 - x[0] - x[1]);
    return PointScore{x[0] * x[0] + x[1] * x[1], v, v == 0};
  };
  DifferentialEvolutionOptions o;
  o.population = 20, o.max_evals = 4000, o.seed = 3;
  differential_evolution({-3, -3}, {3, 3}, {-2, -2}, std::nullopt, o, rec.scorer());
  CHECK(rec.best.feasible);
  CHECK(rec.best.objective == doctest::Approx(0.5).epsilon(1e-5));
}

TEST_CASE("differential evolution: converged by the objectives or the population, before the budget") {
  DifferentialEvolutionOptions o;
  o.population = 20, o.max_evals = 100000, o.seed = 2;
  o.xtol_rel = 1e-6;
  Recorder x;
  x.f = sphere;
  CHECK(differential_evolution({-5, -5}, {5, 5}, {0, 0}, std::nullopt, o, x.scorer()) ==
        DifferentialEvolutionEnd::xtol);
  CHECK(x.scored() < 100000);
  CHECK(x.best.objective < 1e-10);
  o.xtol_rel = 0, o.ftol_rel = 1e-3;
  Recorder f;
  f.f = [](const std::vector<double>& p) { return PointScore{1 + sphere(p).objective, 0, true}; };
  CHECK(differential_evolution({-5, -5}, {5, 5}, {0, 0}, std::nullopt, o, f.scorer()) ==
        DifferentialEvolutionEnd::ftol);
  CHECK(f.best.objective < 1.001);
}

TEST_CASE("differential evolution: stopped by should_stop or by a short batch, keeping what was scored") {
  DifferentialEvolutionOptions o;
  o.population = 6, o.max_evals = 600;
  Recorder rec;
  rec.f = sphere;
  int asked = 0;
  CHECK(differential_evolution({-1, -1}, {2, 2}, {0, 0}, std::nullopt, o, rec.scorer(), [&] { return ++asked > 3; }) ==
        DifferentialEvolutionEnd::stopped);
  CHECK(rec.batches.size() == 3);
  // A batch that returns the scores of a prefix only (a Ctrl-C during the generation).
  int batches = 0;
  const ScoreBatch short_second = [&](const Points& points) {
    std::vector<PointScore> out;
    for (const std::vector<double>& x : points) out.push_back(sphere(x));
    if (++batches == 2) out.resize(2);
    return out;
  };
  CHECK(differential_evolution({-1, -1}, {2, 2}, {0, 0}, std::nullopt, o, short_second) ==
        DifferentialEvolutionEnd::stopped);
  CHECK(batches == 2);
}

TEST_CASE("differential evolution: bad bounds, a first point outside them or options out of range are refused") {
  const ScoreBatch none = [](const Points& p) { return std::vector<PointScore>(p.size()); };
  const DifferentialEvolutionOptions ok;
  const auto refuses = [&](const std::vector<double>& lo, const std::vector<double>& hi, const std::vector<double>& x,
                           const DifferentialEvolutionOptions& o, const std::string& part) {
    CAPTURE(part);
    try {
      differential_evolution(lo, hi, x, std::nullopt, o, none);
      FAIL("accepted");
    } catch (const InvalidArgument& e) {
      CHECK(std::string(e.what()).find(part) != std::string::npos);
    }
  };
  refuses({}, {}, {}, ok, "empty");
  refuses({0, 0}, {1}, {0, 0}, ok, "different sizes");
  refuses({1}, {0}, {0.5}, ok, "lower < upper");
  refuses({0}, {INFINITY}, {0.5}, ok, "finite");
  refuses({0}, {1}, {2}, ok, "outside the bounds");
  refuses({0}, {1}, {0.5, 0.5}, ok, "coordinates");
  DifferentialEvolutionOptions o = ok;
  o.population = 3;
  refuses({0}, {1}, {0.5}, o, "at least 4");
  o = ok, o.population = 2000, o.max_evals = 1000;
  refuses({0}, {1}, {0.5}, o, "larger than the evaluation budget");
  o = ok, o.population = kMaxPopulation + 1, o.max_evals = 1L << 40;
  refuses({0}, {1}, {0.5}, o, "at most 100000");
  o = ok, o.mutation = 0;
  refuses({0}, {1}, {0.5}, o, "mutation factor");
  o = ok, o.crossover = 1.5;
  refuses({0}, {1}, {0.5}, o, "crossover");
  o = ok, o.max_evals = 0;
  refuses({0}, {1}, {0.5}, o, "budget");
  CHECK(differential_evolution_population(ok, 3) == 30);
  CHECK(differential_evolution_population(ok, 0) == 5);
}
