#include "runtime/gait/reference.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "runtime/common/error.h"

namespace bipedlqr::gait {

std::string_view ToString(ReferenceMode mode) {
  switch (mode) {
    case ReferenceMode::kInterpolated:
      return "interpolated";
    case ReferenceMode::kHeld:
      return "held";
    case ReferenceMode::kPolynomial:
      return "polynomial";
  }
  return "unknown";
}

ReferenceMode ParseReferenceMode(std::string_view name) {
  for (ReferenceMode mode :
       {ReferenceMode::kInterpolated, ReferenceMode::kHeld, ReferenceMode::kPolynomial}) {
    if (name == ToString(mode)) return mode;
  }
  throw InvalidArgument("ParseReferenceMode: unknown mode '" + std::string(name) +
                        "' (expected interpolated, held or polynomial)");
}

Reference::Reference(Gait gait, double step, ReferenceMode mode)
    : gait_(std::move(gait)), samples_(SampleGait(gait_, step)), mode_(mode) {}

int Reference::HeldIndex(double t) const {
  if (!std::isfinite(t)) throw InvalidArgument("Reference::HeldIndex: t is not finite");
  const double k = std::floor(t / samples_.grid.step + kInstantTolerance);
  return static_cast<int>(std::clamp(k, 0.0, static_cast<double>(samples_.grid.count)));
}

void Reference::Evaluate(double t, Eigen::Ref<Eigen::VectorXd> r) const {
  if (!std::isfinite(t)) throw InvalidArgument("Reference::Evaluate: t is not finite");
  const Eigen::Index n = num_joints();
  if (r.size() != 2 * n) {
    throw InvalidArgument("Reference::Evaluate: r has " + std::to_string(r.size()) +
                          " entries, expected 2n = " + std::to_string(2 * n));
  }
  const double tc = std::clamp(t, 0.0, gait_.duration());
  switch (mode_) {
    case ReferenceMode::kPolynomial:
      for (Eigen::Index j = 0; j < n; ++j) {
        const CubicPath& p = gait_.path(static_cast<int>(j));
        r[j] = p.Position(tc);
        r[n + j] = p.Velocity(tc);
      }
      return;
    case ReferenceMode::kHeld: {
      const Eigen::Index k = HeldIndex(tc);
      r.head(n) = samples_.position.row(k).transpose();
      r.tail(n) = samples_.backward_velocity.row(k).transpose();
      return;
    }
    case ReferenceMode::kInterpolated: {
      const int count = samples_.grid.count;
      const int k = std::min(static_cast<int>(std::floor(tc / samples_.grid.step)), count - 1);
      const double t0 = samples_.times[k];
      const double s = std::clamp((tc - t0) / (samples_.times[k + 1] - t0), 0.0, 1.0);
      r.head(n) =
          ((1.0 - s) * samples_.position.row(k) + s * samples_.position.row(k + 1)).transpose();
      r.tail(n) = ((1.0 - s) * samples_.backward_velocity.row(k) +
                   s * samples_.backward_velocity.row(k + 1))
                      .transpose();
      return;
    }
  }
}

Eigen::VectorXd Reference::Evaluate(double t) const {
  Eigen::VectorXd r(2 * num_joints());
  Evaluate(t, r);
  return r;
}

}  // namespace bipedlqr::gait
