// One stage of the installed runtime on its own (bipedlqr::riccati, which brings LAPACKE): the LQR
// of the double integrator x'' = u with Q = I, R = 1, whose gain is K = [1, √3] (P = [√3 1; 1 √3]).
// Prints "care: OK" and exits 0 when the solver returns it.
#include <cmath>
#include <cstdio>
#include <exception>

#include <Eigen/Core>

#include "runtime/riccati/lqr.h"

int main() {
  try {
    Eigen::MatrixXd A(2, 2), B(2, 1);
    A << 0, 1, 0, 0;
    B << 0, 1;
    const bipedlqr::CareResult r = bipedlqr::lqr_identity_weights(A, B, 1.0);
    const double sqrt3 = std::sqrt(3.0);
    const bool ok = r.accurate && std::fabs(r.K(0, 0) - 1) < 1e-12 && std::fabs(r.K(0, 1) - sqrt3) < 1e-12 &&
                    std::fabs(r.P(0, 0) - sqrt3) < 1e-12 && std::fabs(r.P(0, 1) - 1) < 1e-12;
    std::printf("K = [%.15g, %.15g], nres %.3g\n", r.K(0, 0), r.K(0, 1), r.nres);
    if (!ok) {
      std::fprintf(stderr, "care: FAILED: expected K = [1, sqrt(3)]\n");
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "care: FAILED: %s\n", e.what());
    return 1;
  }
  std::printf("care: OK\n");
  return 0;
}
