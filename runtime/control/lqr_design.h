// LQR controller design for a variant at a gait time: linearize (full-order, or the reduced
// under-actuated model of a free variant), solve the CARE, and package the gain for simulate().
#pragma once

#include <map>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "runtime/gait/gait.h"
#include "runtime/linearize/linearize.h"
#include "runtime/riccati/care.h"
#include "runtime/simulate/simulate.h"

namespace bipedlqr {

struct LqrDesignOptions {
  double gamma = 1;                       ///< R = γ·I unless r_diag is given
  std::optional<Eigen::VectorXd> q_diag;  ///< Q = diag(q_diag) (num_x), default I
  std::optional<Eigen::VectorXd> r_diag;  ///< R = diag(r_diag) (num_u), default γ·I
  /// Without q_diag: Q_ii = q_by_state[state name] ("q:<joint>", "qd:<joint>"), 1 if not listed.
  /// Without r_diag: R_jj = γ·r_by_input[input joint name], γ if not listed. Names a design does
  /// not have are ignored, so one set of weights serves full, reduced and locked designs.
  std::map<std::string, double> q_by_state, r_by_input;
  double at = 0.0;       ///< gait time of the linearization, s
  bool reduced = false;  ///< design on the reduced model of a free variant
  LinearizationOptions linearization;
  CareOptions care;
};

struct LqrDesign {
  LinearModel linear;
  Eigen::MatrixXd Q, R;  ///< the weights the CARE was solved with (diagonal)
  CareResult care;
  ControllerDesign controller;
};

/// The weights of a design on `linear`: Q = diag(q_diag) or I with q_by_state, R = diag(r_diag) or
/// γ·I with r_by_input (see LqrDesignOptions). Throws InvalidArgument as design_lqr does for them.
struct LqrWeights {
  Eigen::MatrixXd Q, R;
};
LqrWeights lqr_weights(const LinearModel& linear, const LqrDesignOptions& options);

/// Designs the controller. Throws InvalidArgument on bad options (γ ≤ 0, wrong diagonal sizes,
/// non-positive or non-finite weights, --reduced on a variant that is not free) and NoSolution when the CARE has
/// no stabilizing solution (the message names the cause).
LqrDesign design_lqr(const Model& model, const std::string& variant, const gait::Gait& gait,
                     const LqrDesignOptions& options);

}  // namespace bipedlqr
