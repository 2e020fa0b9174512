#include "runtime/control/lqr_design.h"
#include <cmath>
#include <utility>

#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/riccati/lqr.h"

namespace bipedlqr {

LqrWeights lqr_weights(const LinearModel& lm, const LqrDesignOptions& o) {
  if (!(o.gamma > 0) || !std::isfinite(o.gamma))
    throw InvalidArgument("design_lqr: gamma must be positive (got " + format_number(o.gamma) + ")");
  const long nx = lm.A.rows(), m = lm.B.cols();
  Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(nx, nx), R = o.gamma * Eigen::MatrixXd::Identity(m, m);
  if (o.q_diag) {
    if (o.q_diag->size() != nx || (o.q_diag->array() < 0).any() || !o.q_diag->allFinite())
      throw InvalidArgument("design_lqr: the Q diagonal needs " + std::to_string(nx) + " non-negative values (got " +
                            std::to_string(o.q_diag->size()) + ")");
    Q = o.q_diag->asDiagonal();
  }
  if (o.r_diag) {
    if (o.r_diag->size() != m || (o.r_diag->array() <= 0).any() || !o.r_diag->allFinite())
      throw InvalidArgument("design_lqr: the R diagonal needs " + std::to_string(m) + " positive values (got " +
                            std::to_string(o.r_diag->size()) + ")");
    R = o.r_diag->asDiagonal();
  }
  if (!o.q_diag) {
    for (long i = 0; i < nx; ++i) {
      const auto w = o.q_by_state.find(lm.state_names[i]);
      if (w == o.q_by_state.end()) continue;
      if (!(w->second >= 0) || !std::isfinite(w->second))
        throw InvalidArgument("design_lqr: the Q weight of " + w->first + " must be finite and non-negative (got " +
                              format_number(w->second) + ")");
      Q(i, i) = w->second;
    }
  }
  if (!o.r_diag) {
    for (long j = 0; j < m; ++j) {
      const auto w = o.r_by_input.find(lm.input_names[j]);
      if (w == o.r_by_input.end()) continue;
      if (!(w->second > 0) || !std::isfinite(w->second))
        throw InvalidArgument("design_lqr: the R weight of " + w->first + " must be finite and positive (got " +
                              format_number(w->second) + ")");
      R(j, j) = o.gamma * w->second;
    }
  }
  return LqrWeights{std::move(Q), std::move(R)};
}

LqrDesign design_lqr(const Model& model, const std::string& variant, const gait::Gait& gait,
                     const LqrDesignOptions& o) {
  const Variant& v = find_variant(model, variant);
  if (!(o.gamma > 0) || !std::isfinite(o.gamma))
    throw InvalidArgument("design_lqr: gamma must be positive (got " + format_number(o.gamma) + ")");
  LqrDesign d;
  if (o.reduced) {
    if (v.kind != VariantKind::free)
      throw InvalidArgument("design_lqr: --reduced needs a free variant (e.g. right_ssp_free_left_knee), not " +
                            variant);
    d.linear = linearize_reduced_at(v, find_variant(model, v.phase), gait, o.at, o.linearization);
  } else {
    d.linear = linearize_at(v, gait, o.at, o.linearization);
  }
  auto [Q, R] = lqr_weights(d.linear, o);
  d.care = lqr(d.linear.A, d.linear.B, Q, R, o.care);
  d.Q = std::move(Q);
  d.R = std::move(R);
  d.controller =
      ControllerDesign{d.care.K, d.linear.state_names, d.linear.input_names, d.linear.u_star,
                       std::string(variant) + (o.reduced ? " (reduced)" : "") + " @ t=" + std::to_string(o.at)};
  return d;
}

}  // namespace bipedlqr
