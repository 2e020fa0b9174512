#include "runtime/tune/tuner.h"

#include <nlopt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <iterator>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <thread>
#include <utility>

#include "runtime/common/error.h"
#include "runtime/tune/differential_evolution.h"

namespace bipedlqr::tune {

std::string describe_nlopt_result(int code) {
  switch (code) {
    case NLOPT_SUCCESS:
      return "converged";
    case NLOPT_STOPVAL_REACHED:
      return "converged: the objective reached the stop value";
    case NLOPT_FTOL_REACHED:
      return "converged: the objective changed by less than the relative tolerance (ftol_rel)";
    case NLOPT_XTOL_REACHED:
      return "converged: the weights changed by less than the relative tolerance (xtol_rel)";
    case NLOPT_MAXEVAL_REACHED:
      return "stopped at the evaluation budget (max evaluations); the best point so far is reported, a larger budget "
             "may improve it";
    case NLOPT_MAXTIME_REACHED:
      return "stopped at the time limit (max time); the best point so far is reported";
    case NLOPT_FAILURE:
      return "NLopt failed (generic failure); the best point so far is reported";
    case NLOPT_INVALID_ARGS:
      return "NLopt rejected the problem (invalid arguments: bounds, start point or an option the algorithm does not "
             "support)";
    case NLOPT_OUT_OF_MEMORY:
      return "NLopt ran out of memory";
    case NLOPT_ROUNDOFF_LIMITED:
      return "stopped because roundoff limited progress: the algorithm cannot tell nearby points apart any more, "
             "usually close to a local optimum; the best point is reported";
    case NLOPT_FORCED_STOP:
      return "stopped on request (Ctrl-C); the best point so far is reported";
    default:
      return "NLopt returned an unknown result code " + std::to_string(code);
  }
}

namespace {

using Clock = std::chrono::steady_clock;

// bipedlqr's own algorithm beside NLopt's (differential_evolution.h).
constexpr const char* kDifferentialEvolution = "DE";

struct NloptDeleter {
  void operator()(nlopt_opt o) const { nlopt_destroy(o); }
};
using NloptPtr = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, NloptDeleter>;

bool needs_local(nlopt_algorithm a) {
  return a == NLOPT_AUGLAG || a == NLOPT_AUGLAG_EQ || a == NLOPT_G_MLSL || a == NLOPT_G_MLSL_LDS;
}

std::string known_algorithms() {
  std::string s;
  for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a) {
    const char* n = nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(a));
    if (n && (n[1] == 'N' || needs_local(static_cast<nlopt_algorithm>(a))))
      s += (s.empty() ? "" : ", ") + std::string(n);
  }
  return s + "; and bipedlqr's " + kDifferentialEvolution;
}

// Derivative-free algorithms only: the objective is a simulation without gradients.
nlopt_algorithm parse_algorithm(const std::string& name, const char* what) {
  const int a = nlopt_algorithm_from_string(name.c_str());
  if (a < 0 || a >= NLOPT_NUM_ALGORITHMS)
    throw InvalidArgument(std::string("tune: unknown ") + what + " '" + name +
                          "' (NLopt's names: " + known_algorithms() + ")");
  const std::string n = nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(a));
  if (n.size() > 1 && n[1] == 'D')
    throw InvalidArgument(std::string("tune: ") + what + " '" + name +
                          "' needs gradients, which a closed-loop simulation does not provide (use an LN_ or GN_ "
                          "algorithm)");
  return static_cast<nlopt_algorithm>(a);
}

// A running best: feasible beats infeasible, then the objective (feasible) or the violation
// (infeasible) decides; a tie keeps the earlier point.
struct Best {
  bool valid = false, feasible = false;
  double objective = std::numeric_limits<double>::infinity(), violation = std::numeric_limits<double>::infinity();
  std::vector<double> x;
  bool improves(bool f, double obj, double viol) const {
    if (!valid) return true;
    if (f != feasible) return f;
    return f ? obj < objective : (viol < violation || (viol == violation && obj < objective));
  }
  void take(bool f, double obj, double viol, const std::vector<double>& xv) {
    valid = true, feasible = f, objective = obj, violation = viol, x = xv;
  }
};

}  // namespace

// What TuneOptions::progress reports: every evaluation of the starts run on a plan, in arrival order.
struct PlanTally {
  std::mutex mu;
  long evaluations = 1;  // the start point's
  long budget = 0;
  Best best;
};

namespace {

enum class StopCause { none, budget, time, user, error };

struct StartRun {
  const TunePlan* plan = nullptr;
  int index = 0;
  nlopt_opt handle = nullptr;  // the outermost optimizer (force_stop reaches its children)
  long evals = 0;
  std::vector<double> last_x;
  Evaluation last;
  bool has_last = false;
  std::vector<HistoryEntry> history;
  Best best;
  Evaluation best_evaluation;  // the whole evaluation at best.x
  StopCause stop = StopCause::none;
  std::exception_ptr error;

  // Evaluates x once, however many callbacks (objective, constraints) ask for it.
  const Evaluation* at(const double* x, unsigned n) {
    if (has_last && std::equal(x, x + n, last_x.begin())) return &last;
    if (stop != StopCause::none) return nullptr;
    const TuneOptions& o = *plan->options;
    const double elapsed = std::chrono::duration<double>(Clock::now() - plan->t0).count();
    StopCause cause = StopCause::none;
    if (o.stop && o.stop->load())
      cause = StopCause::user;
    else if (evals >= o.max_evals)
      cause = StopCause::budget;
    else if (o.max_time > 0 && elapsed >= o.max_time)
      cause = StopCause::time;
    if (cause != StopCause::none) {
      stop = cause;
      nlopt_force_stop(handle);
      return nullptr;
    }
    try {
      last_x.assign(x, x + n);
      last = evaluate(*plan->scenarios, plan->space->weights_at(last_x), *plan->objective);
      has_last = true;
    } catch (...) {
      error = std::current_exception();
      stop = StopCause::error;
      has_last = false;
      nlopt_force_stop(handle);
      return nullptr;
    }
    count_last();
    return &last;
  }

  // Counts the evaluation held in last / last_x: this start's history and best, the plan's tally
  // and progress.
  void count_last() {
    const TuneOptions& o = *plan->options;
    const auto [feasible, viol] = record_last();
    PlanTally& tally = *plan->tally;
    std::lock_guard<std::mutex> lock(tally.mu);
    ++tally.evaluations;
    if (tally.best.improves(feasible, last.objective, viol)) tally.best.take(feasible, last.objective, viol, last_x);
    if (o.progress) {
      Progress p;
      p.evaluations = tally.evaluations;
      p.budget = tally.budget;
      p.best_objective = tally.best.objective;
      p.best_feasible = tally.best.feasible;
      p.best_gamma = plan->space->weights_at(tally.best.x).gamma;
      p.elapsed_s = std::chrono::duration<double>(Clock::now() - plan->t0).count();
      o.progress(p);
    }
  }

  // Records the evaluation held in last / last_x in this start's history and best.
  std::pair<bool, double> record_last() {
    ++evals;
    const double viol = last.max_violation();
    const bool feasible = viol <= plan->options->constraint_tolerance;
    history.push_back({index, evals, last_x, last.objective, last.constraints, feasible, last.penalized()});
    if (best.improves(feasible, last.objective, viol)) {
      best.take(feasible, last.objective, viol, last_x);
      best_evaluation = last;
    }
    return {feasible, viol};
  }
};

double objective_callback(unsigned n, const double* x, double* grad, void* data) {
  (void)grad;  // derivative-free algorithms only
  const Evaluation* e = static_cast<StartRun*>(data)->at(x, n);
  return e ? e->objective : std::numeric_limits<double>::max();
}

void constraint_callback(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  (void)grad;
  const Evaluation* e = static_cast<StartRun*>(data)->at(x, n);
  for (unsigned i = 0; i < m; ++i) result[i] = e ? e->constraints[i] : std::numeric_limits<double>::max();
}

void set_stopping(nlopt_opt o, const TuneOptions& t) {
  nlopt_set_maxeval(o, t.max_evals);
  if (t.ftol_rel > 0) nlopt_set_ftol_rel(o, t.ftol_rel);
  if (t.xtol_rel > 0) nlopt_set_xtol_rel(o, t.xtol_rel);
}

// The optimizer chain for one start: the algorithm, its local algorithm when it needs one, and an
// AUGLAG wrapper when there are constraints the algorithm cannot take itself.
struct Chain {
  NloptPtr outer, inner, local;
  std::string label;
};

Chain build_chain(unsigned n, unsigned m, const std::vector<double>& lb, const std::vector<double>& ub,
                  const TuneOptions& t, StartRun* run, const std::vector<double>& ctol) {
  const nlopt_algorithm a = parse_algorithm(t.algorithm, "algorithm");
  Chain c;
  NloptPtr main(nlopt_create(a, n));
  if (!main) throw InvalidArgument("tune: NLopt cannot create " + t.algorithm);
  c.label = t.algorithm;
  if (needs_local(a)) {
    const nlopt_algorithm la = parse_algorithm(t.local_algorithm, "local algorithm");
    if (needs_local(la))
      throw InvalidArgument("tune: the local algorithm '" + t.local_algorithm + "' itself needs one");
    c.local.reset(nlopt_create(la, n));
    if (t.ftol_rel > 0) nlopt_set_ftol_rel(c.local.get(), t.ftol_rel);
    nlopt_set_xtol_rel(c.local.get(), t.xtol_rel > 0 ? t.xtol_rel : 1e-4);
    nlopt_set_local_optimizer(main.get(), c.local.get());
    c.label += "(" + t.local_algorithm + ")";
  }
  auto configure = [&](nlopt_opt o) {
    nlopt_set_lower_bounds(o, lb.data());
    nlopt_set_upper_bounds(o, ub.data());
    nlopt_set_min_objective(o, objective_callback, run);
    set_stopping(o, t);
  };
  configure(main.get());
  if (m == 0 ||
      nlopt_add_inequality_mconstraint(main.get(), m, constraint_callback, run, ctol.data()) == NLOPT_SUCCESS) {
    c.outer = std::move(main);
    return c;
  }
  // The algorithm takes no constraints: an augmented Lagrangian around it.
  c.outer.reset(nlopt_create(NLOPT_AUGLAG, n));
  configure(c.outer.get());
  if (nlopt_add_inequality_mconstraint(c.outer.get(), m, constraint_callback, run, ctol.data()) != NLOPT_SUCCESS)
    throw InvalidArgument("tune: NLopt's AUGLAG refused the constraints");
  nlopt_set_local_optimizer(c.outer.get(), main.get());
  c.inner = std::move(main);
  c.label = "AUGLAG(" + c.label + ")";
  return c;
}

void check_plan(const TunePlan& plan, const char* what) {
  if (!plan.scenarios || !plan.space || !plan.objective || !plan.options || !plan.tally)
    throw InvalidArgument(std::string("tune: ") + what + ": the plan is not one of plan_tuning");
}

// Start s's DE: its seed mixes the run's seed and s (splitmix64), so that no start's draws repeat
// another's or those of the plan's start points (mt19937_64(seed)).
DifferentialEvolutionOptions differential_evolution_options(const TuneOptions& t, int start) {
  DifferentialEvolutionOptions de;
  de.population = t.population, de.mutation = t.mutation, de.crossover = t.crossover;
  de.max_evals = t.max_evals, de.ftol_rel = t.ftol_rel, de.xtol_rel = t.xtol_rel;
  std::uint64_t z = t.seed + 0x9E3779B97F4A7C15ull * (static_cast<std::uint64_t>(start) + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  de.seed = z ^ (z >> 31);
  return de;
}

std::string differential_evolution_label(const TuneOptions& t, std::size_t dimension) {
  char b[96];
  std::snprintf(b, sizeof b, "DE/rand/1/bin (population %d, F %g, CR %g)",
                differential_evolution_population(differential_evolution_options(t, 0), dimension), t.mutation,
                t.crossover);
  return b;
}

// The StartResult of a start that ended with `code`.
StartResult finish_start(StartRun& run, const std::vector<double>& x0, int code, std::string label) {
  const TuneOptions& t = *run.plan->options;
  StartResult res;
  res.start = run.index;
  res.algorithm = std::move(label);
  StartOutcome& out = res.outcome;
  out.x_start = x0;
  out.x_best = run.best.valid ? run.best.x : x0;
  out.objective_best = run.best.valid ? run.best.objective : std::numeric_limits<double>::quiet_NaN();
  out.feasible = run.best.feasible;
  out.evaluations = run.evals;
  out.nlopt_code = code;
  const char* name = nlopt_result_to_string(static_cast<nlopt_result>(code));
  out.result = name ? name : std::to_string(code);
  out.message = describe_nlopt_result(code);
  res.history = std::move(run.history);
  if (run.best.valid) res.best = std::move(run.best_evaluation);
  res.stopped = t.stop && t.stop->load();
  return res;
}

// A DE start: a generation at a time through `evaluate`, every evaluation counted in order.
StartResult run_generations(const TunePlan& plan, int index, const BatchEvaluator& evaluate) {
  const TuneOptions& t = *plan.options;
  const std::vector<double>& x0 = plan.x0[index];
  StartRun run;
  run.plan = &plan;
  run.index = index;
  const auto score_of = [&t](const Evaluation& e) {
    const double v = e.max_violation();
    return PointScore{e.objective, v, v <= t.constraint_tolerance};
  };
  std::optional<PointScore> first_score;
  if (index == 0) {  // the start point, already evaluated: start 0's first entry
    run.last_x = x0;
    run.last = plan.start;
    run.record_last();
    first_score = score_of(plan.start);
  }
  StopCause cause = StopCause::none;
  const auto should_stop = [&] {
    if (t.stop && t.stop->load())
      cause = StopCause::user;
    else if (t.max_time > 0 && std::chrono::duration<double>(Clock::now() - plan.t0).count() >= t.max_time)
      cause = StopCause::time;
    return cause != StopCause::none;
  };
  const auto score = [&](const std::vector<std::vector<double>>& points) {
    std::vector<Evaluation> got = evaluate ? evaluate(points) : evaluate_batch(plan, points, t.threads);
    if (got.size() > points.size())
      throw InvalidArgument("tune: the batch evaluator returned " + std::to_string(got.size()) + " evaluations for " +
                            std::to_string(points.size()) + " points");
    if (got.size() < points.size()) cause = StopCause::user;
    std::vector<PointScore> scores;
    for (std::size_t k = 0; k < got.size(); ++k) {
      run.last_x = points[k];
      run.last = std::move(got[k]);
      run.count_last();
      scores.push_back(score_of(run.last));
    }
    return scores;
  };
  const DifferentialEvolutionEnd end =
      differential_evolution(plan.space->lower(), plan.space->upper(), x0, first_score,
                             differential_evolution_options(t, index), score, should_stop);
  int code = NLOPT_MAXEVAL_REACHED;
  if (end == DifferentialEvolutionEnd::ftol) code = NLOPT_FTOL_REACHED;
  if (end == DifferentialEvolutionEnd::xtol) code = NLOPT_XTOL_REACHED;
  if (end == DifferentialEvolutionEnd::stopped)
    code = cause == StopCause::time ? NLOPT_MAXTIME_REACHED : NLOPT_FORCED_STOP;
  return finish_start(run, x0, code, differential_evolution_label(t, x0.size()));
}

}  // namespace

bool evaluates_in_generations(const TuneOptions& options) { return options.algorithm == kDifferentialEvolution; }

std::vector<Evaluation> evaluate_batch(const TunePlan& plan, const std::vector<std::vector<double>>& points,
                                       int threads) {
  check_plan(plan, "evaluate_batch");
  const TuneOptions& t = *plan.options;
  const int n = static_cast<int>(points.size());
  std::vector<std::optional<Evaluation>> done(points.size());
  std::vector<std::exception_ptr> errors(points.size());
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  // Points are taken in order, so every point before a failed one has been evaluated (or failed):
  // the lowest error is the same for any thread count.
  const auto worker = [&] {
    for (int k = next++; k < n && !failed && !(t.stop && t.stop->load()); k = next++) try {
        done[k] = evaluate(*plan.scenarios, plan.space->weights_at(points[k]), *plan.objective);
      } catch (...) {
        errors[k] = std::current_exception();
        failed = true;
      }
  };
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int i = 1; i < std::min(n, threads > 0 ? threads : hw); ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& th : pool) th.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  std::vector<Evaluation> out;  // the prefix evaluated (all of them unless stopped)
  for (std::optional<Evaluation>& e : done) {
    if (!e) break;
    out.push_back(std::move(*e));
  }
  return out;
}

TunePlan plan_tuning(const std::vector<Scenario>& scenarios, const WeightSpace& space,
                     const ObjectiveOptions& objective, const TuneOptions& t) {
  check_objective(scenarios, objective);
  if (t.max_evals <= 0) throw InvalidArgument("tune: the evaluation budget must be positive");
  if (t.starts < 1) throw InvalidArgument("tune: at least one start is needed");
  if (t.threads < 0) throw InvalidArgument("tune: the thread count must not be negative");
  if (!(t.max_time >= 0) || !(t.ftol_rel >= 0) || !(t.xtol_rel >= 0) || !(t.constraint_tolerance >= 0))
    throw InvalidArgument("tune: max time and tolerances must be non-negative");
  if (evaluates_in_generations(t)) {
    differential_evolution_population(differential_evolution_options(t, 0), space.size());
  } else {
    const nlopt_algorithm a = parse_algorithm(t.algorithm, "algorithm");
    if (needs_local(a)) parse_algorithm(t.local_algorithm, "local algorithm");
  }

  TunePlan plan;
  plan.t0 = Clock::now();
  plan.scenarios = &scenarios, plan.space = &space, plan.objective = &objective, plan.options = &t;
  plan.x0.push_back(space.start());
  plan.start = evaluate(scenarios, space.weights_at(plan.x0[0]), objective);
  std::mt19937_64 rng(t.seed);
  const std::vector<double> lb = space.lower(), ub = space.upper();
  for (int s = 1; s < t.starts; ++s) {
    std::vector<double> x(lb.size());
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::uniform_real_distribution<double>(lb[i], ub[i])(rng);
    plan.x0.push_back(x);
  }
  plan.tally = std::make_shared<PlanTally>();
  plan.tally->budget = static_cast<long>(t.starts) * t.max_evals;
  const double viol = plan.start.max_violation();
  plan.tally->best.take(viol <= t.constraint_tolerance, plan.start.objective, viol, plan.x0[0]);
  return plan;
}

StartResult run_tuning_start(const TunePlan& plan, int index, const BatchEvaluator& evaluate) {
  check_plan(plan, "run_tuning_start");
  if (index < 0 || index >= static_cast<int>(plan.x0.size()))
    throw InvalidArgument("tune: start " + std::to_string(index) + " is not one of the plan's 0 to " +
                          std::to_string(static_cast<int>(plan.x0.size()) - 1));
  const TuneOptions& t = *plan.options;
  if (evaluates_in_generations(t)) return run_generations(plan, index, evaluate);
  const std::vector<double>& x0 = plan.x0[index];
  const unsigned n = static_cast<unsigned>(x0.size());
  StartRun run;
  run.plan = &plan;
  run.index = index;
  if (index == 0) {
    // Start 0 begins at the start point, already evaluated: its first entry, not evaluated again
    // when the optimizer asks for it.
    run.last_x = x0;
    run.last = plan.start;
    run.has_last = true;
    run.record_last();
  }
  const ObjectiveOptions& objective = *plan.objective;
  const unsigned m = static_cast<unsigned>(objective.torque_limits.size() + (objective.min_damping ? 1 : 0));
  const std::vector<double> ctol(m, t.constraint_tolerance);
  Chain chain = build_chain(n, m, plan.space->lower(), plan.space->upper(), t, &run, ctol);
  run.handle = chain.outer.get();
  nlopt_srand(t.seed + static_cast<unsigned long>(index));
  std::vector<double> x = x0;
  double f = 0;
  int code = nlopt_optimize(chain.outer.get(), x.data(), &f);
  if (run.error) std::rethrow_exception(run.error);
  switch (run.stop) {
    case StopCause::budget:
      code = NLOPT_MAXEVAL_REACHED;
      break;
    case StopCause::time:
      code = NLOPT_MAXTIME_REACHED;
      break;
    case StopCause::user:
      code = NLOPT_FORCED_STOP;
      break;
    default:
      break;
  }
  return finish_start(run, x0, code, chain.label);
}

TuneResult assemble_tuning(const TunePlan& plan, std::vector<StartResult> results) {
  check_plan(plan, "assemble_tuning");
  const TuneOptions& t = *plan.options;
  const WeightSpace& space = *plan.space;
  const int starts = static_cast<int>(plan.x0.size());
  if (static_cast<int>(results.size()) != starts)
    throw InvalidArgument("tune: " + std::to_string(results.size()) + " start results for a run of " +
                          std::to_string(starts) + " starts");
  for (int s = 0; s < starts; ++s) {
    if (results[s].start != s)
      throw InvalidArgument("tune: start result " + std::to_string(s) + " is start " +
                            std::to_string(results[s].start) + "'s (the results go in start order)");
    for (const HistoryEntry& h : results[s].history)
      if (h.start != s)
        throw InvalidArgument("tune: start " + std::to_string(s) + "'s history holds an evaluation of start " +
                              std::to_string(h.start));
  }

  TuneResult r;
  for (const WeightParameter& p : space.parameters()) r.parameter_names.push_back(p.name);
  r.x_start = plan.x0[0];
  r.weights_start = space.weights_at(r.x_start);
  r.start = plan.start;
  r.objective_start = r.start.objective;
  r.constraint_names = r.start.constraint_names;
  r.algorithm = results[0].algorithm;

  // The best: the start point, then every start's evaluations in order (start 0's first is the
  // start point again, which changes nothing). The start point counts as start 0's.
  Best best;
  const double viol = r.start.max_violation();
  best.take(viol <= t.constraint_tolerance, r.start.objective, viol, r.x_start);
  int best_start = 0;
  for (int s = 0; s < starts; ++s)
    for (const HistoryEntry& h : results[s].history) {
      const double v = max_violation(h.constraints);
      if (best.improves(h.feasible, h.objective, v)) {
        best.take(h.feasible, h.objective, v, h.x);
        best_start = s;
      }
    }

  bool all_invalid = true;
  for (const StartResult& sr : results) {
    all_invalid &= sr.outcome.nlopt_code == NLOPT_INVALID_ARGS;
    r.stopped |= sr.stopped;
  }
  if (all_invalid) throw InvalidArgument("tune: " + r.algorithm + ": " + describe_nlopt_result(NLOPT_INVALID_ARGS));

  StartResult& holder = results[best_start];
  r.x_best = best.x;
  r.result = holder.outcome.result;
  r.message = holder.outcome.message;
  r.weights_best = space.weights_at(r.x_best);
  // The start's own best is the run's best whenever the objective is never NaN (evaluate's is not).
  if (holder.best && holder.outcome.x_best == r.x_best)
    r.best = std::move(*holder.best);
  else
    r.best = evaluate(*plan.scenarios, r.weights_best, *plan.objective);
  r.objective_best = r.best.objective;
  r.feasible = r.best.max_violation() <= t.constraint_tolerance;
  for (StartResult& sr : results) {
    r.starts.push_back(std::move(sr.outcome));
    r.history.insert(r.history.end(), std::make_move_iterator(sr.history.begin()),
                     std::make_move_iterator(sr.history.end()));
  }
  r.evaluations = static_cast<long>(r.history.size());
  r.wall_time_s = std::chrono::duration<double>(Clock::now() - plan.t0).count();
  return r;
}

TuneResult tune_weights(const std::vector<Scenario>& scenarios, const WeightSpace& space,
                        const ObjectiveOptions& objective, const TuneOptions& t) {
  const TunePlan plan = plan_tuning(scenarios, space, objective, t);
  std::vector<StartResult> results(t.starts);
  std::vector<std::exception_ptr> errors(t.starts);
  std::atomic<int> next_start{0};
  auto worker = [&] {
    for (int s = next_start++; s < t.starts; s = next_start++) {
      try {
        results[s] = run_tuning_start(plan, s);
      } catch (...) {
        errors[s] = std::current_exception();
      }
    }
  };
  const int hw = std::max(1u, std::thread::hardware_concurrency());
  // DE's threads evaluate the generations of one start at a time.
  const int threads = evaluates_in_generations(t) ? 1 : std::min(t.starts, t.threads > 0 ? t.threads : hw);
  if (threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int i = 0; i < threads; ++i) pool.emplace_back(worker);
    for (std::thread& th : pool) th.join();
  }
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  return assemble_tuning(plan, std::move(results));
}

}  // namespace bipedlqr::tune
