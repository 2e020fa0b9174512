#include "runtime/tune/differential_evolution.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "runtime/common/error.h"

namespace bipedlqr::tune {

bool better_by_feasibility(const PointScore& a, const PointScore& b) {
  if (a.feasible != b.feasible) return a.feasible;
  if (a.feasible) return a.objective < b.objective;
  return a.violation < b.violation || (a.violation == b.violation && a.objective < b.objective);
}

namespace {

// Numbers from the generator by our own arithmetic: <random>'s distributions are not specified to
// the bit, so they would give other points with another standard library.
class Draws {
 public:
  explicit Draws(std::uint64_t seed) : rng_(seed) {}
  double unit() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }                ///< [0, 1)
  int below(int n) { return static_cast<int>(rng_() % static_cast<std::uint64_t>(n)); }  ///< [0, n)

 private:
  std::mt19937_64 rng_;
};

void check(const std::vector<double>& lower, const std::vector<double>& upper, const DifferentialEvolutionOptions& o) {
  if (lower.empty() || lower.size() != upper.size())
    throw InvalidArgument("differential evolution: the bounds are empty or of different sizes");
  for (std::size_t j = 0; j < lower.size(); ++j)
    if (!std::isfinite(lower[j]) || !std::isfinite(upper[j]) || !(lower[j] < upper[j]))
      throw InvalidArgument("differential evolution: coordinate " + std::to_string(j) +
                            ": the bounds must be finite with lower < upper");
  if (o.max_evals < 1) throw InvalidArgument("differential evolution: the evaluation budget must be positive");
  if (!(o.ftol_rel >= 0) || !(o.xtol_rel >= 0))
    throw InvalidArgument("differential evolution: the tolerances must be non-negative");
}

bool converged(const std::vector<std::vector<double>>& members, const std::vector<PointScore>& scores,
               const std::vector<double>& lower, const std::vector<double>& upper,
               const DifferentialEvolutionOptions& o, DifferentialEvolutionEnd& end) {
  if (o.ftol_rel > 0 && std::all_of(scores.begin(), scores.end(), [](const PointScore& s) { return s.feasible; })) {
    const auto [lo, hi] =
        std::minmax_element(scores.begin(), scores.end(),
                            [](const PointScore& a, const PointScore& b) { return a.objective < b.objective; });
    if (hi->objective - lo->objective <= o.ftol_rel * std::abs(lo->objective)) {
      end = DifferentialEvolutionEnd::ftol;
      return true;
    }
  }
  if (o.xtol_rel > 0) {
    for (std::size_t j = 0; j < lower.size(); ++j) {
      double lo = members[0][j], hi = lo;
      for (const std::vector<double>& x : members) lo = std::min(lo, x[j]), hi = std::max(hi, x[j]);
      if (hi - lo > o.xtol_rel * (upper[j] - lower[j])) return false;
    }
    end = DifferentialEvolutionEnd::xtol;
    return true;
  }
  return false;
}

}  // namespace

int differential_evolution_population(const DifferentialEvolutionOptions& options, std::size_t dimension) {
  if (options.population != 0 && options.population < 4)
    throw InvalidArgument(
        "differential evolution: the population must be at least 4 (rand/1 needs three others), "
        "or 0 for the default; it is " +
        std::to_string(options.population));
  if (!(options.mutation > 0 && options.mutation <= 2))
    throw InvalidArgument("differential evolution: the mutation factor F must be in (0, 2]");
  if (!(options.crossover >= 0 && options.crossover <= 1))
    throw InvalidArgument("differential evolution: the crossover probability CR must be in [0, 1]");
  if (options.population > kMaxPopulation)
    throw InvalidArgument("differential evolution: the population must be at most " + std::to_string(kMaxPopulation) +
                          "; it is " + std::to_string(options.population));
  if (options.population > options.max_evals)
    throw InvalidArgument("differential evolution: the population (" + std::to_string(options.population) +
                          ") is larger than the evaluation budget (" + std::to_string(options.max_evals) +
                          "): not one generation would be evaluated; raise the budget or lower the population");
  if (options.population > 0) return options.population;
  const long fits = std::max<long>(4, std::min<long>(options.max_evals, kMaxPopulation));
  return static_cast<int>(std::min<long>(fits, std::max<long>(5, 10 * static_cast<long>(dimension))));
}

DifferentialEvolutionEnd differential_evolution(const std::vector<double>& lower, const std::vector<double>& upper,
                                                const std::vector<double>& first,
                                                const std::optional<PointScore>& first_score,
                                                const DifferentialEvolutionOptions& o, const ScoreBatch& score_batch,
                                                const std::function<bool()>& should_stop) {
  check(lower, upper, o);
  const std::size_t n = lower.size();
  if (first.size() != n)
    throw InvalidArgument("differential evolution: the first point has " + std::to_string(first.size()) +
                          " coordinates, the box " + std::to_string(n));
  for (std::size_t j = 0; j < n; ++j)
    if (!(first[j] >= lower[j] && first[j] <= upper[j]))
      throw InvalidArgument("differential evolution: the first point lies outside the bounds in coordinate " +
                            std::to_string(j));
  const int population = differential_evolution_population(o, n);
  Draws draw(o.seed);

  // The first generation: `first`, then members drawn in the box.
  std::vector<std::vector<double>> members(static_cast<std::size_t>(population), first);
  for (int i = 1; i < population; ++i)
    for (std::size_t j = 0; j < n; ++j) members[i][j] = lower[j] + draw.unit() * (upper[j] - lower[j]);
  std::vector<PointScore> scores(static_cast<std::size_t>(population));
  long evals = 0;
  int scored = 0;
  if (first_score) scores[0] = *first_score, evals = 1, scored = 1;
  {
    const long room = std::min<long>(population - scored, o.max_evals - evals);
    if (room > 0) {
      if (should_stop && should_stop()) return DifferentialEvolutionEnd::stopped;
      const std::vector<std::vector<double>> batch(members.begin() + scored, members.begin() + scored + room);
      const std::vector<PointScore> got = score_batch(batch);
      for (std::size_t k = 0; k < std::min(got.size(), batch.size()); ++k) scores[scored + k] = got[k];
      evals += static_cast<long>(std::min(got.size(), batch.size()));
      if (got.size() < batch.size()) return DifferentialEvolutionEnd::stopped;
      scored += static_cast<int>(room);
    }
    if (scored < population) return DifferentialEvolutionEnd::budget;  // not even one whole generation
  }
  DifferentialEvolutionEnd end = DifferentialEvolutionEnd::budget;
  if (converged(members, scores, lower, upper, o, end)) return end;

  std::vector<std::vector<double>> trials(static_cast<std::size_t>(population), std::vector<double>(n));
  for (;;) {
    if (evals >= o.max_evals) return DifferentialEvolutionEnd::budget;
    // Every trial is drawn, even those the budget will not score: the draws do not depend on it.
    for (int i = 0; i < population; ++i) {
      int r1 = draw.below(population - 1);
      r1 += r1 >= i;  // ≠ i
      int r2 = 0, r3 = 0;
      do r2 = draw.below(population);
      while (r2 == i || r2 == r1);
      do r3 = draw.below(population);
      while (r3 == i || r3 == r1 || r3 == r2);
      const int forced = draw.below(static_cast<int>(n));  // one coordinate always from the mutant
      const std::vector<double>& x = members[i];
      for (std::size_t j = 0; j < n; ++j) {
        const bool from_mutant = draw.unit() < o.crossover || static_cast<int>(j) == forced;
        if (!from_mutant) {
          trials[i][j] = x[j];
          continue;
        }
        double v = members[r1][j] + o.mutation * (members[r2][j] - members[r3][j]);
        if (v < lower[j]) v = 0.5 * (lower[j] + x[j]);
        if (v > upper[j]) v = 0.5 * (upper[j] + x[j]);
        trials[i][j] = v;
      }
    }
    const long room = std::min<long>(population, o.max_evals - evals);
    if (should_stop && should_stop()) return DifferentialEvolutionEnd::stopped;
    const std::vector<std::vector<double>> batch(trials.begin(), trials.begin() + room);
    const std::vector<PointScore> got = score_batch(batch);
    const std::size_t back = std::min(got.size(), batch.size());
    evals += static_cast<long>(back);
    // Selection after the whole generation: a trial replaces its member unless the member is better.
    for (std::size_t i = 0; i < back; ++i)
      if (!better_by_feasibility(scores[i], got[i])) members[i] = batch[i], scores[i] = got[i];
    if (back < batch.size()) return DifferentialEvolutionEnd::stopped;
    if (room < population) return DifferentialEvolutionEnd::budget;
    if (converged(members, scores, lower, upper, o, end)) return end;
  }
}

}  // namespace bipedlqr::tune
