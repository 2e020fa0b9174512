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

}  // namespace bipedlqr::gait
