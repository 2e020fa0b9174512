#include "runtime/tune/tuner.h"

#include <nlopt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <random>
#include <thread>
#include <utility>

#include "runtime/common/error.h"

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
  return s;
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

// The running best over every start: feasible beats infeasible, then the objective (feasible) or
// the violation (infeasible) decides.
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

struct Shared {
  const std::vector<Scenario>* scenarios;
  const WeightSpace* space;
  const ObjectiveOptions* objective;
  const TuneOptions* options;
  Clock::time_point t0;
  std::mutex mu;
  long evaluations = 0;
  long budget = 0;
  Best best;
  Evaluation best_evaluation;  // the whole evaluation at best.x
  std::atomic<int> next_start{0};
  // The start point's evaluation (made before the optimizers run): start 0's first evaluation.
  const std::vector<double>* start_x = nullptr;
  const Evaluation* start_evaluation = nullptr;

  // Keeps e (at x) if it beats the best over every start; the caller holds mu when starts run.
  void offer(bool feasible, double violation, const std::vector<double>& x, const Evaluation& e) {
    if (!best.improves(feasible, e.objective, violation)) return;
    best.take(feasible, e.objective, violation, x);
    best_evaluation = e;
  }
};

enum class StopCause { none, budget, time, user, error };

struct StartRun {
  Shared* shared = nullptr;
  int index = 0;
  nlopt_opt handle = nullptr;  // the outermost optimizer (force_stop reaches its children)
  long evals = 0;
  std::vector<double> last_x;
  Evaluation last;
  bool has_last = false;
  std::vector<HistoryEntry> history;
  Best best;
  StopCause stop = StopCause::none;
  std::exception_ptr error;

  // Evaluates x once, however many callbacks (objective, constraints) ask for it.
  const Evaluation* at(const double* x, unsigned n) {
    if (has_last && std::equal(x, x + n, last_x.begin())) return &last;
    if (stop != StopCause::none) return nullptr;
    const TuneOptions& o = *shared->options;
    const double elapsed = std::chrono::duration<double>(Clock::now() - shared->t0).count();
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
      last = evaluate(*shared->scenarios, shared->space->weights_at(last_x), *shared->objective);
      has_last = true;
    } catch (...) {
      error = std::current_exception();
      stop = StopCause::error;
      has_last = false;
      nlopt_force_stop(handle);
      return nullptr;
    }
    const auto [feasible, viol] = record_last();
    std::lock_guard<std::mutex> lock(shared->mu);
    ++shared->evaluations;
    shared->offer(feasible, viol, last_x, last);
    if (o.progress) {
      Progress p;
      p.evaluations = shared->evaluations;
      p.budget = shared->budget;
      p.best_objective = shared->best.objective;
      p.best_feasible = shared->best.feasible;
      p.best_gamma = shared->space->weights_at(shared->best.x).gamma;
      p.elapsed_s = std::chrono::duration<double>(Clock::now() - shared->t0).count();
      o.progress(p);
    }
    return &last;
  }

  // Counts the evaluation held in last / last_x: this start's history and best.
  std::pair<bool, double> record_last() {
    ++evals;
    const double viol = last.max_violation();
    const bool feasible = viol <= shared->options->constraint_tolerance;
    history.push_back({index, evals, last_x, last.objective, last.constraints, feasible, last.penalized()});
    if (best.improves(feasible, last.objective, viol)) best.take(feasible, last.objective, viol, last_x);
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

StartOutcome run_start(Shared& sh, int index, const std::vector<double>& x0, std::vector<HistoryEntry>& history,
                       std::string& label, std::exception_ptr& error) {
  const TuneOptions& t = *sh.options;
  const unsigned n = static_cast<unsigned>(x0.size());
  StartRun run;
  run.shared = &sh;
  run.index = index;
  if (index == 0 && sh.start_evaluation) {
    // Start 0 begins at the start point, already evaluated: its first entry, not evaluated again
    // when the optimizer asks for it.
    run.last_x = *sh.start_x;
    run.last = *sh.start_evaluation;
    run.has_last = true;
    run.record_last();
  }
  const unsigned m = static_cast<unsigned>(sh.objective->torque_limits.size() + (sh.objective->min_damping ? 1 : 0));
  const std::vector<double> ctol(m, t.constraint_tolerance);
  Chain chain = build_chain(n, m, sh.space->lower(), sh.space->upper(), t, &run, ctol);
  run.handle = chain.outer.get();
  label = chain.label;
  nlopt_srand(t.seed + static_cast<unsigned long>(index));
  std::vector<double> x = x0;
  double f = 0;
  int code = nlopt_optimize(chain.outer.get(), x.data(), &f);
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
  if (run.error) error = run.error;
  StartOutcome out;
  out.x_start = x0;
  out.x_best = run.best.valid ? run.best.x : x0;
  out.objective_best = run.best.valid ? run.best.objective : std::numeric_limits<double>::quiet_NaN();
  out.feasible = run.best.feasible;
  out.evaluations = run.evals;
  out.nlopt_code = code;
  const char* name = nlopt_result_to_string(static_cast<nlopt_result>(code));
  out.result = name ? name : std::to_string(code);
  out.message = describe_nlopt_result(code);
  history = std::move(run.history);
  return out;
}

}  // namespace

TuneResult tune_weights(const std::vector<Scenario>& scenarios, const WeightSpace& space,
                        const ObjectiveOptions& objective, const TuneOptions& t) {
  check_objective(scenarios, objective);
  if (t.max_evals <= 0) throw InvalidArgument("tune: the evaluation budget must be positive");
  if (t.starts < 1) throw InvalidArgument("tune: at least one start is needed");
  if (t.threads < 0) throw InvalidArgument("tune: the thread count must not be negative");
  if (!(t.max_time >= 0) || !(t.ftol_rel >= 0) || !(t.xtol_rel >= 0) || !(t.constraint_tolerance >= 0))
    throw InvalidArgument("tune: max time and tolerances must be non-negative");
  const nlopt_algorithm a = parse_algorithm(t.algorithm, "algorithm");
  if (needs_local(a)) parse_algorithm(t.local_algorithm, "local algorithm");

  const Clock::time_point t0 = Clock::now();
  TuneResult r;
  for (const WeightParameter& p : space.parameters()) r.parameter_names.push_back(p.name);
  r.x_start = space.start();
  r.weights_start = space.weights_at(r.x_start);
  // The start point, in this thread: a scenario that cannot run fails here with its own message.
  r.start = evaluate(scenarios, r.weights_start, objective);
  r.objective_start = r.start.objective;
  r.constraint_names = r.start.constraint_names;

  std::vector<std::vector<double>> x0s{r.x_start};
  std::mt19937_64 rng(t.seed);
  const std::vector<double> lb = space.lower(), ub = space.upper();
  for (int s = 1; s < t.starts; ++s) {
    std::vector<double> x(lb.size());
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::uniform_real_distribution<double>(lb[i], ub[i])(rng);
    x0s.push_back(x);
  }

  Shared sh;
  sh.scenarios = &scenarios, sh.space = &space, sh.objective = &objective, sh.options = &t, sh.t0 = t0;
  sh.evaluations = 1;
  sh.budget = static_cast<long>(t.starts) * t.max_evals;
  sh.start_x = &r.x_start;
  sh.start_evaluation = &r.start;
  {
    const double viol = r.start.max_violation();
    sh.offer(viol <= t.constraint_tolerance, viol, r.x_start, r.start);
  }
  std::vector<StartOutcome> outcomes(t.starts);
  std::vector<std::vector<HistoryEntry>> histories(t.starts);
  std::vector<std::string> labels(t.starts);
  std::vector<std::exception_ptr> errors(t.starts);
  auto worker = [&] {
    for (int s = sh.next_start++; s < t.starts; s = sh.next_start++) {
      try {
        outcomes[s] = run_start(sh, s, x0s[s], histories[s], labels[s], errors[s]);
      } catch (...) {
        errors[s] = std::current_exception();
      }
    }
  };
  const int hw = std::max(1u, std::thread::hardware_concurrency());
  const int threads = std::min(t.starts, t.threads > 0 ? t.threads : hw);
  if (threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int i = 0; i < threads; ++i) pool.emplace_back(worker);
    for (std::thread& th : pool) th.join();
  }
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);

  r.algorithm = labels[0];
  r.starts = outcomes;
  r.evaluations = sh.evaluations;
  for (auto& h : histories) r.history.insert(r.history.end(), h.begin(), h.end());
  r.x_best = sh.best.x;
  // The start that holds the best point names the result; the start point itself counts as start 0.
  int best_start = 0;
  for (int s = 0; s < t.starts; ++s)
    if (outcomes[s].x_best == r.x_best) {
      best_start = s;
      break;
    }
  r.result = outcomes[best_start].result;
  r.message = outcomes[best_start].message;
  r.stopped = t.stop && t.stop->load();
  bool all_invalid = true;
  for (const StartOutcome& o : outcomes) all_invalid &= o.nlopt_code == NLOPT_INVALID_ARGS;
  if (all_invalid) throw InvalidArgument("tune: " + r.algorithm + ": " + describe_nlopt_result(NLOPT_INVALID_ARGS));

  r.weights_best = space.weights_at(r.x_best);
  r.best = std::move(sh.best_evaluation);
  r.objective_best = r.best.objective;
  r.feasible = r.best.max_violation() <= t.constraint_tolerance;
  r.wall_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

}  // namespace bipedlqr::tune
