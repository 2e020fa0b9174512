// The caller errors the Riccati solvers (CareSolver, DareSolver) share: a matrix of the wrong size
// or with a non-finite entry, a Q or R that is not symmetric. Each throws InvalidArgument whose
// message begins with the caller ("CareSolver::compute").
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <Eigen/Core>

#include "runtime/common/error.h"

namespace bipedlqr::riccati_internal {

/// "3x2".
inline std::string size_string(const Eigen::Ref<const Eigen::MatrixXd>& X) {
  return std::to_string(X.rows()) + "x" + std::to_string(X.cols());
}

/// X is rows × cols and finite.
inline void check_input(const char* caller, const char* name, const Eigen::Ref<const Eigen::MatrixXd>& X,
                        Eigen::Index rows, Eigen::Index cols) {
  if (X.rows() != rows || X.cols() != cols) {
    throw InvalidArgument(std::string(caller) + ": " + name + " is " + size_string(X) + ", expected " +
                          std::to_string(rows) + "x" + std::to_string(cols));
  }
  if (!X.allFinite()) throw InvalidArgument(std::string(caller) + ": " + name + " has a non-finite entry");
}

/// max |X − Xᵀ| ≤ 1e-10 · max |X|.
inline void check_symmetric(const char* caller, const char* name, const Eigen::Ref<const Eigen::MatrixXd>& X) {
  double asym = 0;
  for (Eigen::Index j = 0; j < X.cols(); ++j) {
    for (Eigen::Index i = 0; i < j; ++i) asym = std::max(asym, std::abs(X(i, j) - X(j, i)));
  }
  const double largest = X.size() == 0 ? 0.0 : X.cwiseAbs().maxCoeff();
  if (asym > 1e-10 * largest) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s: %s is not symmetric (max |%s - %sT| = %.3g)", caller, name, name, name, asym);
    throw InvalidArgument(buf);
  }
}

}  // namespace bipedlqr::riccati_internal
