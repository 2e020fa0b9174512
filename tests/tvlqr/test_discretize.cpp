// discretize: the matrix exponential of the augmented generator against a fine RK4 integration of
// the same affine linear system, and what it refuses.
#include <doctest/doctest.h>

#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "runtime/linearize/linearize.h"
#include "runtime/preset/thesis.h"
#include "runtime/tvlqr/discretize.h"

using namespace bipedlqr;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

// x(h) of x' = f0 + A (x − x0) + B (u − u0) from x(0) = x0 + dx, by RK4 with `steps` steps.
VectorXd rk4(const MatrixXd& A, const MatrixXd& B, const VectorXd& f0, const VectorXd& dx, const VectorXd& du, double h,
             int steps) {
  auto f = [&](const VectorXd& e) -> VectorXd { return f0 + A * e + B * du; };
  VectorXd e = dx;
  const double s = h / steps;
  for (int i = 0; i < steps; ++i) {
    const VectorXd k1 = f(e), k2 = f(e + 0.5 * s * k1), k3 = f(e + 0.5 * s * k2), k4 = f(e + s * k3);
    e += s / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return e;
}

}  // namespace

TEST_CASE("the exact discretization of the biped's linearization matches a fine RK4 over one period") {
  const Model& model = find_model("leines2010");
  const gait::Gait g = thesis::gait(model, "right_ssp");
  const Variant& v = find_variant(model, "right_ssp");
  LinearizationOptions lo;  // inverse-dynamics torque
  for (double t : {0.0, 0.35, 0.8}) {
    const LinearModel lm = linearize_at(v, g, t, lo);
    VectorXd qdd(v.num_q);
    v.forward_dynamics(lm.x_star.data(), lm.x_star.data() + v.num_q, lm.u_star.data(), nullptr, qdd.data());
    VectorXd f0(2 * v.num_q);
    f0 << lm.x_star.tail(v.num_q), qdd;
    for (double h : {1e-3, 1e-2}) {
      const tvlqr::DiscreteAffine d = tvlqr::discretize(lm.A, lm.B, f0, h);
      const VectorXd dx = VectorXd::LinSpaced(10, -0.05, 0.05), du = VectorXd::LinSpaced(5, 3, -2);
      const VectorXd exact = rk4(lm.A, lm.B, f0, dx, du, h, 2000);
      const VectorXd discrete = d.Ad * dx + d.Bd * du + d.d;
      CAPTURE(t);
      CAPTURE(h);
      CHECK((discrete - exact).norm() <= 1e-10 * std::max(1.0, exact.norm()));
      // Each part alone: the free response, the input's and the drift's.
      CHECK((d.Ad * dx - rk4(lm.A, lm.B, VectorXd::Zero(10), dx, VectorXd::Zero(5), h, 2000)).norm() <=
            1e-10 * dx.norm());
      CHECK((d.d - rk4(lm.A, lm.B, f0, VectorXd::Zero(10), VectorXd::Zero(5), h, 2000)).norm() <=
            1e-10 * std::max(1.0, d.d.norm()));
    }
  }
}

TEST_CASE("a double integrator discretizes to its closed form") {
  MatrixXd A(2, 2);
  A << 0, 1, 0, 0;
  const MatrixXd B = (MatrixXd(2, 1) << 0, 1).finished();
  const double h = 0.25;
  const tvlqr::DiscreteAffine d = tvlqr::discretize(A, B, VectorXd(), h);
  CHECK(d.Ad.isApprox((MatrixXd(2, 2) << 1, h, 0, 1).finished(), 1e-14));
  CHECK(d.Bd.isApprox((MatrixXd(2, 1) << h * h / 2, h).finished(), 1e-14));
  CHECK(d.d.norm() == 0);
}

TEST_CASE("discretize refuses a non-positive period, wrong sizes and non-finite data") {
  const MatrixXd A = MatrixXd::Identity(2, 2), B = MatrixXd::Ones(2, 1);
  CHECK_THROWS_AS(tvlqr::discretize(A, B, VectorXd(), 0), InvalidArgument);
  CHECK_THROWS_AS(tvlqr::discretize(A, B, VectorXd(), -1e-3), InvalidArgument);
  CHECK_THROWS_AS(tvlqr::discretize(A, B, VectorXd(), std::nan("")), InvalidArgument);
  CHECK_THROWS_AS(tvlqr::discretize(A, MatrixXd::Ones(3, 1), VectorXd(), 1e-3), InvalidArgument);
  CHECK_THROWS_AS(tvlqr::discretize(A, B, VectorXd::Ones(3), 1e-3), InvalidArgument);
  MatrixXd bad = A;
  bad(0, 1) = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(tvlqr::discretize(bad, B, VectorXd(), 1e-3), InvalidArgument);
}
