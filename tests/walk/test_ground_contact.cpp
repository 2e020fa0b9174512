// The ground contact of a support phase (runtime/walk/ground_contact.h) on every variant of every
// compiled model: held at rest the stance foot carries the weight m g (m and g from the link table,
// not the kernels) and no tangential force; in motion the reaction is m times the centre of mass's
// acceleration, taken from second differences of center_of_mass along an RK4 trajectory (not from
// com_jacobian), plus the weight; the generated gravity vector is m g J_c,yᵀ; the deepest point below
// the ground in poses built from the link table's lengths; and the checks at the boundary.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "generator/model/link_table.h"
#include "runtime/common/error.h"
#include "runtime/model/model_registry.h"
#include "runtime/walk/ground_contact.h"

using bipedlqr::Model;
using bipedlqr::Variant;
using bipedlqr::VariantKind;
using Vec = Eigen::VectorXd;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

namespace {

struct Case {
  const Model* model;
  bipedlqr::gen::LinkTable table;
  double mass = 0;  ///< kg, the links' masses summed
};

std::vector<Case> cases() {
  std::vector<Case> out;
  for (const Model* m : bipedlqr::models()) {
    Case c{m, bipedlqr::gen::read_link_table(std::string(MODELS_DIR) + "/" + m->name + ".toml")};
    for (const auto& l : c.table.links) c.mass += l.mass;
    out.push_back(c);
  }
  return out;
}

Vec random_vec(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vec v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

// The run-time parameters of a variant: every compiled one is a lock angle.
std::vector<double> params(const Variant& v) {
  for (int i = 0; i < v.num_p; ++i) REQUIRE(std::string(v.param_names[i]).rfind("lock:", 0) == 0);
  return std::vector<double>(static_cast<size_t>(v.num_p), 0.3);
}

Vec gravity_vector(const Variant& v, const Vec& q, const double* p) {
  Vec g(v.num_q);
  v.gravity(q.data(), p, g.data());
  return g;
}
RowMat com_jacobian(const Variant& v, const Vec& q, const double* p) {
  RowMat J(2, v.num_q);
  v.com_jacobian(q.data(), p, J.data());
  return J;
}
Vec qdd_of(const Variant& v, const Vec& q, const Vec& qd, const Vec& u, const double* p) {
  Vec a(v.num_q);
  v.forward_dynamics(q.data(), qd.data(), u.data(), p, a.data());
  return a;
}
Eigen::Vector2d com(const Variant& v, const Vec& q, const double* p) {
  Eigen::Vector2d c;
  v.center_of_mass(q.data(), p, c.data());
  return c;
}

// x = (q, q̇) after `duration` (negative: backwards) of the dynamics with the constant torque u, by
// RK4 in `steps` steps.
Vec rk4(const Variant& v, const Vec& x0, const Vec& u, const double* p, double duration, int steps) {
  const int n = v.num_q;
  auto f = [&](const Vec& x) {
    Vec d(2 * n);
    d.head(n) = x.tail(n);
    d.tail(n) = qdd_of(v, x.head(n), x.tail(n), u, p);
    return d;
  };
  const double h = duration / steps;
  Vec x = x0;
  for (int k = 0; k < steps; ++k) {
    const Vec k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
    x += (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const bipedlqr::InvalidArgument& e) {
    return e.what();
  }
  return "(no InvalidArgument)";
}

}  // namespace

TEST_CASE("ground contact: the generated gravity vector is m g J_c,yᵀ, and gravity_acceleration is the table's g") {
  std::mt19937 rng(1601);
  const std::vector<Case> all = cases();
  REQUIRE(all.size() >= 3);
  for (const Case& c : all) {
    double worst_model = 0, worst_g = 0;
    for (int vi = 0; vi < c.model->num_variants; ++vi) {
      const Variant& v = c.model->variants[vi];
      const std::string name = v.name;
      CAPTURE(name);
      const std::vector<double> pv = params(v);
      const double* p = v.num_p ? pv.data() : nullptr;
      const double m = v.total_mass(p), g = c.table.gravity;
      CHECK(m == doctest::Approx(c.mass).epsilon(1e-14));
      double worst = 0;
      for (int trial = 0; trial < 20; ++trial) {
        const Vec q = random_vec(rng, v.num_q, 1.5);
        const Vec gq = gravity_vector(v, q, p);
        const Vec Jy = com_jacobian(v, q, p).row(1).transpose();
        worst = std::max(worst, (gq - m * g * Jy).norm() / (m * g * std::max(1e-3, Jy.norm())));
      }
      CHECK(worst <= 1e-13);
      const double ga = bipedlqr::gravity_acceleration(v, p);
      CHECK(std::abs(ga - g) <= 1e-13 * g);
      worst_model = std::max(worst_model, worst);
      worst_g = std::max(worst_g, std::abs(ga - g));
    }
    MESSAGE(std::string(c.model->name) << ", every variant: |g(q) - m g J_c,y| / (m g |J_c,y|) <= " << worst_model
                                       << ", |gravity_acceleration - g_table| <= " << worst_g << " m/s²");
  }
}

TEST_CASE("ground contact: held at rest in any pose the stance foot carries the weight and no tangential force") {
  // q̇ = 0 and u = g(q) on every coordinate (variants whose inputs drive every coordinate: full and
  // locked), so q̈ = 0 and F = m J_c·0 + m g ŷ exactly up to rounding, on random poses and the home
  // pose (every link vertical, where J_c,y = 0 and g could not be read off the pose itself).
  std::mt19937 rng(1602);
  for (const Case& c : cases()) {
    const double weight = c.mass * c.table.gravity;
    double worst_qdd_model = 0, worst_force_model = 0;
    for (int vi = 0; vi < c.model->num_variants; ++vi) {
      const Variant& v = c.model->variants[vi];
      if (v.num_u != v.num_q) continue;
      const std::string name = v.name;
      CAPTURE(name);
      const int n = v.num_q;
      const std::vector<double> pv = params(v);
      const double* p = v.num_p ? pv.data() : nullptr;
      const double grav = bipedlqr::gravity_acceleration(v, p);
      double worst_qdd = 0, worst_normal = 0, worst_tangential = 0;
      for (int trial = 0; trial < 12; ++trial) {
        const Vec q = trial == 0 ? Vec::Zero(n) : random_vec(rng, n, 1.0);
        const Vec zero = Vec::Zero(n), gq = gravity_vector(v, q, p);
        Vec u(v.num_u);
        for (int i = 0; i < v.num_u; ++i) u[i] = gq[v.input_coordinates[i]];
        const Vec qdd = qdd_of(v, q, zero, u, p);
        worst_qdd = std::max(worst_qdd, qdd.norm());
        if (trial == 0 && v.kind == VariantKind::full) CHECK(com_jacobian(v, q, p).row(1).norm() <= 1e-15);
        const bipedlqr::StanceReaction r = bipedlqr::stance_reaction(v, q.data(), zero.data(), qdd.data(), p, grav);
        worst_normal = std::max(worst_normal, std::abs(r.force.y() - weight) / weight);
        worst_tangential = std::max(worst_tangential, std::abs(r.force.x()) / weight);
        CHECK_FALSE(r.lifts);
        CHECK(r.friction_ratio == doctest::Approx(std::abs(r.force.x()) / r.force.y()));
        // The overload that derives g gives the same force.
        const bipedlqr::StanceReaction r2 = bipedlqr::stance_reaction(v, q.data(), zero.data(), qdd.data(), p);
        CHECK((r2.force - r.force).norm() <= 1e-12 * weight);
      }
      CHECK(worst_qdd <= 1e-10);
      CHECK(worst_normal <= 1e-12);
      CHECK(worst_tangential <= 1e-12);
      worst_qdd_model = std::max(worst_qdd_model, worst_qdd);
      worst_force_model = std::max({worst_force_model, worst_normal, worst_tangential});
    }
    MESSAGE(std::string(c.model->name) << ", full and locked variants: |q̈| <= " << worst_qdd_model
                                       << " rad/s², |F - m g ŷ| / m g <= " << worst_force_model);
  }
}

TEST_CASE("ground contact: in motion the reaction is m times the centre of mass's acceleration plus the weight") {
  // A random state, lightly driven (u = g(q₀) + up to ±20 N·m, held; on free variants the passive
  // joint swings, with |q̈| up to ~10³ rad/s²). The trajectory through it is integrated by RK4 (10
  // steps each way, its error far below the differences'), and the CoM's acceleration a taken from
  // it twice, each Richardson-extrapolated from the steps h and h/2 (an O(h⁴) truncation, 16× less
  // per halving), h on the motion's time scale 1/√|q̈|∞:
  //  - the central difference of the CoM's velocity J_c(q(t)) q̇(t) over t ± h, h = min(5e-4 s,
  //    0.003/√|q̈|∞): rounding ε |v| / h is negligible, so F must match m a + m g ŷ to 1e-9 of
  //    max(m g, m |a|) (F's own J̇_c q̇ difference, fourth order, is good to ~1e-12 of s² L);
  //  - independent of com_jacobian, the second difference of center_of_mass over t ± h, h = min(1e-3 s,
  //    0.01/√|q̈|∞): rounding ~8 ε |c| / h² dominates (5e-9 of the weight at h = 1e-3), so 3e-8
  //    (measured ≤ 7e-9).
  // It also checks that J̇_c q̇ matters in these states, i.e. that dropping it would fail.
  std::mt19937 rng(1603);
  for (const Case& c : cases()) {
    const double weight = c.mass * c.table.gravity;
    double worst_v_model = 0, worst_c_model = 0, least_jdot_model = std::numeric_limits<double>::infinity();
    for (int vi = 0; vi < c.model->num_variants; ++vi) {
      const Variant& v = c.model->variants[vi];
      const std::string name = v.name;
      CAPTURE(name);
      const int n = v.num_q;
      const std::vector<double> pv = params(v);
      const double* p = v.num_p ? pv.data() : nullptr;
      const double grav = bipedlqr::gravity_acceleration(v, p);
      double worst_v = 0, worst_c = 0, least_jdot = std::numeric_limits<double>::infinity();
      for (int trial = 0; trial < 8; ++trial) {
        const Vec q = random_vec(rng, n, 0.8), qd = random_vec(rng, n, 2.5);
        const Vec gq = gravity_vector(v, q, p);
        Vec u = random_vec(rng, v.num_u, 20.0);
        for (int i = 0; i < v.num_u; ++i) u[i] += gq[v.input_coordinates[i]];
        Vec x(2 * n);
        x << q, qd;
        const Vec qdd = qdd_of(v, q, qd, u, p);
        const double rate = std::sqrt(qdd.lpNorm<Eigen::Infinity>());
        auto from_velocity = [&](double h) -> Eigen::Vector2d {
          const Vec xp = rk4(v, x, u, p, h, 10), xm = rk4(v, x, u, p, -h, 10);
          return (com_jacobian(v, xp.head(n), p) * xp.tail(n) - com_jacobian(v, xm.head(n), p) * xm.tail(n)) / (2 * h);
        };
        auto from_position = [&](double h) -> Eigen::Vector2d {
          const Vec xp = rk4(v, x, u, p, h, 10), xm = rk4(v, x, u, p, -h, 10);
          return (com(v, xp.head(n), p) - 2 * com(v, q, p) + com(v, xm.head(n), p)) / (h * h);
        };
        const double hv = std::min(5e-4, 0.003 / rate), hc = std::min(1e-3, 0.01 / rate);
        const Eigen::Vector2d av = (4 * from_velocity(hv / 2) - from_velocity(hv)) / 3;
        const Eigen::Vector2d ac = (4 * from_position(hc / 2) - from_position(hc)) / 3;
        const bipedlqr::StanceReaction r = bipedlqr::stance_reaction(v, q.data(), qd.data(), qdd.data(), p, grav);
        const Eigen::Vector2d w(0, weight);
        const double scale = std::max(weight, c.mass * av.norm());
        worst_v = std::max(worst_v, (r.force - (c.mass * av + w)).norm() / scale);
        worst_c = std::max(worst_c, (r.force - (c.mass * ac + w)).norm() / scale);
        const Eigen::Vector2d without_jdot = c.mass * (com_jacobian(v, q, p) * qdd) + w;
        least_jdot = std::min(least_jdot, (without_jdot - (c.mass * av + w)).norm() / scale);
      }
      CHECK(worst_v <= 1e-9);
      CHECK(worst_c <= 3e-8);
      CHECK(least_jdot >= 1e-4);
      worst_v_model = std::max(worst_v_model, worst_v);
      worst_c_model = std::max(worst_c_model, worst_c);
      least_jdot_model = std::min(least_jdot_model, least_jdot);
    }
    MESSAGE(std::string(c.model->name) << ": |F - (m a + m g ŷ)| / max(m g, m |a|) over every variant <= "
                                       << worst_v_model << " (a from J_c q̇), <= " << worst_c_model
                                       << " (a from center_of_mass); without m J̇_c q̇ >= " << least_jdot_model);
  }
}

TEST_CASE("ground contact: friction ratio and a foot that would lift") {
  const Model& m = bipedlqr::find_model("leines2010");
  const Variant& v = bipedlqr::find_variant(m, "right_ssp");
  const int n = v.num_q;
  const double grav = bipedlqr::gravity_acceleration(v), mass = v.total_mass(nullptr);
  const Vec q = Vec::Constant(n, 0.3), zero = Vec::Zero(n);
  const RowMat J = com_jacobian(v, q, nullptr);
  // q̈ with J_c q̈ = (a_x, a_y) (least norm), at rest: F = m (a_x, a_y + g).
  const auto with_acceleration = [&](double ax, double ay) {
    const Vec qdd = J.transpose() * (J * J.transpose()).ldlt().solve(Eigen::Vector2d(ax, ay));
    return bipedlqr::stance_reaction(v, q.data(), zero.data(), qdd.data(), nullptr, grav);
  };
  const bipedlqr::StanceReaction push = with_acceleration(-3.0, 1.0);
  CHECK(push.force.x() == doctest::Approx(-3.0 * mass).epsilon(1e-12));
  CHECK(push.force.y() == doctest::Approx((1.0 + grav) * mass).epsilon(1e-12));
  CHECK(push.friction_ratio == doctest::Approx(3.0 / (1.0 + grav)).epsilon(1e-12));
  CHECK_FALSE(push.lifts);
  const bipedlqr::StanceReaction fall = with_acceleration(1.0, -2 * grav);  // the CoM falls faster than g
  CHECK(fall.force.y() == doctest::Approx(-grav * mass).epsilon(1e-12));
  CHECK(fall.lifts);
  CHECK(std::isinf(fall.friction_ratio));
}

TEST_CASE("ground penetration: a swing foot below the ground, the torso's end below it, nothing below") {
  // Poses built by joint names from the link table (every full variant): relative angles measured
  // outward from the stance foot, so a link's absolute angle is the sum of the coordinates from the
  // stance foot to it and 0 is vertical (the home pose).
  for (const Case& c : cases()) {
    const auto& t = c.table;
    auto link = [&](const std::string& name) -> const bipedlqr::gen::Link& {
      return t.links.at(static_cast<size_t>(t.link_index(name)));
    };
    for (int vi = 0; vi < c.model->num_variants; ++vi) {
      const Variant& v = c.model->variants[vi];
      if (v.kind != VariantKind::full) continue;
      const std::string name = v.name;
      CAPTURE(name);
      const int n = v.num_q;
      const bool right = t.feet[0].name + "_ssp" == v.phase;
      const bipedlqr::gen::Foot& stance = t.feet[right ? 0 : 1];
      const bipedlqr::gen::Foot& swing = t.feet[right ? 1 : 0];
      REQUIRE((stance.name + "_ssp" == v.phase && !stance.at && !swing.at));
      const auto& st_shank = link(stance.link);
      const auto& st_thigh = link(st_shank.parent);
      const auto& sw_shank = link(swing.link);
      const auto& sw_thigh = link(sw_shank.parent);
      const auto& trunk = link(st_thigh.parent);
      REQUIRE(sw_thigh.parent == trunk.name);
      auto coordinate = [&](const std::string& name) {
        for (int i = 0; i < n; ++i)
          if (name == v.coordinate_names[i]) return i;
        FAIL("no coordinate " << name);
        return -1;
      };
      const int ankle = coordinate(stance.ankle), st_knee = coordinate(st_shank.joint),
                st_hip = coordinate(st_thigh.joint), sw_hip = coordinate(sw_thigh.joint),
                sw_knee = coordinate(sw_shank.joint);
      // The stance knee bent by β, the torso and the swing leg vertical: the hip is lowered and the
      // straight swing leg reaches below the ground.
      const double beta = 0.5;
      Vec q = Vec::Zero(n);
      q[st_knee] = beta;
      q[st_hip] = -beta;
      bipedlqr::GroundPenetration g = bipedlqr::ground_penetration(v, q.data());
      CHECK(g.point == swing.ankle);
      CHECK(g.point == v.point_names[v.num_points - 1]);
      CHECK(g.depth ==
            doctest::Approx(sw_thigh.length + sw_shank.length - st_shank.length - st_thigh.length * std::cos(beta))
                .epsilon(1e-12));
      CHECK(g.depth > 0.03);
      // The same with the swing leg folded up along the torso, the torso pointing down (absolute
      // angle π) from a hip lowered enough: its upper end, no joint, is the deepest point.
      const double fold = 1.2;
      q.setZero();
      q[st_knee] = fold;
      q[st_hip] = M_PI - fold;
      const double torso_depth = trunk.length - st_shank.length - st_thigh.length * std::cos(fold);
      if (torso_depth > 0.02) {
        g = bipedlqr::ground_penetration(v, q.data());
        CHECK(g.point == trunk.name + " upper end");
        CHECK(g.depth == doctest::Approx(torso_depth).epsilon(1e-12));
      } else {
        MESSAGE(std::string(c.model->name) << ": the torso is too short to reach the ground from the folded pose");
      }
      // Standing straight with the swing knee bent: everything above the ground.
      q.setZero();
      q[sw_knee] = 0.6;
      q[sw_hip] = 0.2;
      g = bipedlqr::ground_penetration(v, q.data());
      CHECK(g.point.empty());
      CHECK(g.depth == 0);
      // Tilted at the ankle with the swing leg straight and lifted: the swing foot comes back up.
      q.setZero();
      q[ankle] = 0.3;
      q[sw_hip] = 0.4;
      CHECK(bipedlqr::ground_penetration(v, q.data()).point.empty());
    }
  }
}

TEST_CASE("ground penetration: random poses, the lowest of the joints and link ends off the stance foot") {
  std::mt19937 rng(1604);
  for (const Case& c : cases())
    for (int vi = 0; vi < c.model->num_variants; ++vi) {
      const Variant& v = c.model->variants[vi];
      const std::string name = v.name;
      CAPTURE(name);
      const std::vector<double> pv = params(v);
      const double* p = v.num_p ? pv.data() : nullptr;
      int below = 0;
      for (int trial = 0; trial < 40; ++trial) {
        const Vec q = random_vec(rng, v.num_q, 1.2);
        Vec P(2 * v.num_points), E(4 * v.num_links);
        v.joint_positions(q.data(), p, P.data());
        v.link_endpoints(q.data(), p, E.data());
        double lowest = 0;
        for (int i = 0; i < v.num_points; ++i)
          if (P[2 * i] != 0 || P[2 * i + 1] != 0) lowest = std::min(lowest, P[2 * i + 1]);
        for (int e = 0; e < 2 * v.num_links; ++e)
          if (E[2 * e] != 0 || E[2 * e + 1] != 0) lowest = std::min(lowest, E[2 * e + 1]);
        const bipedlqr::GroundPenetration g = bipedlqr::ground_penetration(v, q.data(), p);
        CHECK(std::abs(g.depth + lowest) <= 1e-12);
        if (lowest == 0) {
          CHECK(g.point.empty());
          continue;
        }
        ++below;
        // The named point is at that depth.
        double y = std::numeric_limits<double>::quiet_NaN();
        for (int i = 0; i < v.num_points; ++i)
          if (g.point == v.point_names[i]) y = P[2 * i + 1];
        for (int l = 0; l < v.num_links; ++l) {
          if (g.point == std::string(v.link_names[l]) + " upper end") y = E[4 * l + 1];
          if (g.point == std::string(v.link_names[l]) + " lower end") y = E[4 * l + 3];
        }
        CHECK(std::abs(y + g.depth) <= 1e-12);
      }
      CHECK(below >= 5);
    }
}

TEST_CASE("ground contact: null, missing and non-finite input refused, naming it") {
  const Model& m = bipedlqr::find_model("leines2010");
  const Variant& v = bipedlqr::find_variant(m, "right_ssp");
  const Variant& locked = bipedlqr::find_variant(m, "right_ssp_locked_left_knee");
  const int n = v.num_q, nl = locked.num_q;
  const Vec z = Vec::Zero(n), zl = Vec::Zero(nl);
  Vec bad = Vec::Zero(n);
  bad[2] = std::numeric_limits<double>::quiet_NaN();
  const double lock = 0.2, bad_lock = std::numeric_limits<double>::infinity();
  using bipedlqr::ground_penetration;
  using bipedlqr::stance_reaction;
  auto has = [](const std::string& message, const std::string& what) {
    CAPTURE(message);
    CHECK(message.find(what) != std::string::npos);
  };
  has(message_of([&] { stance_reaction(v, nullptr, z.data(), z.data()); }), "stance_reaction: q is null");
  has(message_of([&] { stance_reaction(v, z.data(), nullptr, z.data()); }), "qd is null");
  has(message_of([&] { stance_reaction(v, z.data(), z.data(), nullptr, nullptr, 9.81); }), "qdd is null");
  has(message_of([&] { stance_reaction(v, bad.data(), z.data(), z.data()); }), "q[2] is not finite");
  has(message_of([&] { stance_reaction(v, z.data(), bad.data(), z.data()); }), "qd[2] is not finite");
  has(message_of([&] { stance_reaction(v, z.data(), z.data(), bad.data(), nullptr, 9.81); }), "qdd[2] is not finite");
  has(message_of([&] { stance_reaction(v, z.data(), z.data(), z.data(), nullptr, NAN); }), "gravity is not finite");
  has(message_of([&] { stance_reaction(locked, zl.data(), zl.data(), zl.data()); }), "run-time parameters p");
  has(message_of([&] { stance_reaction(locked, zl.data(), zl.data(), zl.data(), &bad_lock); }), "p[0] is not finite");
  has(message_of([&] { bipedlqr::gravity_acceleration(locked); }), "gravity_acceleration");
  has(message_of([&] { ground_penetration(v, nullptr); }), "ground_penetration: q is null");
  has(message_of([&] { ground_penetration(v, bad.data()); }), "q[2] is not finite");
  has(message_of([&] { ground_penetration(locked, zl.data()); }), "run-time parameters p");
  // The same calls with good input go through.
  CHECK_NOTHROW(stance_reaction(locked, zl.data(), zl.data(), zl.data(), &lock));
  CHECK_NOTHROW(ground_penetration(locked, zl.data(), &lock));
  CHECK_NOTHROW(stance_reaction(v, z.data(), z.data(), z.data()));
}
