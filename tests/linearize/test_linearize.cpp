// Linearization from the generated Jacobians: finite-difference agreement, operating torques, and
// the reduced under-actuated model's identity with the full model's actuated block.
#include <doctest/doctest.h>

#include <cmath>

#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "runtime/gait/gait.h"
#include "runtime/linearize/linearize.h"
#include "runtime/preset/thesis.h"

using namespace bipedlqr;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

const Model& leines() { return find_model("leines2010"); }

gait::Gait right_gait(double tf = 0.9) { return gait::Gait(thesis::right_ssp_conditions(), tf); }

VectorXd forward(const Variant& v, const VectorXd& x, const VectorXd& u, const std::vector<double>& p) {
  VectorXd f(2 * v.num_q);
  f.head(v.num_q) = x.tail(v.num_q);
  VectorXd a(v.num_q);
  v.forward_dynamics(x.data(), x.data() + v.num_q, u.data(), p.empty() ? nullptr : p.data(), a.data());
  f.tail(v.num_q) = a;
  return f;
}

void check_against_fd(const Variant& v, const LinearModel& lm) {
  const int nx = 2 * v.num_q, m = v.num_u;
  const double h = 1e-6;
  MatrixXd A(nx, nx), B(nx, m);
  for (int k = 0; k < nx; ++k) {
    VectorXd xp = lm.x_star, xm = lm.x_star;
    xp[k] += h, xm[k] -= h;
    A.col(k) = (forward(v, xp, lm.u_star, lm.params) - forward(v, xm, lm.u_star, lm.params)) / (2 * h);
  }
  for (int k = 0; k < m; ++k) {
    VectorXd up = lm.u_star, um = lm.u_star;
    up[k] += h, um[k] -= h;
    B.col(k) = (forward(v, lm.x_star, up, lm.params) - forward(v, lm.x_star, um, lm.params)) / (2 * h);
  }
  CHECK((lm.A - A).norm() <= 1e-6 * std::max(1.0, A.norm()));
  CHECK((lm.B - B).norm() <= 1e-6 * std::max(1.0, B.norm()));
}

}  // namespace

TEST_CASE("A, B equal central finite differences at several gait times: full, free and locked") {
  auto g = right_gait();
  for (const char* name : {"right_ssp", "right_ssp_free_left_knee", "right_ssp_locked_left_knee"}) {
    const Variant& v = find_variant(leines(), name);
    for (double t : {0.0, 0.3, 0.6, 0.9})
      for (auto torque : {OperatingTorque::inverse_dynamics, OperatingTorque::thesis}) {
        CAPTURE(name);
        CAPTURE(t);
        LinearizationOptions o = thesis::linearization_options();
        o.torque = torque;
        LinearModel lm = linearize_at(v, g, t, o);
        REQUIRE(lm.A.rows() == 2 * v.num_q);
        REQUIRE(lm.B.cols() == v.num_u);
        check_against_fd(v, lm);
      }
  }
}

TEST_CASE("operating torques: the thesis choice at t = 0 is -g(q0) on the sampled state") {
  const Variant& v = find_variant(leines(), "right_ssp");
  auto g = right_gait();
  LinearizationOptions th = thesis::linearization_options();
  LinearModel lm = linearize_at(v, g, 0.0, th);
  VectorXd q0(5), gq(5);
  q0 << 0.6632, -0.6632, 0, 0, -0.6632;
  v.gravity(q0.data(), nullptr, gq.data());
  CHECK((lm.x_star.head(5) - q0).norm() <= 1e-12);
  CHECK(lm.x_star.tail(5).norm() == 0.0);  // q̇* = 0 at t = 0 (thesis note under Table 7)
  CHECK((lm.u_star + gq).norm() <= 1e-9 * gq.norm());
  // Inverse dynamics on the smooth polynomial: q̇*(0) = q̇0 of Table 4, and u* = D q̈ + C q̇ + g.
  LinearModel id = linearize_at(v, g, 0.0);
  CHECK(id.x_star[5] == doctest::Approx(0.03));
  CHECK(id.x_star[8] == doctest::Approx(-0.03));
  LinearizationOptions grav;
  grav.torque = OperatingTorque::gravity;
  CHECK((linearize_at(v, g, 0.0, grav).u_star - gq).norm() <= 1e-9 * gq.norm());
  LinearizationOptions zero;
  zero.torque = OperatingTorque::zero;
  CHECK(linearize_at(v, g, 0.0, zero).u_star.norm() == 0.0);
  // Later instants: the sign-flipped inverse dynamics of the sampled gait (backward differences).
  LinearModel th6 = linearize_at(v, g, 0.6, th);
  VectorXd qdd6 = (th6.x_star.tail(5) - linearize_at(v, g, 0.5, th).x_star.tail(5)) / 0.1, tau(5);
  v.inverse_dynamics(th6.x_star.data(), th6.x_star.data() + 5, qdd6.data(), nullptr, tau.data());
  CHECK((th6.u_star + tau).norm() <= 1e-9 * tau.norm());
}

TEST_CASE("reduced model: with zero passive torque A, B are the actuated block of the free plant's linearization") {
  auto g = right_gait();
  for (int vi = 0; vi < leines().num_variants; ++vi) {
    const Variant& fv = leines().variants[vi];
    if (fv.kind != VariantKind::free || std::string(fv.phase) != "right_ssp") continue;
    CAPTURE(fv.name);
    const Variant& full = find_variant(leines(), fv.phase);
    for (double t : {0.0, 0.4}) {
      LinearModel red = linearize_reduced_at(fv, full, g, t);
      REQUIRE(red.A.rows() == 8);
      REQUIRE(red.B.cols() == 4);
      // The free variant's own full-order plant about the same state and actuated torques.
      LinearModel pl = linearize(fv, linearize_at(full, g, t).x_star, red.u_star);
      const int n = 5, na = 4;
      MatrixXd Ablk(2 * na, 2 * na), Bblk(2 * na, na);
      for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 2; ++c)
          for (int i = 0; i < na; ++i)
            for (int j = 0; j < na; ++j)
              Ablk(r * na + i, c * na + j) = pl.A(r * n + fv.input_coordinates[i], c * n + fv.input_coordinates[j]);
      for (int i = 0; i < na; ++i) Bblk.row(na + i) = pl.B.row(n + fv.input_coordinates[i]), Bblk.row(i).setZero();
      CHECK((red.A - Ablk).norm() <= 1e-9 * Ablk.norm());
      CHECK((red.B - Bblk).norm() <= 1e-9 * Bblk.norm());
      // The thesis torque keeps u* = −g on the passive joint too: the design point differs.
      LinearizationOptions th = thesis::linearization_options();
      LinearModel red_th = linearize_reduced_at(fv, full, g, 0.0, th);
      VectorXd q0(5), g0(5);
      q0 << 0.6632, -0.6632, 0, 0, -0.6632;
      full.gravity(q0.data(), nullptr, g0.data());
      CHECK((red_th.tau_star + g0).norm() <= 1e-9 * g0.norm());  // −g on every joint, passive included
      // Against the full model's actuated block at that point, computed here independently.
      VectorXd x0(10);
      x0 << q0, VectorXd::Zero(5);
      LinearModel fl = linearize(full, x0, -g0);
      for (int i = 0; i < na; ++i)
        for (int j = 0; j < na; ++j) {
          CHECK(red_th.A(na + i, j) == doctest::Approx(fl.A(n + fv.input_coordinates[i], fv.input_coordinates[j])));
          CHECK(red_th.B(na + i, j) == doctest::Approx(fl.B(n + fv.input_coordinates[i], fv.input_coordinates[j])));
        }
    }
  }
}

TEST_CASE("bad input: wrong sizes, the thesis torque off the step grid, unknown names") {
  const Variant& v = find_variant(leines(), "right_ssp");
  auto g = right_gait();
  CHECK_THROWS_AS(linearize(v, VectorXd::Zero(9), VectorXd::Zero(5)), InvalidArgument);
  CHECK_THROWS_AS(linearize(v, VectorXd::Zero(10), VectorXd::Zero(4)), InvalidArgument);
  LinearizationOptions th = thesis::linearization_options();
  CHECK_THROWS_AS(linearize_at(v, g, 0.05, th), InvalidArgument);
  CHECK_THROWS_AS(linearize_at(v, g, 1.5), InvalidArgument);
  CHECK_THROWS_AS(parse_operating_torque("sideways"), InvalidArgument);
  CHECK(parse_operating_torque("thesis") == OperatingTorque::thesis);
  // A left-SSP variant needs a gait that names its joints.
  CHECK_THROWS_AS(linearize_at(find_variant(leines(), "left_ssp"), g, 0.0), InvalidArgument);
  CHECK_NOTHROW(linearize_at(find_variant(leines(), "left_ssp"), gait::Gait(thesis::left_ssp_conditions(), 0.9), 0.0));
  CHECK_THROWS_AS(find_variant(leines(), "right_ssp_free_nose"), InvalidArgument);
}
