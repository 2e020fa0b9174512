// The tuner's objective: every scenario's closed-loop run scored by the performance index, a
// penalty for a run that falls that grows the earlier it falls, and the constraint values
// (peak |torque| per joint, closed-loop damping).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "runtime/experiment/experiment.h"
#include "runtime/tune/weight_space.h"

namespace bipedlqr::tune {

/// One closed-loop experiment of the objective. spec.gamma, q_by_state and r_by_input are
/// replaced by the weights under evaluation; everything else (phase, t_f, plant variant or fault,
/// full or reduced design, linearization times, operating torque, saturation) is the scenario's.
struct Scenario {
  std::string label;
  ExperimentSpec spec;
  double weight = 1;  ///< > 0
};

struct ObjectiveOptions {
  /// Per scenario: PI_position + velocity_weight · PI_velocity (thesis eq. 35, deg² and (deg/s)²).
  double velocity_weight = 1;
  /// Score the PI over the actuated joints only (default: every joint, the passive one included).
  bool actuated_only = false;
  /// A run that falls at t_fail ∈ [0, t_f) (or whose design has no stabilizing solution, t_fail =
  /// 0) scores failure_penalty · (2 − t_fail/t_f): above any completed run of a sane design, and
  /// sloped so that the optimizer is led towards surviving longer.
  double failure_penalty = 1e6;
  /// Constraint peak |u_j| ≤ limit per joint, over every scenario and every sample of each run.
  std::map<std::string, double> torque_limits;
  /// Constraint min over the scenarios' designs of the closed-loop damping ratio −Re λ/|λ| ≥ this.
  std::optional<double> min_damping;
};

/// Throws InvalidArgument if a weight or a limit is not positive and finite, a torque limit names
/// a joint no scenario has, or min_damping is outside (0, 1].
void check_objective(const std::vector<Scenario>& scenarios, const ObjectiveOptions& options);

struct ScenarioOutcome {
  std::string label;
  /// "completed" | "failed" (the run fell; failure says why) | "no_solution" (the CARE refused).
  std::string status;
  std::string failure;
  double failed_at = 0;                       ///< s; 0 when completed or no_solution
  double pi_position = 0, pi_velocity = 0;    ///< over the step instants reached; NaN if none
  double term = 0;                            ///< this scenario's (unweighted) contribution
  std::map<std::string, double> peak_torque;  ///< max |u_j| over the run, N·m
  double min_damping = 0;                     ///< of its designs' closed loops
  Eigen::MatrixXd K;                          ///< the first design's gain (inputs × states)
  std::vector<std::string> state_names, input_names;
  Eigen::VectorXd q_diag, r_diag;  ///< the first design's Q and R diagonals (R not divided by γ)
  /// term is the failure penalty, not a PI: the run fell, the CARE refused, or the PI was not finite.
  bool penalized = false;
};

struct Evaluation {
  double objective = 0;  ///< Σ weight · term
  /// ≤ 0 when satisfied: peak_j/limit_j − 1 per limited joint (in the map's order), then
  /// min_damping − achieved if required.
  std::vector<double> constraints;
  std::vector<std::string> constraint_names;  ///< "torque:<joint>", "damping"
  std::vector<ScenarioOutcome> scenarios;
  /// max(0, constraints…); 0 when feasible.
  double max_violation() const;
  /// Some scenario scored the failure penalty (ScenarioOutcome::penalized).
  bool penalized() const;
};

/// max(0, constraints…), NaN counting as infinite: Evaluation::max_violation of these constraints.
double max_violation(const std::vector<double>& constraints);

/// Evaluates the weights. Deterministic: the same weights give bit-identical results. Throws
/// InvalidArgument for a scenario that cannot run (bad spec); a fall or a CARE refusal is scored.
Evaluation evaluate(const std::vector<Scenario>& scenarios, const Weights& weights, const ObjectiveOptions& options);

}  // namespace bipedlqr::tune
