#include "runtime/tvlqr/discretize.h"

#include <cmath>
#include <string>

#include <unsupported/Eigen/MatrixFunctions>

#include "runtime/common/error.h"
#include "runtime/common/format.h"

namespace bipedlqr::tvlqr {

DiscreteAffine discretize(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::VectorXd& f0, double h) {
  if (!(h > 0) || !std::isfinite(h))
    throw InvalidArgument("discretize: the period h must be finite and positive (got " + format_number(h) + " s)");
  const Eigen::Index n = A.rows(), m = B.cols();
  if (n < 1 || A.cols() != n) throw InvalidArgument("discretize: A must be square and non-empty");
  if (B.rows() != n)
    throw InvalidArgument("discretize: B has " + std::to_string(B.rows()) + " rows, A " + std::to_string(n));
  if (f0.size() != 0 && f0.size() != n)
    throw InvalidArgument("discretize: f0 has " + std::to_string(f0.size()) + " entries, the state " +
                          std::to_string(n));
  if (!A.allFinite() || !B.allFinite() || !f0.allFinite())
    throw InvalidArgument("discretize: A, B and f0 must be finite");
  const Eigen::Index size = n + m + 1;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(size, size);
  M.topLeftCorner(n, n) = A * h;
  M.block(0, n, n, m) = B * h;
  if (f0.size() == n) M.block(0, n + m, n, 1) = f0 * h;
  const Eigen::MatrixXd E = M.exp();
  return DiscreteAffine{E.topLeftCorner(n, n), E.block(0, n, n, m), E.block(0, n + m, n, 1)};
}

}  // namespace bipedlqr::tvlqr
