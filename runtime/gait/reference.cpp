#include "runtime/gait/reference.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "runtime/common/enum_names.h"
#include "runtime/common/error.h"

namespace bipedlqr::gait {

namespace {
constexpr EnumName<ReferenceMode> kReferenceModeNames[] = {{ReferenceMode::interpolated, "interpolated"},
                                                           {ReferenceMode::held, "held"},
                                                           {ReferenceMode::polynomial, "polynomial"}};
}  // namespace

const char* to_string(ReferenceMode mode) { return enum_to_string(kReferenceModeNames, mode); }

ReferenceMode parse_reference_mode(std::string_view name, std::string_view what) {
  return parse_enum(kReferenceModeNames, name, what);
}

Reference::Reference(Gait gait, double step, ReferenceMode mode)
    : gait_(std::move(gait)), samples_(sample_gait(gait_, step)), mode_(mode) {}

int Reference::held_index(double t) const {
  if (!std::isfinite(t)) throw InvalidArgument("Reference::held_index: t is not finite");
  const double k = std::floor(t / samples_.grid.step + kInstantTolerance);
  return static_cast<int>(std::clamp(k, 0.0, static_cast<double>(samples_.grid.count)));
}

void Reference::evaluate(double t, Eigen::Ref<Eigen::VectorXd> r) const {
  if (!std::isfinite(t)) throw InvalidArgument("Reference::evaluate: t is not finite");
  const Eigen::Index n = num_joints();
  if (r.size() != 2 * n) {
    throw InvalidArgument("Reference::evaluate: r has " + std::to_string(r.size()) +
                          " entries, expected 2n = " + std::to_string(2 * n));
  }
  const double tc = std::clamp(t, 0.0, gait_.duration());
  switch (mode_) {
    case ReferenceMode::polynomial:
      for (Eigen::Index j = 0; j < n; ++j) {
        const JointPath& p = gait_.path(static_cast<int>(j));
        r[j] = p.position(tc);
        r[n + j] = p.velocity(tc);
      }
      return;
    case ReferenceMode::held: {
      const Eigen::Index k = held_index(tc);
      r.head(n) = samples_.position.row(k).transpose();
      r.tail(n) = samples_.backward_velocity.row(k).transpose();
      return;
    }
    case ReferenceMode::interpolated: {
      const int count = samples_.grid.count;
      const int k = std::min(static_cast<int>(std::floor(tc / samples_.grid.step)), count - 1);
      const double t0 = samples_.times[k];
      const double s = std::clamp((tc - t0) / (samples_.times[k + 1] - t0), 0.0, 1.0);
      r.head(n) = ((1.0 - s) * samples_.position.row(k) + s * samples_.position.row(k + 1)).transpose();
      r.tail(n) =
          ((1.0 - s) * samples_.backward_velocity.row(k) + s * samples_.backward_velocity.row(k + 1)).transpose();
      return;
    }
  }
}

Eigen::VectorXd Reference::evaluate(double t) const {
  Eigen::VectorXd r(2 * num_joints());
  evaluate(t, r);
  return r;
}

}  // namespace bipedlqr::gait
