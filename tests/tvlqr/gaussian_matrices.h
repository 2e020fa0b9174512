// Seeded Gaussian matrices for the tests' random tracking problems.
#pragma once

#include <random>

#include <Eigen/Core>

namespace bipedlqr::tvlqr::test {

/// gaussian(r, c, s): an r×c matrix of independent N(0, s²) entries, column by column from one seeded
/// stream (the same seed gives the same matrices on every platform's std::mt19937).
class GaussianMatrices {
 public:
  explicit GaussianMatrices(unsigned seed) : rng_(seed) {}
  Eigen::MatrixXd operator()(Eigen::Index rows, Eigen::Index cols, double scale) {
    Eigen::MatrixXd M(rows, cols);
    for (Eigen::Index j = 0; j < cols; ++j)
      for (Eigen::Index i = 0; i < rows; ++i) M(i, j) = scale * normal_(rng_);
    return M;
  }

 private:
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0, 1};
};

}  // namespace bipedlqr::tvlqr::test
