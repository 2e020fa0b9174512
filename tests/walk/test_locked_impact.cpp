// The impact map of a locked variant (impact_map with a Model): the locked joint stays locked
// through the impact, checked against an independent computation on the full model — the same
// impact with the lock as a third constraint, q̇_j⁺ = 0, on the full variant's own D_e and E — and
// relabelled into the new phase's variant with the same joint locked.
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <string>

#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "runtime/model/model_registry.h"
#include "runtime/walk/impact.h"

using namespace bipedlqr;
using Vec = Eigen::VectorXd;

namespace {

int index_of(const Variant& v, const std::string& name) {
  for (int i = 0; i < v.num_q; ++i)
    if (name == v.coordinate_names[i]) return i;
  return -1;
}

}  // namespace

TEST_CASE("locked impact: the full model's impact with the lock as a constraint, relabelled with the lock kept") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-0.4, 0.4), rate(-1.5, 1.5);
  int checked = 0;
  for (const Model* m : models()) {
    for (int vi = 0; vi < m->num_variants; ++vi) {
      const Variant& v = m->variants[vi];
      if (v.kind != VariantKind::locked || v.num_passive != 1 || v.num_p != 1) continue;
      const Variant& full = find_variant(*m, v.phase);
      if (!full.touchdown_phase) continue;
      const Variant& next_full = find_variant(*m, full.touchdown_phase);
      const std::string joint = v.passive_names[0];
      const int j = index_of(full, joint), j_next = index_of(next_full, joint);
      if (j_next < 0) {
        // The stance ankle: not a joint of the next phase, refused.
        const double lock = 0.1;
        CHECK_THROWS_AS(impact_map(*m, v, Vec::Zero(v.num_q), Vec::Zero(v.num_q), &lock), InvalidArgument);
        continue;
      }
      INFO(std::string(v.name));
      const int n = full.num_q, nl = v.num_q;
      for (int trial = 0; trial < 5; ++trial) {
        Vec ql(nl), qdl(nl);
        for (int c = 0; c < nl; ++c) ql[c] = angle(rng), qdl[c] = rate(rng);
        const double lock = angle(rng);
        const ImpactResult r = impact_map(*m, v, ql, qdl, &lock);
        // The same state on the full model, the locked joint at its angle and at rest.
        Vec q(n), qd(n);
        for (int i = 0; i < n; ++i) {
          const int c = index_of(v, full.coordinate_names[i]);
          q[i] = i == j ? lock : ql[c], qd[i] = i == j ? 0.0 : qdl[c];
        }
        const Eigen::MatrixXd De = extended_mass_matrix(full, q);
        const Eigen::MatrixXd E = swing_foot_extended_jacobian(full, q);
        Eigen::MatrixXd C = Eigen::MatrixXd::Zero(3, n + 2);
        C.topRows(2) = E;
        C(2, j) = 1;
        // [D_e −Cᵀ; C 0] [q̇_e⁺; F] = [D_e q̇_e⁻; 0], solved as one dense system.
        Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + 5, n + 5);
        K.topLeftCorner(n + 2, n + 2) = De;
        K.topRightCorner(n + 2, 3) = -C.transpose();
        K.bottomLeftCorner(3, n + 2) = C;
        Vec rhs = Vec::Zero(n + 5), qde = Vec::Zero(n + 2);
        qde.head(n) = qd;
        rhs.head(n + 2) = De * qde;
        const Vec sol = K.fullPivLu().solve(rhs);
        const Vec qd_plus_full = sol.head(n);
        CHECK(std::abs(qd_plus_full[j]) < 1e-12);
        CHECK((sol.segment(n + 2, 2) - r.impulse).cwiseAbs().maxCoeff() < 1e-9 * (1 + r.impulse.norm()));
        CHECK(r.kinetic_energy_after <= r.kinetic_energy_before + 1e-12);
        // Relabelled with the phase's R: the new locked variant's coordinates and the lock angle.
        const Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> R(
            full.touchdown_relabel, n, n);
        const Vec q_to = R.cast<double>() * q, qd_to = R.cast<double>() * qd_plus_full;
        REQUIRE(r.lock_angle.has_value());
        CHECK(std::abs(*r.lock_angle - q_to[j_next]) < 1e-14);
        CHECK(std::abs(std::abs(*r.lock_angle) - std::abs(lock)) < 1e-14);  // a joint between the feet: ± itself
        CHECK(r.phase == full.touchdown_phase);
        const Variant& next = find_variant(*m, r.variant);
        CHECK(next.kind == VariantKind::locked);
        CHECK(std::string(next.passive_names[0]) == joint);
        REQUIRE(r.q_plus.size() == next.num_q);
        for (int c = 0; c < next.num_q; ++c) {
          const int i = index_of(next_full, next.coordinate_names[c]);
          CHECK(std::abs(r.q_plus[c] - q_to[i]) < 1e-14);
          CHECK(std::abs(r.qd_plus[c] - qd_to[i]) < 1e-9 * (1 + qd_to.cwiseAbs().maxCoeff()));
        }
        // Energy: the new locked variant's own kinetic energy at (q⁺, q̇⁺) with its lock angle.
        const double lock_next = *r.lock_angle;
        CHECK(next.kinetic_energy(r.q_plus.data(), r.qd_plus.data(), &lock_next) ==
              doctest::Approx(r.kinetic_energy_after).epsilon(1e-12));
        ++checked;
      }
    }
  }
  MESSAGE(checked << " locked impacts checked");
  CHECK(checked > 0);
}

TEST_CASE("locked impact: a full or free variant goes through the plain impact map") {
  const Model& m = find_model("leines2010");
  const Variant& v = find_variant(m, "right_ssp_free_left_knee");
  Vec q = Vec::Constant(v.num_q, 0.1), qd = Vec::Constant(v.num_q, -0.3);
  const ImpactResult a = impact_map(m, v, q, qd), b = impact_map(v, q, qd);
  CHECK((a.qd_plus - b.qd_plus).cwiseAbs().maxCoeff() == 0.0);
  CHECK(a.variant == "left_ssp");
  CHECK_FALSE(a.lock_angle.has_value());
}
