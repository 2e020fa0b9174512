// Differential evolution (Storn & Price's DE/rand/1/bin) for a box, generation by generation: every
// trial point of a generation is known before any of them is scored, and the selection follows the
// whole generation, so that a generation can be scored as one batch (threads, other processes) in
// any order with the same result. Constraints are taken by Deb's feasibility rules: a feasible point
// beats an infeasible one, two feasible ones compare by objective, two infeasible ones by violation
// (then objective). Generic: a point is a vector of doubles in [lower, upper].
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

namespace bipedlqr::tune {

/// What a point scored.
struct PointScore {
  double objective = 0;
  double violation = 0;  ///< max(0, constraints…); 0 when feasible
  bool feasible = true;
};

/// Deb's rules: a is strictly better than b (a tie is not).
bool better_by_feasibility(const PointScore& a, const PointScore& b);

/// The largest population (the members and their trials are held in memory).
inline constexpr int kMaxPopulation = 100000;

struct DifferentialEvolutionOptions {
  /// Members: 4 (rand/1 needs three others) … min(max_evals, kMaxPopulation). 0: 10 × the dimension,
  /// at least 5, but no more than the budget (nor fewer than 4).
  int population = 0;
  double mutation = 0.5;   ///< F: the mutant is x_r1 + F (x_r2 − x_r3), in (0, 2]
  double crossover = 0.9;  ///< CR: the probability that a coordinate comes from the mutant, [0, 1]
  long max_evals = 1000;   ///< scores in all, the first member's given one included, ≥ 1
  /// Converged when every member is feasible and the population's objectives span ≤ ftol_rel ·
  /// |best| (0: off) …
  double ftol_rel = 0;
  /// … or when the population spans ≤ xtol_rel · (upper − lower) in every coordinate (0: off).
  double xtol_rel = 0;
  /// The random draws (initial members, mutation partners, crossover) come from mt19937_64 seeded
  /// by this, turned into numbers by bipedlqr's own arithmetic (not <random>'s distributions, which
  /// differ between standard libraries): the same points on every platform.
  std::uint64_t seed = 1;
};

enum class DifferentialEvolutionEnd {
  budget,   ///< max_evals scores were spent
  ftol,     ///< the objectives converged (ftol_rel)
  xtol,     ///< the population converged (xtol_rel)
  stopped,  ///< should_stop said so, or score_batch returned fewer scores than points
};

/// Scores points (each of the dimension's size, within the bounds) and returns their scores in the
/// same order. May return fewer, the scores of a prefix, to stop the run (a Ctrl-C).
using ScoreBatch = std::function<std::vector<PointScore>(const std::vector<std::vector<double>>& points)>;

/// Minimizes over the box [lower, upper]. Member 0 of the first generation is `first` (scored
/// already when first_score is given: it counts as one score of the budget and is not scored
/// again); the others are drawn uniformly in the box. Each later generation makes one trial per
/// member (mutant of three distinct others, binomial crossover with the member; a mutant coordinate
/// outside the box is put halfway between the member's and the bound), scores the trials as one
/// batch — only as many as the budget still allows — and then lets each trial replace its member
/// unless the member is better by Deb's rules. should_stop (may be empty) is asked before every
/// batch; the caller sees every score through score_batch (history, best point).
/// Throws InvalidArgument for bounds of different sizes or an empty or inverted box, `first` of
/// another size or outside the box, or options out of their ranges.
DifferentialEvolutionEnd differential_evolution(const std::vector<double>& lower, const std::vector<double>& upper,
                                                const std::vector<double>& first,
                                                const std::optional<PointScore>& first_score,
                                                const DifferentialEvolutionOptions& options,
                                                const ScoreBatch& score_batch,
                                                const std::function<bool()>& should_stop = {});

/// The population differential_evolution uses for these options and this dimension (population,
/// or its default). Throws InvalidArgument for a population, mutation or crossover out of range (a
/// population above the budget included).
int differential_evolution_population(const DifferentialEvolutionOptions& options, std::size_t dimension);

}  // namespace bipedlqr::tune
