// The impact map at touchdown (runtime/walk/impact.h) on every full and free variant of every
// compiled model: the new stance foot at rest after it (checked by differences of joint_positions,
// not the Jacobian kernel), kinetic energy that never increases and equals the new phase's own
// T(q⁺, q̇⁺), angular momentum about the impact point computed link by link from the link table and
// link_endpoints (not from D) continuous through the impact and the same in the new phase's
// coordinates, an impact that has nothing to stop changing nothing, and the checks at the boundary.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "generator/model/link_table.h"
#include "runtime/common/error.h"
#include "runtime/model/model_registry.h"
#include "runtime/walk/impact.h"

using bipedlqr::ImpactResult;
using bipedlqr::Model;
using bipedlqr::Variant;
using bipedlqr::VariantKind;
using Vec = Eigen::VectorXd;

namespace {

// The variant of the touchdown phase with the same passive joints (the full one for a full variant).
const Variant& touchdown_variant(const Model& m, const Variant& v) {
  const std::string suffix = std::string(v.name).substr(std::string(v.phase).size());
  return bipedlqr::find_variant(m, v.touchdown_phase + suffix);
}

bool has_touchdown_variant(const Model& m, const Variant& v) {
  const std::string name = v.touchdown_phase + std::string(v.name).substr(std::string(v.phase).size());
  for (int i = 0; i < m.num_variants; ++i)
    if (name == m.variants[i].name) return true;
  return false;
}

Vec random_vec(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vec v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

Vec points(const Variant& v, const Vec& q) {
  Vec P(2 * v.num_points);
  v.joint_positions(q.data(), nullptr, P.data());
  return P;
}
Vec endpoints(const Variant& v, const Vec& q) {
  Vec E(4 * v.num_links);
  v.link_endpoints(q.data(), nullptr, E.data());
  return E;
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// The angular momentum (counter-clockwise, kg·m²/s) of the whole biped about `point` (m, in the
// variant's frame) when its stance foot moves at `base` (m/s): Σ m (c − point) × v_c + I ω over the
// links, their centres of mass and rates taken from central differences of link_endpoints along q̇.
double angular_momentum(const Variant& v, const bipedlqr::gen::LinkTable& table, const Vec& q, const Vec& qd,
                        const Eigen::Vector2d& base, const Eigen::Vector2d& point) {
  const double h = 1e-5;
  const Vec E = endpoints(v, q), Ep = endpoints(v, q + h * qd), Em = endpoints(v, q - h * qd);
  double H = 0;
  for (int l = 0; l < v.num_links; ++l) {
    const bipedlqr::gen::Link& L = table.links.at(static_cast<size_t>(table.link_index(v.link_names[l])));
    auto at = [&](const Vec& e) -> Eigen::Vector2d {  // the centre of mass, com from the upper end
      return e.segment<2>(4 * l) + (L.com / L.length) * (e.segment<2>(4 * l + 2) - e.segment<2>(4 * l));
    };
    auto angle = [&](const Vec& e) {  // the absolute angle φ: upper → lower end is (sin φ, −cos φ)
      const Eigen::Vector2d d = e.segment<2>(4 * l + 2) - e.segment<2>(4 * l);
      return std::atan2(d.x(), -d.y());
    };
    const Eigen::Vector2d c = at(E), vc = base + (at(Ep) - at(Em)) / (2 * h);
    const double omega = std::remainder(angle(Ep) - angle(Em), 2 * M_PI) / (2 * h);
    H += L.mass * cross(c - point, vc) + L.inertia * omega;
  }
  return H;
}

struct Case {
  const Model* model;
  bipedlqr::gen::LinkTable table;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  for (const Model* m : bipedlqr::models())
    out.push_back({m, bipedlqr::gen::read_link_table(std::string(MODELS_DIR) + "/" + m->name + ".toml")});
  return out;
}

}  // namespace

TEST_CASE("impact map: the new stance foot stops, energy is lost, angular momentum about it is kept") {
  std::mt19937 rng(1501);
  const std::vector<Case> all = cases();
  REQUIRE(all.size() >= 3);
  for (const Case& c : all)
    for (int vi = 0; vi < c.model->num_variants; ++vi) {
      const Variant& v = c.model->variants[vi];
      if (v.kind == VariantKind::locked) continue;
      CAPTURE(v.name);
      const int n = v.num_q;
      double worst_rest = 0, worst_energy_gain = -1, worst_T = 0, worst_H = 0, worst_H_new = 0;
      for (int trial = 0; trial < 30; ++trial) {
        const Vec q = random_vec(rng, n, 0.8), qd = random_vec(rng, n, 2.0);
        const ImpactResult r = bipedlqr::impact_map(v, q, qd);
        REQUIRE(r.phase == v.touchdown_phase);
        const Vec qdp = r.qd_e_plus.head(n);
        const Eigen::Vector2d base = r.qd_e_plus.tail<2>();
        // The swing foot's velocity after the impact, from differences of joint_positions.
        const double h = 1e-6;
        const Eigen::Vector2d v_swing =
            base + (points(v, q + h * qdp).tail<2>() - points(v, q - h * qdp).tail<2>()) / (2 * h);
        worst_rest = std::max(worst_rest, v_swing.norm() / std::max(1.0, qd.norm()));
        // Kinetic energy: before as the pinned model's, after as the new phase's (its stance foot at rest).
        const double T0 = v.kinetic_energy(q.data(), qd.data(), nullptr);
        worst_T = std::max(worst_T, std::abs(r.kinetic_energy_before - T0) / std::max(1.0, T0));
        worst_energy_gain = std::max(worst_energy_gain, (r.kinetic_energy_after - r.kinetic_energy_before) / T0);
        if (has_touchdown_variant(*c.model, v)) {
          const Variant& to = touchdown_variant(*c.model, v);
          const double T1 = to.kinetic_energy(r.q_plus.data(), r.qd_plus.data(), nullptr);
          worst_T = std::max(worst_T, std::abs(r.kinetic_energy_after - T1) / std::max(1.0, T0));
        }
        // Angular momentum about the impact point, before and after, and after in the new phase
        // (its stance foot, the impact point, at its origin and at rest).
        const double H0 = angular_momentum(v, c.table, q, qd, Eigen::Vector2d::Zero(), r.touchdown_point);
        const double H1 = angular_momentum(v, c.table, q, qdp, base, r.touchdown_point);
        const Variant& to_full = bipedlqr::find_variant(*c.model, v.touchdown_phase);
        const double H2 =
            angular_momentum(to_full, c.table, r.q_plus, r.qd_plus, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
        const double scale = std::max({1.0, std::abs(H0), std::abs(r.impulse.norm())});
        worst_H = std::max(worst_H, std::abs(H1 - H0) / scale);
        worst_H_new = std::max(worst_H_new, std::abs(H2 - H1) / scale);
      }
      CHECK(worst_rest <= 1e-8);
      CHECK(worst_energy_gain <= 1e-12);
      CHECK(worst_T <= 1e-10);
      CHECK(worst_H <= 1e-8);
      CHECK(worst_H_new <= 1e-8);
    }
}

TEST_CASE("impact map: an impact with nothing to stop changes nothing, and a second impact right after neither") {
  std::mt19937 rng(1502);
  for (const Model* m : bipedlqr::models())
    for (int vi = 0; vi < m->num_variants; ++vi) {
      const Variant& v = m->variants[vi];
      if (v.kind == VariantKind::locked) continue;
      CAPTURE(v.name);
      const int n = v.num_q;
      const Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> R(v.touchdown_relabel,
                                                                                                    n, n);
      for (int trial = 0; trial < 10; ++trial) {
        const Vec q = random_vec(rng, n, 0.8);
        // At rest: no impulse, no motion.
        const ImpactResult rest = bipedlqr::impact_map(v, q, Vec::Zero(n));
        CHECK(rest.impulse.norm() == 0);
        CHECK(rest.qd_plus.norm() == 0);
        // A swing foot already at rest (q̇ in the null space of J_s): the impact only relabels.
        Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::RowMajor> Js(2, n);
        v.swing_foot_jacobian(q.data(), nullptr, Js.data());
        const Vec w = random_vec(rng, n, 2.0);
        const Vec qd = w - Js.transpose() * (Js * Js.transpose()).ldlt().solve(Js * w);
        const ImpactResult still = bipedlqr::impact_map(v, q, qd);
        CHECK(still.impulse.norm() <= 1e-10);
        CHECK((still.qd_plus - R.cast<double>() * qd).norm() <= 1e-10 * std::max(1.0, qd.norm()));
        CHECK(still.kinetic_energy_after == doctest::Approx(still.kinetic_energy_before).epsilon(1e-12));
        // After an impact the state satisfies the contact: solving the impact again from q̇_e⁺ gives q̇_e⁺.
        const ImpactResult r = bipedlqr::impact_map(v, q, random_vec(rng, n, 2.0));
        const Eigen::MatrixXd De = bipedlqr::extended_mass_matrix(v, q),
                              E = bipedlqr::swing_foot_extended_jacobian(v, q);
        Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + 4, n + 4);
        K.topLeftCorner(n + 2, n + 2) = De;
        K.topRightCorner(n + 2, 2) = -E.transpose();
        K.bottomLeftCorner(2, n + 2) = E;
        Vec rhs = Vec::Zero(n + 4);
        rhs.head(n + 2) = De * r.qd_e_plus;
        const Vec again = K.partialPivLu().solve(rhs);
        CHECK((again.head(n + 2) - r.qd_e_plus).norm() <= 1e-10 * std::max(1.0, r.qd_e_plus.norm()));
        CHECK(again.tail(2).norm() <= 1e-10 * std::max(1.0, r.impulse.norm()));
        // The relabelling back recovers the pose.
        const Variant& to = bipedlqr::find_variant(*m, v.touchdown_phase);
        const Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> Rb(
            to.touchdown_relabel, n, n);
        CHECK((Rb.cast<double>() * r.q_plus - q).norm() <= 1e-14);
      }
    }
}

TEST_CASE("impact map: D_e is the extended model's mass matrix (its kinetic energy with a moving stance foot)") {
  // ½ q̇_eᵀ D_e q̇_e against Σ ½ m |v_c|² + ½ I ω² from link_endpoints, the stance foot moving.
  std::mt19937 rng(1503);
  for (const Case& c : cases()) {
    const Variant& v = bipedlqr::find_variant(*c.model, c.model->variants[0].phase);
    CAPTURE(v.name);
    const int n = v.num_q;
    for (int trial = 0; trial < 10; ++trial) {
      const Vec q = random_vec(rng, n, 0.8), qd = random_vec(rng, n, 2.0);
      const Eigen::Vector2d base = random_vec(rng, 2, 1.0);
      Vec qde(n + 2);
      qde << qd, base;
      const double T = 0.5 * qde.dot(bipedlqr::extended_mass_matrix(v, q) * qde);
      const double h = 1e-5;
      const Vec E = endpoints(v, q + h * qd), Em = endpoints(v, q - h * qd);
      double T_links = 0;
      for (int l = 0; l < v.num_links; ++l) {
        const auto& L = c.table.links.at(static_cast<size_t>(c.table.link_index(v.link_names[l])));
        auto at = [&](const Vec& e) -> Eigen::Vector2d {
          return e.segment<2>(4 * l) + (L.com / L.length) * (e.segment<2>(4 * l + 2) - e.segment<2>(4 * l));
        };
        auto angle = [&](const Vec& e) {
          const Eigen::Vector2d d = e.segment<2>(4 * l + 2) - e.segment<2>(4 * l);
          return std::atan2(d.x(), -d.y());
        };
        const Eigen::Vector2d vc = base + (at(E) - at(Em)) / (2 * h);
        const double w = std::remainder(angle(E) - angle(Em), 2 * M_PI) / (2 * h);
        T_links += 0.5 * L.mass * vc.squaredNorm() + 0.5 * L.inertia * w * w;
      }
      CHECK(T == doctest::Approx(T_links).epsilon(1e-8));
    }
  }
}

TEST_CASE("impact map: wrong sizes, non-finite values and locked variants are refused") {
  const Model& m = bipedlqr::find_model("leines2010");
  const Variant& v = bipedlqr::find_variant(m, "right_ssp");
  const int n = v.num_q;
  CHECK_THROWS_AS(bipedlqr::impact_map(v, Vec::Zero(n - 1), Vec::Zero(n)), bipedlqr::InvalidArgument);
  CHECK_THROWS_AS(bipedlqr::impact_map(v, Vec::Zero(n), Vec::Zero(n + 1)), bipedlqr::InvalidArgument);
  Vec bad = Vec::Zero(n);
  bad[1] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(bipedlqr::impact_map(v, bad, Vec::Zero(n)), bipedlqr::InvalidArgument);
  CHECK_THROWS_AS(bipedlqr::impact_map(v, Vec::Zero(n), bad), bipedlqr::InvalidArgument);
  const Variant& locked = bipedlqr::find_variant(m, "right_ssp_locked_left_knee");
  const double lock = 0.2;
  CHECK_THROWS_AS(bipedlqr::impact_map(locked, Vec::Zero(locked.num_q), Vec::Zero(locked.num_q), &lock),
                  bipedlqr::InvalidArgument);
  CHECK_THROWS_AS(bipedlqr::impact_map(locked, Vec::Zero(locked.num_q), Vec::Zero(locked.num_q)),
                  bipedlqr::InvalidArgument);  // no p either
}
