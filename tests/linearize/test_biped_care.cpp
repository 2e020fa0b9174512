// The CARE on the biped itself: linearized at t = 0 (thesis operating torque), Q = I, R = γI for
// γ from 1 to 1e-12. With refinement every γ reaches nres ≤ 1e-10, and the Hamiltonian and
// extended-pencil methods agree where both are accurate.
#include <doctest/doctest.h>

#include <cmath>

#include <Eigen/Dense>

#include "runtime/control/lqr_design.h"
#include "runtime/preset/thesis.h"
#include "runtime/riccati/care.h"

using namespace bipedlqr;

TEST_CASE("biped CARE, gamma = 1 ... 1e-12: nres <= 1e-10 with refinement; both methods agree") {
  const Model& m = find_model("leines2010");
  gait::Gait g = thesis::gait(m, "right_ssp", 0.9);
  LinearizationOptions lo = thesis::linearization_options();
  for (const char* variant : {"right_ssp", "right_ssp_free_left_knee"}) {
    const bool reduced = std::string(variant) != "right_ssp";
    LinearModel lm = reduced ? linearize_reduced_at(find_variant(m, variant), find_variant(m, "right_ssp"), g, 0.0, lo)
                             : linearize_at(find_variant(m, variant), g, 0.0, lo);
    const long n = lm.A.rows(), k = lm.B.cols();
    for (int e = 0; e <= 12; ++e) {
      const double gamma = std::pow(10.0, -e);
      CAPTURE(variant);
      CAPTURE(gamma);
      Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n), R = gamma * Eigen::MatrixXd::Identity(k, k);
      CareOptions h, p;
      h.method = CareMethod::hamiltonian;
      p.method = CareMethod::pencil;
      CareResult rh = solve_care(lm.A, lm.B, Q, R, h), rp = solve_care(lm.A, lm.B, Q, R, p),
                 ra = solve_care(lm.A, lm.B, Q, R);
      CHECK(ra.nres <= 1e-10);
      CHECK(rh.nres <= 1e-10);
      CHECK(rp.nres <= 1e-10);
      CHECK((rh.P - rp.P).norm() <= 1e-8 * rp.P.norm());
      CHECK(ra.closed_loop_eigenvalues.real().maxCoeff() < 0);
      MESSAGE(variant << " gamma " << gamma << ": nres direct H " << rh.nres_direct << " P " << rp.nres_direct
                      << ", refined " << ra.nres << " (" << to_string(ra.method) << ")");
    }
  }
}
