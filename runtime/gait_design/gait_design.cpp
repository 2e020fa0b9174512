#include "runtime/gait_design/gait_design.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <type_traits>

#include <nlopt.h>

#include "runtime/common/error.h"
#include "runtime/gait_design/limping_gait.h"

namespace bipedlqr::gait_design {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

struct NloptDeleter {
  void operator()(nlopt_opt o) const { nlopt_destroy(o); }
};
using NloptPtr = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, NloptDeleter>;

const char* describe(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS:
      return "success";
    case NLOPT_STOPVAL_REACHED:
      return "stopval reached";
    case NLOPT_FTOL_REACHED:
      return "ftol reached";
    case NLOPT_XTOL_REACHED:
      return "xtol reached";
    case NLOPT_MAXEVAL_REACHED:
      return "maximum evaluations reached";
    case NLOPT_MAXTIME_REACHED:
      return "maximum time reached";
    case NLOPT_FAILURE:
      return "failure";
    case NLOPT_INVALID_ARGS:
      return "invalid arguments";
    case NLOPT_OUT_OF_MEMORY:
      return "out of memory";
    case NLOPT_ROUNDOFF_LIMITED:
      return "roundoff limited";
    case NLOPT_FORCED_STOP:
      return "forced stop";
    default:
      break;
  }
  return "unknown";
}

// One evaluation with its gradients, cached for the x NLopt asks about: SLSQP asks the objective
// and both constraint sets at the same point, one after the other.
template <class Problem>
class Evaluator {
 public:
  explicit Evaluator(const Problem& problem) : problem_(problem) {}

  const GaitProblem::Evaluation& at(const double* x, bool with_gradients) {
    const int n = problem_.num_variables();
    const Eigen::Map<const VectorXd> xv(x, n);
    const bool same = has_ && x_ == xv;
    if (!same) {
      x_ = xv;
      has_ = true;
      has_gradients_ = false;
      try {
        value_ = problem_.evaluate(x_);
        failed_ = false;
      } catch (const std::exception&) {
        failed_ = true;  // a pose the impact cannot resolve: a point to step away from
      }
      ++evaluations_;
    }
    if (with_gradients && !has_gradients_ && !failed_) {
      problem_.gradients(x_, grad_, J_ineq_, J_eq_);
      has_gradients_ = true;
    }
    return value_;
  }
  bool failed() const { return failed_; }
  int evaluations() const { return evaluations_; }
  const VectorXd& objective_gradient() const { return grad_; }
  const MatrixXd& inequality_jacobian() const { return J_ineq_; }
  const MatrixXd& equality_jacobian() const { return J_eq_; }

 private:
  const Problem& problem_;
  VectorXd x_, grad_;
  MatrixXd J_ineq_, J_eq_;
  GaitProblem::Evaluation value_;
  bool has_ = false, has_gradients_ = false, failed_ = false;
  int evaluations_ = 0;
};

template <class Problem>
double objective(unsigned n, const double* x, double* grad, void* data) {
  auto& e = *static_cast<Evaluator<Problem>*>(data);
  const GaitProblem::Evaluation& v = e.at(x, grad != nullptr);
  if (e.failed()) {
    if (grad) std::fill(grad, grad + n, 0.0);
    return std::numeric_limits<double>::max();
  }
  if (grad) Eigen::Map<VectorXd>(grad, n) = e.objective_gradient();
  return v.objective;
}

template <class Problem>
void constraints(bool equality, unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  auto& e = *static_cast<Evaluator<Problem>*>(data);
  const GaitProblem::Evaluation& v = e.at(x, grad != nullptr);
  if (e.failed()) {
    std::fill(result, result + m, 1e10);
    if (grad) std::fill(grad, grad + static_cast<std::size_t>(m) * n, 0.0);
    return;
  }
  Eigen::Map<VectorXd>(result, m) = equality ? v.equalities : v.inequalities;
  // NLopt's Jacobian is m×n row-major.
  if (grad)
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(grad, m, n) =
        equality ? e.equality_jacobian() : e.inequality_jacobian();
}

template <class Problem>
void inequality_constraints(unsigned m, double* r, unsigned n, const double* x, double* g, void* d) {
  constraints<Problem>(false, m, r, n, x, g, d);
}
template <class Problem>
void equality_constraints(unsigned m, double* r, unsigned n, const double* x, double* g, void* d) {
  constraints<Problem>(true, m, r, n, x, g, d);
}

// SLSQP from every start; the best x, the starts' records into result.
template <class Problem>
VectorXd optimize(const Problem& problem, const GaitDesignOptions& options, GaitDesignResult& result) {
  const int nx = problem.num_variables();
  std::mt19937_64 rng(options.seed);
  VectorXd best_x;
  double best_cost = std::numeric_limits<double>::infinity(), best_violation = std::numeric_limits<double>::infinity();
  for (int s = 0; s < options.starts; ++s) {
    VectorXd x = s == 0 ? problem.initial_guess() : problem.perturbed_guess(rng, 0.05 * s);
    Evaluator<Problem> evaluator(problem);
    NloptPtr opt(nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(nx)));
    if (!opt) throw InvalidArgument("gait design: NLopt could not create SLSQP");
    nlopt_set_min_objective(opt.get(), objective<Problem>, &evaluator);
    const std::vector<double> tol_in(static_cast<std::size_t>(problem.num_inequalities()),
                                     0.1 * options.constraint_tolerance);
    const std::vector<double> tol_eq(static_cast<std::size_t>(problem.num_equalities()),
                                     0.1 * options.constraint_tolerance);
    nlopt_add_inequality_mconstraint(opt.get(), static_cast<unsigned>(problem.num_inequalities()),
                                     inequality_constraints<Problem>, &evaluator, tol_in.data());
    nlopt_add_equality_mconstraint(opt.get(), static_cast<unsigned>(problem.num_equalities()),
                                   equality_constraints<Problem>, &evaluator, tol_eq.data());
    nlopt_set_maxeval(opt.get(), options.max_evaluations);
    nlopt_set_ftol_rel(opt.get(), 1e-12);
    nlopt_set_xtol_rel(opt.get(), 1e-12);
    double f = 0;
    const nlopt_result r = nlopt_optimize(opt.get(), x.data(), &f);
    GaitDesignStart st;
    st.start = s;
    st.evaluations = evaluator.evaluations();
    st.status = describe(r);
    result.evaluations += st.evaluations;
    try {
      const GaitProblem::Evaluation e = problem.evaluate(x);
      st.cost = e.margins.cost;
      st.max_violation = e.max_violation();
      st.feasible = st.max_violation <= options.constraint_tolerance;
    } catch (const std::exception& ex) {
      st.status += std::string(" (its end cannot be evaluated: ") + ex.what() + ")";
      st.cost = st.max_violation = std::numeric_limits<double>::infinity();
    }
    // The best: feasible before infeasible, then the least cost, or the least violation.
    const bool best_feasible = best_violation <= options.constraint_tolerance;
    const bool better = best_x.size() == 0 || (st.feasible && !best_feasible) ||
                        (st.feasible && best_feasible && st.cost < best_cost) ||
                        (!st.feasible && !best_feasible && st.max_violation < best_violation);
    if (better && std::isfinite(st.max_violation)) {
      best_x = x, best_cost = st.cost, best_violation = st.max_violation;
      result.best_start = s;
    }
    result.starts.push_back(st);
  }
  if (best_x.size() == 0) throw NoSolution("gait design: no start could be evaluated");
  return best_x;
}

}  // namespace

GaitDesignResult design_gait(const GaitDesignOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  GaitDesignResult result;
  result.options = options;
  if (!options.free_joint.empty()) {
    const LimpingGaitProblem problem(options);
    const VectorXd x = optimize(problem, options, result);
    const GaitProblem::Evaluation e = problem.evaluate(x);
    double fit_a = 0, fit_b = 0;
    result.conditions = problem.conditions(x, 0, &fit_a);
    result.next_conditions = problem.conditions(x, 1, &fit_b);
    result.passive_fit_error = std::max(fit_a, fit_b);
    result.margins = e.margins;
    result.max_violation = e.max_violation();
    result.constraints_hold = result.max_violation <= options.constraint_tolerance;
    if (result.constraints_hold) {
      result.verification = replay_limping(problem, x);
      result.verification_failures = check_failures(options, problem.phase(0), result.verification);
    }
    result.feasible = result.constraints_hold && result.verification_failures.empty();
    result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
  }
  const GaitProblem problem(options);
  const VectorXd best_x = optimize(problem, options, result);
  const GaitProblem::Evaluation e = problem.evaluate(best_x);
  result.conditions = problem.conditions(best_x);
  result.margins = e.margins;
  result.max_violation = e.max_violation();
  result.constraints_hold = result.max_violation <= options.constraint_tolerance;
  if (result.constraints_hold) {
    result.verification = replay_open_loop(options, result.conditions, std::max(400, 10 * options.samples));
    result.verification_failures = check_failures(options, problem, result.verification);
  }
  result.feasible = result.constraints_hold && result.verification_failures.empty();
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace bipedlqr::gait_design
