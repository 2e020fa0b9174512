// The gradient checks' measure: how far a finite-difference result lies from a reference.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace gait_design_test {

/// max |a − b| / max(1, |b|) over the entries (a and b of one shape).
inline double relative_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  double d = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    d = std::max(d, std::abs(a.data()[i] - b.data()[i]) / std::max(1.0, std::abs(b.data()[i])));
  return d;
}

}  // namespace gait_design_test
