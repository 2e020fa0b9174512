#include "runtime/gait/path_polynomial.h"

#include <cmath>
#include <string>

#include "runtime/common/error.h"
#include "runtime/common/format.h"

namespace bipedlqr::gait {

namespace {

void require_finite(double value, const char* name) {
  if (!std::isfinite(value)) {
    throw InvalidArgument(std::string("solve_cubic_path: ") + name + " is not finite");
  }
}

}  // namespace

CubicPath solve_cubic_path(double q0, double qf, double qd0, double qdf, double tf) {
  require_finite(q0, "q0");
  require_finite(qf, "qf");
  require_finite(qd0, "qd0");
  require_finite(qdf, "qdf");
  require_finite(tf, "tf");
  if (tf <= 0.0) {
    throw InvalidArgument("solve_cubic_path: tf = " + format_number(tf) + " s must be > 0");
  }
  CubicPath path;
  path.a0 = q0;
  path.a1 = qd0;
  path.a2 = (3.0 * (qf - q0) - tf * (2.0 * qd0 + qdf)) / (tf * tf);
  path.a3 = (2.0 * (q0 - qf) + tf * (qd0 + qdf)) / (tf * tf * tf);
  return path;
}

namespace {

// de Casteljau: Σ c_k b_{k,m}(s) for k = 0…m.
double bernstein_sum(std::array<double, kMaxBezierDegree + 1> c, int m, double s) {
  const double r = 1.0 - s;
  for (int level = m; level > 0; --level)
    for (int k = 0; k < level; ++k)
      c[static_cast<std::size_t>(k)] = r * c[static_cast<std::size_t>(k)] + s * c[static_cast<std::size_t>(k + 1)];
  return c[0];
}

}  // namespace

double BezierPath::position(double t) const { return bernstein_sum(alpha, degree, t / duration); }

double BezierPath::velocity(double t) const {
  std::array<double, kMaxBezierDegree + 1> d{};
  for (int k = 0; k < degree; ++k)
    d[static_cast<std::size_t>(k)] = alpha[static_cast<std::size_t>(k + 1)] - alpha[static_cast<std::size_t>(k)];
  return degree * bernstein_sum(d, degree - 1, t / duration) / duration;
}

double BezierPath::acceleration(double t) const {
  if (degree < 2) return 0.0;
  std::array<double, kMaxBezierDegree + 1> d{};
  for (int k = 0; k + 1 < degree; ++k) {
    const auto i = static_cast<std::size_t>(k);
    d[i] = alpha[i + 2] - 2.0 * alpha[i + 1] + alpha[i];
  }
  return degree * (degree - 1) * bernstein_sum(d, degree - 2, t / duration) / (duration * duration);
}

BezierPath make_bezier_path(const double* alpha, int alpha_count, double duration) {
  const int m = alpha_count - 1;
  if (m < 1 || m > kMaxBezierDegree)
    throw InvalidArgument("make_bezier_path: " + std::to_string(alpha_count) + " coefficients give degree " +
                          std::to_string(m) + ", outside [1, " + std::to_string(kMaxBezierDegree) + "]");
  if (!std::isfinite(duration) || duration <= 0.0)
    throw InvalidArgument("make_bezier_path: duration " + format_number(duration) + " s must be finite and > 0");
  BezierPath p;
  p.degree = m;
  p.duration = duration;
  for (int k = 0; k <= m; ++k) {
    if (!std::isfinite(alpha[k]))
      throw InvalidArgument("make_bezier_path: coefficient " + std::to_string(k) + " is not finite");
    p.alpha[static_cast<std::size_t>(k)] = alpha[k];
  }
  return p;
}

}  // namespace bipedlqr::gait
