// The step-to-step transition's kernels and relabelling (generator/dynamics/relabelling.h): the
// swing foot's and the centre of mass's Jacobians against central differences of joint_positions
// and center_of_mass, the total mass against the link table, and the touchdown relabelling (an
// involution up to the phase swap that keeps every joint and link end where it was).
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "five-link-walker/registry.h"
#include "generator/dynamics/relabelling.h"
#include "generator/dynamics/support_phase.h"
#include "generator/model/link_table.h"
#include "leines2010-anatomical/registry.h"
#include "leines2010/registry.h"
#include "tree10-free/registry.h"
#include "tree10-locked/registry.h"

using bipedlqr::generated::Model;
using bipedlqr::generated::Variant;
using bipedlqr::generated::VariantKind;
using Vec = Eigen::VectorXd;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

namespace {

struct Case {
  const Model* model;
  std::string toml;
};

std::vector<Case> cases() {
  return {{&bipedlqr::generated::leines2010::model(), MODELS_DIR "/leines2010.toml"},
          {&bipedlqr::generated::leines2010_anatomical::model(), MODELS_DIR "/leines2010-anatomical.toml"},
          {&bipedlqr::generated::five_link_walker::model(), MODELS_DIR "/five-link-walker.toml"},
          {&bipedlqr::generated::tree10_free::model(), DATA_DIR "/tree10.toml"},
          {&bipedlqr::generated::tree10_locked::model(), DATA_DIR "/tree10.toml"}};
}

const Variant* find(const Model& m, const std::string& name) {
  for (int i = 0; i < m.num_variants; ++i)
    if (name == m.variants[i].name) return &m.variants[i];
  return nullptr;
}

Vec random_vec(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vec v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

Vec points(const Variant& v, const Vec& q, const double* p) {
  Vec P(2 * v.num_points);
  v.joint_positions(q.data(), p, P.data());
  return P;
}
Vec com(const Variant& v, const Vec& q, const double* p) {
  Vec c(2);
  v.center_of_mass(q.data(), p, c.data());
  return c;
}

}  // namespace

TEST_CASE("swing_foot_jacobian and com_jacobian equal central differences, every variant of every model") {
  std::mt19937 rng(151);
  for (const Case& c : cases())
    for (int vi = 0; vi < c.model->num_variants; ++vi) {
      const Variant& v = c.model->variants[vi];
      CAPTURE(v.name);
      REQUIRE(static_cast<bool>(v.swing_foot_jacobian));
      REQUIRE(static_cast<bool>(v.com_jacobian));
      const int n = v.num_q;
      std::vector<double> p(static_cast<size_t>(v.num_p), 0.3);  // the lock angles of a locked variant
      const double* pp = v.num_p ? p.data() : nullptr;
      double worst_s = 0, worst_c = 0;
      for (int trial = 0; trial < 20; ++trial) {
        const Vec q = random_vec(rng, n, 1.5);
        RowMat Js(2, n), Jc(2, n);
        v.swing_foot_jacobian(q.data(), pp, Js.data());
        v.com_jacobian(q.data(), pp, Jc.data());
        const double h = 1e-5;
        for (int k = 0; k < n; ++k) {
          Vec qp = q, qm = q;
          qp[k] += h, qm[k] -= h;
          const Vec ds = (points(v, qp, pp) - points(v, qm, pp)).tail(2) / (2 * h);
          const Vec dc = (com(v, qp, pp) - com(v, qm, pp)) / (2 * h);
          worst_s = std::max(worst_s, (ds - Js.col(k)).cwiseAbs().maxCoeff());
          worst_c = std::max(worst_c, (dc - Jc.col(k)).cwiseAbs().maxCoeff());
        }
      }
      CHECK(worst_s <= 1e-7);
      CHECK(worst_c <= 1e-7);
    }
}

TEST_CASE("total_mass is the link table's sum of link masses, every variant") {
  for (const Case& c : cases()) {
    const bipedlqr::gen::LinkTable table = bipedlqr::gen::read_link_table(c.toml);
    double m = 0;
    for (const auto& L : table.links) m += L.mass;
    for (int vi = 0; vi < c.model->num_variants; ++vi) {
      const Variant& v = c.model->variants[vi];
      CAPTURE(v.name);
      REQUIRE(static_cast<bool>(v.total_mass));
      std::vector<double> p(static_cast<size_t>(v.num_p), 0.3);
      CHECK(v.total_mass(v.num_p ? p.data() : nullptr) == doctest::Approx(m).epsilon(1e-14));
    }
  }
}

TEST_CASE("phase_tree re-roots the table as derive_support_phase does") {
  for (const Case& c : cases()) {
    const bipedlqr::gen::LinkTable table = bipedlqr::gen::read_link_table(c.toml);
    for (int f = 0; f < 2; ++f) {
      CAPTURE(c.toml);
      CAPTURE(f);
      const bipedlqr::gen::SupportPhase ph = bipedlqr::gen::derive_support_phase(table, f);
      const bipedlqr::gen::PhaseTree t = bipedlqr::gen::phase_tree(table, f);
      CHECK(t.coordinates == ph.coordinates);
      // Each coordinate joins the phase link whose inner joint it is to that link's inner link.
      for (const bipedlqr::gen::PhaseLink& pl : ph.links) {
        CHECK(t.outer[pl.joint] == pl.link);
        CHECK(t.inner[pl.joint] == (pl.inner < 0 ? -1 : ph.links[pl.inner].link));
      }
      // Relabelling a phase into itself is the identity.
      const std::vector<int> I = bipedlqr::gen::relabelling(ph, t);
      for (int i = 0; i < ph.n(); ++i)
        for (int j = 0; j < ph.n(); ++j) CHECK(I[i * ph.n() + j] == (i == j ? 1 : 0));
    }
  }
}

TEST_CASE("touchdown relabelling: right → left → right is the identity, and every point stays in the plane") {
  std::mt19937 rng(152);
  for (const Case& c : cases())
    for (int vi = 0; vi < c.model->num_variants; ++vi) {
      const Variant& v = c.model->variants[vi];
      CAPTURE(v.name);
      REQUIRE(v.touchdown_phase);
      CHECK(std::string(v.touchdown_phase) != v.phase);
      if (v.kind == VariantKind::locked) {
        CHECK(!v.touchdown_relabel);
        continue;
      }
      REQUIRE(v.touchdown_relabel);
      const Variant* to = find(*c.model, v.touchdown_phase);  // the full variant of the other phase
      REQUIRE(to);
      REQUIRE(to->touchdown_relabel);
      CHECK(std::string(to->touchdown_phase) == v.phase);
      const int n = v.num_q;
      REQUIRE(to->num_q == n);
      const Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> R(v.touchdown_relabel,
                                                                                                    n, n),
          Rback(to->touchdown_relabel, n, n);
      CHECK((Rback * R - Eigen::MatrixXi::Identity(n, n)).cwiseAbs().maxCoeff() == 0);
      // The new stance ankle's coordinate is the absolute angle of the new stance link.
      for (int trial = 0; trial < 20; ++trial) {
        const Vec q = random_vec(rng, n, 1.5);
        const Vec q_to = R.cast<double>() * q;
        const Vec P = points(v, q, nullptr), P_to = points(*to, q_to, nullptr);
        const Eigen::Vector2d origin = P.tail<2>();        // the new stance foot, old swing foot
        CHECK((P_to.tail<2>() + origin).norm() <= 1e-12);  // the old stance foot, new swing foot, at the old origin
        int matched = 0;
        for (int i = 0; i < v.num_points; ++i)
          for (int j = 0; j < to->num_points; ++j)
            if (std::string(v.point_names[i]) == to->point_names[j]) {
              CAPTURE(v.point_names[i]);
              CHECK((P_to.segment<2>(2 * j) + origin - P.segment<2>(2 * i)).norm() <= 1e-12);
              ++matched;
            }
        CHECK(matched == v.num_points);
        Vec E(4 * v.num_links), E_to(4 * to->num_links);
        v.link_endpoints(q.data(), nullptr, E.data());
        to->link_endpoints(q_to.data(), nullptr, E_to.data());
        for (int l = 0; l < v.num_links; ++l) {
          CAPTURE(v.link_names[l]);
          REQUIRE(std::string(v.link_names[l]) == to->link_names[l]);
          CHECK((E_to.segment<2>(4 * l) + origin - E.segment<2>(4 * l)).norm() <= 1e-12);
          CHECK((E_to.segment<2>(4 * l + 2) + origin - E.segment<2>(4 * l + 2)).norm() <= 1e-12);
        }
      }
    }
}
