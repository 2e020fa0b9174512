#include "runtime/tune/objective.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "runtime/common/error.h"

namespace bipedlqr::tune {

double max_violation(const std::vector<double>& constraints) {
  double v = 0;
  for (double c : constraints) v = std::max(v, std::isnan(c) ? std::numeric_limits<double>::infinity() : c);
  return v;
}

double Evaluation::max_violation() const { return tune::max_violation(constraints); }

bool Evaluation::penalized() const {
  return std::any_of(scenarios.begin(), scenarios.end(), [](const ScenarioOutcome& s) { return s.penalized; });
}

void check_objective(const std::vector<Scenario>& scenarios, const ObjectiveOptions& o) {
  if (scenarios.empty()) throw InvalidArgument("tune: the scenario list is empty");
  std::set<std::string> joints;
  for (const Scenario& s : scenarios) {
    if (!(s.weight > 0) || !std::isfinite(s.weight))
      throw InvalidArgument("tune: scenario " + s.label + ": weight must be positive and finite");
    const Variant& v = find_variant(find_model(s.spec.model), s.spec.phase);
    joints.insert(v.coordinate_names, v.coordinate_names + v.num_q);
  }
  if (!(o.velocity_weight >= 0) || !std::isfinite(o.velocity_weight))
    throw InvalidArgument("tune: the velocity weight must be finite and non-negative");
  if (!(o.failure_penalty > 0) || !std::isfinite(o.failure_penalty))
    throw InvalidArgument("tune: the failure penalty must be positive and finite");
  for (const auto& [joint, limit] : o.torque_limits) {
    if (!joints.count(joint)) throw InvalidArgument("tune: torque limit for '" + joint + "', a joint no scenario has");
    if (!(limit > 0) || !std::isfinite(limit))
      throw InvalidArgument("tune: the torque limit of " + joint + " must be positive and finite");
  }
  if (o.min_damping && !(*o.min_damping > 0 && *o.min_damping <= 1))
    throw InvalidArgument("tune: the minimum damping ratio must lie in (0, 1]");
}

namespace {

double damping_of(const Eigen::VectorXcd& eig) {
  double z = 1;
  for (const std::complex<double>& l : eig) {
    const double a = std::abs(l);
    if (a > 0) z = std::min(z, -l.real() / a);
  }
  return z;
}

ScenarioOutcome run_scenario(const Scenario& s, const Weights& w, const ObjectiveOptions& o) {
  ScenarioOutcome out;
  out.label = s.label;
  ExperimentSpec spec = s.spec;
  spec.gamma = w.gamma;
  spec.q_by_state = w.q_by_state;
  spec.r_by_input = w.r_by_input;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ExperimentResult r;
  try {
    r = run_experiment(spec);
  } catch (const NoSolution& e) {
    out.status = "no_solution";
    out.failure = e.what();
    out.pi_position = out.pi_velocity = nan;
    out.min_damping = nan;
    out.term = 2 * o.failure_penalty;
    out.penalized = true;
    return out;
  }
  out.min_damping = 1;
  for (const LqrDesign& d : r.designs)
    out.min_damping = std::min(out.min_damping, damping_of(d.care.closed_loop_eigenvalues));
  const LqrDesign& d0 = r.designs.front();
  out.K = d0.care.K;
  out.state_names = d0.linear.state_names;
  out.input_names = d0.linear.input_names;
  out.q_diag = d0.Q.diagonal();
  out.r_diag = d0.R.diagonal();
  // Peak torques over every sample (a trajectory column per driven joint; NaN poisons the max).
  const metrics::Trajectory& tr = r.sim.trajectory;
  const Eigen::VectorXd& peaks = r.score.peak_abs_torque;
  for (std::size_t j = 0; j < tr.torque_names.size(); ++j)
    out.peak_torque[tr.torque_names[j]] = peaks[static_cast<Eigen::Index>(j)];
  if (r.score.metrics) {
    const metrics::PerformanceIndex& pi = o.actuated_only ? r.score.metrics->subset : r.score.metrics->all;
    out.pi_position = pi.position, out.pi_velocity = pi.velocity;
  } else {
    out.pi_position = out.pi_velocity = nan;
  }
  if (r.sim.completed) {
    out.status = "completed";
    out.term = out.pi_position + o.velocity_weight * out.pi_velocity;
    if (!std::isfinite(out.term)) out.term = 2 * o.failure_penalty, out.penalized = true;
  } else {
    out.status = "failed";
    out.failure = r.sim.failure;
    out.failed_at = r.sim.failed_at;
    out.term = o.failure_penalty * (2 - std::clamp(r.sim.failed_at / r.sim.duration, 0.0, 1.0));
    out.penalized = true;
  }
  return out;
}

}  // namespace

Evaluation evaluate(const std::vector<Scenario>& scenarios, const Weights& weights, const ObjectiveOptions& o) {
  Evaluation e;
  for (const Scenario& s : scenarios) {
    e.scenarios.push_back(run_scenario(s, weights, o));
    e.objective += s.weight * e.scenarios.back().term;
  }
  for (const auto& [joint, limit] : o.torque_limits) {
    double peak = 0;
    for (const ScenarioOutcome& so : e.scenarios) {
      const auto it = so.peak_torque.find(joint);
      // NaN (a run that went non-finite) poisons the peak, whatever the other scenarios reached.
      if (it != so.peak_torque.end() && !std::isnan(peak))
        peak = std::isnan(it->second) ? it->second : std::max(peak, it->second);
    }
    e.constraints.push_back(peak / limit - 1);
    e.constraint_names.push_back("torque:" + joint);
  }
  if (o.min_damping) {
    double z = 1;
    for (const ScenarioOutcome& so : e.scenarios) z = std::isnan(so.min_damping) ? z : std::min(z, so.min_damping);
    e.constraints.push_back(*o.min_damping - z);
    e.constraint_names.push_back("damping");
  }
  return e;
}

}  // namespace bipedlqr::tune
