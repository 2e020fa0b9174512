#include "runtime/gait/gait_samples.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "runtime/common/error.h"
#include "runtime/common/format.h"

namespace bipedlqr::gait {

StepGrid make_step_grid(double duration, double step, std::string_view caller) {
  const std::string who(caller);
  if (!std::isfinite(duration) || duration <= 0.0) {
    throw InvalidArgument(who + ": duration t_f = " + format_number(duration) + " s must be finite and > 0");
  }
  if (!std::isfinite(step) || step <= 0.0) {
    throw InvalidArgument(who + ": step = " + format_number(step) + " s must be finite and > 0");
  }
  const double ratio = std::round(duration / step);  // may be +inf: it is compared, never cast, before the cap
  if (ratio > kMaxStepCount) {
    const std::string count = ratio < 1e18 ? std::to_string(static_cast<long long>(ratio)) : format_number(ratio);
    throw InvalidArgument(who + ": t_f/Δ = " + format_number(duration) + " s / " + format_number(step) +
                          " s = " + count + " steps, more than the " + std::to_string(kMaxStepCount) + " allowed");
  }
  if (ratio < 1.0 || std::abs(ratio * step - duration) > kStepDivisionTolerance * duration) {
    const double n = std::max(1.0, std::round(duration / step));
    throw InvalidArgument(who + ": step = " + format_number(step) +
                          " s does not divide duration t_f = " + format_number(duration) + " s (t_f/" +
                          format_number(n) + " = " + format_number(duration / n, 17) + " s does)");
  }
  StepGrid grid;
  grid.count = static_cast<int>(ratio);
  grid.step = duration / ratio;
  grid.duration = duration;
  return grid;
}

double StepGrid::time(int k) const {
  if (k == count) return duration;
  const double t = k * step;
  char text[32];
  std::snprintf(text, sizeof text, "%.15g", t);
  const double decimal = std::strtod(text, nullptr);
  const double ulp = std::nextafter(std::abs(t), INFINITY) - std::abs(t);
  return std::abs(decimal - t) <= 2 * ulp ? decimal : t;
}

GaitSamples sample_gait(const Gait& gait, double step) {
  GaitSamples s;
  s.grid = make_step_grid(gait.duration(), step, "sample_gait");
  s.joint_names = gait.joint_names();
  const Eigen::Index rows = s.grid.count + 1;
  const Eigen::Index n = gait.num_joints();
  s.times.resize(rows);
  s.position.resize(rows, n);
  s.analytic_velocity.resize(rows, n);
  s.analytic_acceleration.resize(rows, n);
  s.backward_velocity.setZero(rows, n);
  s.backward_acceleration.setZero(rows, n);
  for (Eigen::Index k = 0; k < rows; ++k) {
    const double t = s.grid.time(static_cast<int>(k));
    s.times[k] = t;
    for (Eigen::Index j = 0; j < n; ++j) {
      const JointPath& p = gait.path(static_cast<int>(j));
      s.position(k, j) = p.position(t);
      s.analytic_velocity(k, j) = p.velocity(t);
      s.analytic_acceleration(k, j) = p.acceleration(t);
    }
  }
  const double dt = s.grid.step;
  for (Eigen::Index k = 1; k < rows; ++k) {
    s.backward_velocity.row(k) = (s.position.row(k) - s.position.row(k - 1)) / dt;
    s.backward_acceleration.row(k) = (s.backward_velocity.row(k) - s.backward_velocity.row(k - 1)) / dt;
  }
  return s;
}

}  // namespace bipedlqr::gait
