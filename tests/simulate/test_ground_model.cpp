// The compliant ground: its force law (statics, damping that never pulls, friction that opposes
// sliding), the points it acts on and their generalized force, its Jacobians against differences,
// a free swing shank that it holds up, the integrators' agreement with the contact active, the
// touchdown event on it, and bad parameters.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "runtime/experiment/experiment.h"
#include "runtime/preset/thesis.h"
#include "runtime/simulate/ground_model.h"
#include "runtime/simulate/integrator.h"
#include "runtime/simulate/simulate.h"

using namespace bipedlqr;
using Eigen::Vector2d;
using Eigen::VectorXd;

namespace {

const Model& leines() { return find_model("leines2010"); }
const Variant& right_ssp() { return find_variant(leines(), "right_ssp"); }

// The thesis' experiment (γ = 1e-7) with the physical operating torque; `free_knee`: the left knee
// without a motor from t = 0 (the plant right_ssp_free_left_knee).
ExperimentSpec experiment(bool free_knee, bool compliant) {
  ExperimentSpec s = thesis::experiment();
  s.torque = OperatingTorque::inverse_dynamics;
  if (free_knee) s.faults.push_back({0.0, FaultKind::free, "left_knee", {}});
  if (compliant) s.ground = CompliantGround{};
  return s;
}

// The deepest point of the phase's (every point's y, stance foot included: it stays at 0) over the
// run's samples, m below y = 0 (0 when none is below).
double deepest(const SimulationResult& r) {
  const Variant& v = right_ssp();
  std::vector<double> P(2 * static_cast<std::size_t>(v.num_points)), E(4 * static_cast<std::size_t>(v.num_links));
  double low = 0;
  for (int k = 0; k < r.trajectory.num_samples(); ++k) {
    const VectorXd x = r.trajectory.state.row(k).transpose();
    v.joint_positions(x.data(), nullptr, P.data());
    v.link_endpoints(x.data(), nullptr, E.data());
    for (std::size_t i = 1; i < P.size(); i += 2) low = std::min(low, P[i]);
    for (std::size_t i = 1; i < E.size(); i += 2) low = std::min(low, E[i]);
  }
  return -low;
}

double swing_height(const VectorXd& x) {
  const Variant& v = right_ssp();
  std::vector<double> P(2 * static_cast<std::size_t>(v.num_points));
  v.joint_positions(x.data(), nullptr, P.data());
  return P.back();
}

// The total mass and gravity of the default model: its weight W = m g.
double weight() {
  const Variant& v = right_ssp();
  return v.total_mass(nullptr) * 9.81;
}

}  // namespace

TEST_CASE("compliant ground: a mass pressed into it rests where its weight is the spring's force") {
  const CompliantGround g;
  // A point mass m on the ground, m ÿ = −m g + F_n(y, ẏ), from rest at y = 0: it settles at the
  // depth m g / k (the damper dies out at rest), with W = 755 N: 7.5 mm.
  const double m = right_ssp().total_mass(nullptr), grav = 9.81;
  OdeSystem sys;
  sys.n = 2;
  sys.rhs = [&](double, const double* x, double* dx) {
    const PointContactForce f = compliant_contact_force(g, {0.0, x[0]}, {0.0, x[1]});
    dx[0] = x[1], dx[1] = -grav + f.force.y() / m;
  };
  sys.jacobian = [&](double, const double* x, double* J, double* dfdt) {
    const PointContactForce f = compliant_contact_force(g, {0.0, x[0]}, {0.0, x[1]});
    J[0] = 0, J[1] = 1;
    J[2] = (f.force.y() > 0 ? -g.stiffness : 0.0) / m, J[3] = f.d_velocity(1, 1) / m;
    if (dfdt) dfdt[0] = dfdt[1] = 0;
  };
  double x[2] = {0.0, 0.0};
  IntegratorOptions o;
  o.rtol = 1e-10, o.atol = 1e-13;
  REQUIRE(integrate(sys, 0, 5, x, o, [](double, const double*) { return true; }).ok);
  const double depth = m * grav / g.stiffness;
  CHECK(depth == doctest::Approx(7.55e-3).epsilon(1e-3));
  CHECK(-x[0] == doctest::Approx(depth).epsilon(1e-6));
  CHECK(std::abs(x[1]) < 1e-9);
  // The statics of the law itself: at rest at that depth its force is the weight, exactly k d.
  const PointContactForce rest = compliant_contact_force(g, {0.3, -depth}, {0, 0});
  CHECK(rest.in_contact);
  CHECK(rest.force.y() == doctest::Approx(m * grav).epsilon(1e-12));
  CHECK(rest.force.x() == 0.0);
}

TEST_CASE("compliant ground: no force above it, no pull into it, friction against the sliding") {
  const CompliantGround g;
  // Above or on the ground: nothing, whatever the velocity.
  for (double y : {0.0, 1e-12, 0.2})
    for (double vy : {-3.0, 0.0, 3.0}) {
      const PointContactForce f = compliant_contact_force(g, {0.1, y}, {1.0, vy});
      CHECK_FALSE(f.in_contact);
      CHECK(f.force.isZero(0));
    }
  // Below it: F_n = max(0, k d + c ḋ) ≥ 0 over depths and rates, zero (not negative) when the point
  // withdraws faster than the spring expands.
  for (double d : {1e-6, 1e-4, 1e-3, 1e-2})
    for (double vy : {-50.0, -1.0, -0.1, 0.0, 0.1, 1.0, 50.0}) {
      const PointContactForce f = compliant_contact_force(g, {0, -d}, {0.4, vy});
      CHECK(f.in_contact);
      CHECK(f.force.y() >= 0.0);
      CHECK(f.force.y() == doctest::Approx(std::max(0.0, g.stiffness * d - g.damping * vy)).epsilon(1e-12));
    }
  const PointContactForce leaving = compliant_contact_force(g, {0, -1e-3}, {0, 1.0});  // k d = 100 < c ḋ = 1000
  CHECK(leaving.force.isZero(0));
  CHECK(leaving.d_velocity.isZero(0));
  // Friction opposes the sliding: F_t v_x < 0, up to μ F_n once |v_x| ≫ v_s, viscous below.
  for (double vx : {-2.0, -0.05, -1e-3, 1e-3, 0.05, 2.0}) {
    const PointContactForce f = compliant_contact_force(g, {0, -2e-3}, {vx, 0});
    CHECK(f.force.x() * vx < 0);
    CHECK(std::abs(f.force.x()) <= g.friction * f.force.y());
    if (std::abs(vx) >= 10 * g.slip_velocity)
      CHECK(std::abs(f.force.x()) == doctest::Approx(g.friction * f.force.y()).epsilon(1e-7));
  }
  CHECK(compliant_contact_force(g, {0, -2e-3}, {0, 0}).force.x() == 0.0);
  // ∂F/∂v against central differences of the law.
  const Vector2d p(0.1, -3e-3), v(0.004, -0.05);
  const PointContactForce f = compliant_contact_force(g, p, v);
  for (int c = 0; c < 2; ++c) {
    const double h = 1e-7;
    Vector2d vp = v, vm = v;
    vp[c] += h, vm[c] -= h;
    const Vector2d diff = (compliant_contact_force(g, p, vp).force - compliant_contact_force(g, p, vm).force) / (2 * h);
    for (int r = 0; r < 2; ++r)
      CHECK(f.d_velocity(r, c) == doctest::Approx(diff[r]).epsilon(1e-6).scale(std::abs(f.d_velocity(0, 0))));
  }
}

TEST_CASE("compliant ground: each point once, the stance foot excluded; τ_c = J_sᵀ F on the swing foot") {
  CompliantContact contact(right_ssp(), CompliantGround{});
  // right_ankle (the stance foot at the origin) is not a point of the contact; the two hips are one
  // point; the link ends at joints are those joints; the torso's upper end is a point of its own.
  CHECK(contact.point_names() ==
        std::vector<std::string>{"right_knee", "right_hip", "left_knee", "left_ankle", "torso upper end"});
  // A pose with the swing foot alone below the ground: the generalized force is J_sᵀ F with the
  // generated swing-foot Jacobian (the differences' J_p to 1e-9).
  const Variant& v = right_ssp();
  const gait::Gait g(thesis::right_ssp_conditions(), thesis::kSspDuration);
  VectorXd x = VectorXd::Zero(10);
  const VectorXd q0 = g.position(0.3);
  for (int i = 0; i < 5; ++i) x[i] = q0[g.joint_index(v.coordinate_names[i])];
  x[2] += 0.04;  // the left hip swings the foot down into the ground
  x.tail(5) << 0.3, -0.2, 0.5, 0.1, -0.4;
  REQUIRE(swing_height(x) < -1e-3);
  std::vector<double> tau(5), dtau(25), Js(10);
  const CompliantContact::Totals t = contact.generalized_force(x.data(), x.data() + 5, tau.data(), dtau.data());
  CHECK(t.points_in_contact == 1);
  v.swing_foot_jacobian(x.data(), nullptr, Js.data());
  Vector2d vel(0, 0);
  for (int i = 0; i < 5; ++i) vel.x() += Js[i] * x[5 + i], vel.y() += Js[5 + i] * x[5 + i];
  std::vector<double> P(12);
  v.joint_positions(x.data(), nullptr, P.data());
  const PointContactForce f = compliant_contact_force(CompliantGround{}, {P[10], P[11]}, vel);
  CHECK((t.force - f.force).norm() <= 1e-9 * f.force.norm());
  for (int i = 0; i < 5; ++i)
    CHECK(tau[static_cast<std::size_t>(i)] ==
          doctest::Approx(Js[i] * f.force.x() + Js[5 + i] * f.force.y()).epsilon(1e-9).scale(f.force.norm()));
  // ∂τ_c/∂q̇ against central differences of τ_c over q̇.
  std::vector<double> tp(5), tm(5);
  for (int j = 0; j < 5; ++j) {
    VectorXd xp = x, xm = x;
    const double h = 1e-7;
    xp[5 + j] += h, xm[5 + j] -= h;
    contact.generalized_force(xp.data(), xp.data() + 5, tp.data());
    contact.generalized_force(xm.data(), xm.data() + 5, tm.data());
    for (int i = 0; i < 5; ++i)
      CHECK(dtau[static_cast<std::size_t>(i * 5 + j)] ==
            doctest::Approx((tp[i] - tm[i]) / (2 * h)).epsilon(1e-5).scale(std::abs(dtau[0]) + 1));
  }
  // Above the ground: nothing.
  x[2] -= 0.2;
  REQUIRE(swing_height(x) > 0);
  CHECK(contact.generalized_force(x.data(), x.data() + 5, tau.data()).points_in_contact == 0);
  for (double a : tau) CHECK(a == 0.0);
}

TEST_CASE("compliant ground: the contact's Jacobian against differences of its accelerations") {
  CompliantContact contact(right_ssp(), CompliantGround{});
  const gait::Gait g(thesis::right_ssp_conditions(), thesis::kSspDuration);
  const Variant& full = right_ssp();
  VectorXd x = VectorXd::Zero(10);
  const VectorXd q0 = g.position(0.3);
  for (int i = 0; i < 5; ++i) x[i] = q0[g.joint_index(full.coordinate_names[i])];
  x[2] += 0.04;
  x.tail(5) << 0.3, -0.2, 0.5, 0.1, -0.4;
  // The full plant, and the plant with the right hip locked at its angle (4 coordinates).
  for (const char* name : {"right_ssp", "right_ssp_locked_right_hip"}) {
    INFO(std::string(name));
    const Variant& plant = find_variant(leines(), name);
    const int np = plant.num_q, nx = 2 * np;
    const double lock = x[1];
    ContactDynamics cd(contact, plant, lock);
    VectorXd xp(nx);
    for (int c = 0; c < np; ++c)
      for (int k = 0; k < 5; ++k)
        if (std::string(plant.coordinate_names[c]) == full.coordinate_names[k]) xp[c] = x[k], xp[np + c] = x[5 + k];
    std::vector<double> ac(static_cast<std::size_t>(np)), J(static_cast<std::size_t>(nx * nx), 0.0);
    REQUIRE(cd.acceleration(xp.data(), ac.data()).points_in_contact == 1);
    cd.add_jacobian(xp.data(), J.data());
    std::vector<double> ap(ac.size()), am(ac.size());
    double scale = 0;
    for (double a : J) scale = std::max(scale, std::abs(a));
    for (int j = 0; j < nx; ++j) {
      VectorXd a = xp, b = xp;
      const double h = 1e-7;
      a[j] += h, b[j] -= h;
      cd.acceleration(a.data(), ap.data());
      cd.acceleration(b.data(), am.data());
      for (int i = 0; i < np; ++i) {
        CHECK(J[static_cast<std::size_t>(i * nx + j)] == 0.0);  // the q rows: q̇' = q̇ is not the contact's
        CHECK(J[static_cast<std::size_t>((np + i) * nx + j)] ==
              doctest::Approx((ap[i] - am[i]) / (2 * h)).epsilon(1e-5).scale(scale));
      }
    }
  }
}

TEST_CASE("compliant ground: a free swing shank that falls through the rigid ground rests on it") {
  // The left knee without a motor from t = 0: on the permeable ground the free shank swings down
  // through it (5 cm); the compliant ground holds it up. Its foot carries at most the shank's
  // weight (a free knee passes no torque: the thigh presses it down only along the shank, whose
  // foot point slides), so it sinks at most m_shank g / k = 4.38 · 9.81 / 1e5 = 0.43 mm; no point
  // may sink as deep as the whole weight would press one, W / k = 7.5 mm.
  const ExperimentResult rigid = run_experiment(experiment(true, false));
  const ExperimentResult soft = run_experiment(experiment(true, true));
  REQUIRE(rigid.sim.completed);
  REQUIRE(soft.sim.completed);
  CHECK(rigid.sim.plant_variants.front() == "right_ssp_free_left_knee");
  const double k = CompliantGround{}.stiffness;
  CHECK(deepest(rigid.sim) > 0.02);
  CHECK(deepest(soft.sim) < 4.38 * 9.81 / k);
  CHECK(deepest(soft.sim) < weight() / k);
  CHECK(deepest(soft.sim) > 0);  // it does touch: the contact acts
  std::printf("free left knee: deepest point %.2f mm below the ground (rigid), %.3f mm (compliant)\n",
              deepest(rigid.sim) * 1e3, deepest(soft.sim) * 1e3);
}

TEST_CASE("compliant ground: the integrators agree with the contact active") {
  // The full plant drags its swing foot along the ground in the step's first half (up to 1.4 kN in
  // the second) and the free shank rests on it: both runs have the contact acting over most of the SSP.
  for (bool free_knee : {false, true}) {
    INFO("free knee: ", free_knee);
    auto end_state = [&](IntegratorKind kind, double rtol, double atol) {
      ExperimentSpec s = experiment(free_knee, true);
      s.integrator.kind = kind, s.integrator.rtol = rtol, s.integrator.atol = atol;
      const ExperimentResult r = run_experiment(s);
      REQUIRE(r.sim.completed);
      const metrics::Trajectory& tr = r.sim.trajectory;
      return VectorXd(tr.state.row(tr.num_samples() - 1).transpose());
    };
    const VectorXd rodas = end_state(IntegratorKind::rodas, 1e-9, 1e-11);
    const VectorXd bdf = end_state(IntegratorKind::bdf, 1e-10, 1e-12);
    const VectorXd dopri = end_state(IntegratorKind::dopri5, 1e-10, 1e-12);
    const VectorXd rodas_default = end_state(IntegratorKind::rodas, 1e-6, 1e-8);
    // Measured: 2e-11 … 4e-9 at the tight tolerances, 8e-9 … 2e-7 for rodas at its default.
    CHECK((rodas - dopri).cwiseAbs().maxCoeff() <= 1e-7);
    CHECK((bdf - dopri).cwiseAbs().maxCoeff() <= 1e-7);
    CHECK((rodas_default - dopri).cwiseAbs().maxCoeff() <= 1e-5);
  }
}

TEST_CASE("compliant ground: the swing foot scuffs on it and touches down by the event") {
  const ExperimentSpec soft = experiment(false, true);
  const gait::Gait g(soft.gait, soft.ssp);
  const ControllerDesign c = run_experiment(soft).designs.front().controller;
  SimulationOptions o = thesis::simulation_options();
  o.touchdown = TouchdownEvent{};
  const SimulationResult r0 = simulate(leines(), "right_ssp", g, {{0.0, c}}, {}, o);
  o.ground = CompliantGround{};
  const SimulationResult r1 = simulate(leines(), "right_ssp", g, {{0.0, c}}, {}, o);
  REQUIRE(r0.touchdown.has_value());
  REQUIRE(r1.touchdown.has_value());
  // The ground held the dragged foot (12.8 mm deep on the permeable ground) to a few mm, and the
  // event still fires where the foot arrives at y = 0 from above.
  CHECK(deepest(r0) > 0.012);
  CHECK(deepest(r1) < 0.5 * deepest(r0));
  CHECK(std::abs(swing_height(r1.touchdown->x)) < 1e-9);
  CHECK(r1.touchdown->time >= o.touchdown->min_fraction * o.duration);
  const int last = r1.trajectory.num_samples() - 1;
  CHECK(swing_height(r1.trajectory.state.row(last - 1).transpose()) > 0);
}

TEST_CASE("compliant ground: bad parameters are refused naming them") {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  for (double bad : {0.0, -1.0, inf, nan}) {
    for (int which = 0; which < 4; ++which) {
      CompliantGround g;
      (which == 0 ? g.stiffness : which == 1 ? g.damping : which == 2 ? g.friction : g.slip_velocity) = bad;
      INFO("parameter ", which, " = ", bad);
      CHECK_THROWS_AS(check_compliant_ground(g, "test"), InvalidArgument);
      CHECK_THROWS_AS(CompliantContact(right_ssp(), g), InvalidArgument);
      ExperimentSpec s = experiment(false, true);
      s.ground = g;
      CHECK_THROWS_AS(run_experiment(s), InvalidArgument);
    }
  }
  CompliantGround g;
  g.damping = -5;
  try {
    check_compliant_ground(g, "simulate");
    FAIL("no throw");
  } catch (const InvalidArgument& e) {
    CHECK(std::string(e.what()) == "simulate: the compliant ground's damping must be finite and > 0 (got -5 N·s/m)");
  }
  CHECK(parse_ground_kind("compliant") == GroundKind::compliant);
  CHECK_THROWS_WITH_AS(parse_ground_kind("bouncy", "--ground"), "--ground: 'bouncy' is not one of rigid, compliant",
                       InvalidArgument);
}
