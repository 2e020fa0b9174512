// Every passive-joint variant of the default model and of a ten-link tree (tests/generator/data/
// tree10.toml, one free and one locked variant per phase): the reduced under-actuated model, the
// locked model, Jacobians, energy, and the registry's sizes (thesis section 2.3.3).
#include <doctest/doctest.h>

#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "leines2010/registry.h"
#include "tree10-free/registry.h"
#include "tree10-locked/registry.h"

using bipedlqr::generated::Model;
using bipedlqr::generated::Variant;
using bipedlqr::generated::VariantKind;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

namespace {

const auto& model() { return bipedlqr::generated::leines2010::model(); }
// The models whose every variant the identities below are checked on.
std::vector<const Model*> models() {
  return {&model(), &bipedlqr::generated::tree10_free::model(), &bipedlqr::generated::tree10_locked::model()};
}

const Variant& find(const Model& m, const std::string& name) {
  for (int i = 0; i < m.num_variants; ++i)
    if (name == m.variants[i].name) return m.variants[i];
  FAIL("no variant " << name);
  throw 0;
}
const Variant& find(const std::string& name) { return find(model(), name); }

Vec rnd(std::mt19937& rng, int n, double s) {
  std::uniform_real_distribution<double> u(-s, s);
  Vec v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

int index_in(const Variant& v, const std::string& joint) {
  for (int i = 0; i < v.num_q; ++i)
    if (joint == v.coordinate_names[i]) return i;
  return -1;
}

Vec forward(const Variant& v, const Vec& q, const Vec& qd, const Vec& u, const double* p) {
  Vec a(v.num_q);
  v.forward_dynamics(q.data(), qd.data(), u.data(), p, a.data());
  return a;
}

}  // namespace

TEST_CASE("the default build has 22 variants with consistent registry entries") {
  REQUIRE(model().num_variants == 22);
  int full = 0, free = 0, locked = 0;
  for (int i = 0; i < model().num_variants; ++i) {
    const Variant& v = model().variants[i];
    const Variant& phase = find(v.phase);
    if (v.kind == VariantKind::full) {
      ++full;
      CHECK(v.num_u == v.num_q);
      CHECK(!v.reduced_model);
    } else if (v.kind == VariantKind::free) {
      ++free;
      CHECK(v.num_q == phase.num_q);
      CHECK(v.num_u == phase.num_q - 1);
      CHECK(v.num_passive == 1);
      CHECK(static_cast<bool>(v.reduced_model));
      CHECK(index_in(v, v.passive_names[0]) >= 0);
      for (int k = 0; k < v.num_u; ++k) CHECK(std::string(v.passive_names[0]) != v.input_names[k]);
    } else {
      ++locked;
      CHECK(v.num_q == phase.num_q - 1);
      CHECK(v.num_u == v.num_q);
      CHECK(v.num_p == 1);
      CHECK(index_in(v, v.passive_names[0]) < 0);
    }
    for (int k = 0; k < v.num_u; ++k)
      CHECK(std::string(v.input_names[k]) == v.coordinate_names[v.input_coordinates[k]]);
  }
  CHECK(full == 2);
  CHECK(free == 10);
  CHECK(locked == 10);
}

TEST_CASE("reduced model: D̄⁻¹(τ_a − b̄) equals the full model's q̈_a with τ_u = 0, every free variant") {
  std::mt19937 rng(21);
  for (const Model* mp : models())
    for (int vi = 0; vi < mp->num_variants; ++vi) {
      const Variant& v = mp->variants[vi];
      if (v.kind != VariantKind::free) continue;
      CAPTURE(v.name);
      const int n = v.num_q, na = v.num_u;
      double worst = 0, worst_jac = 0;
      for (int trial = 0; trial < 100; ++trial) {
        Vec q = rnd(rng, n, 1.5), qd = rnd(rng, n, 2.0), ua = rnd(rng, na, 40.0);
        Vec qdd = forward(v, q, qd, ua, nullptr);
        RowMat Db(na, na), dDb(na * na, na);
        Vec bb(na);
        RowMat dbq(na, na), dbqd(na, na);
        std::vector<double> dD(na * na * na);
        v.reduced_model(q.data(), qd.data(), nullptr, Db.data(), bb.data(), dD.data(), dbq.data(), dbqd.data());
        Vec qdd_a = Db.ldlt().solve(ua - bb);
        Vec full_a(na);
        for (int k = 0; k < na; ++k) full_a[k] = qdd[v.input_coordinates[k]];
        worst = std::max(worst, (qdd_a - full_a).norm() / std::max(1.0, full_a.norm()));
        // Its Jacobians against central differences in the actuated coordinates.
        if (trial < 10) {
          const double h = 1e-6;
          for (int k = 0; k < na; ++k) {
            int c = v.input_coordinates[k];
            for (int which = 0; which < 2; ++which) {
              Vec qp = q, qm = q, qdp = qd, qdm = qd;
              if (which == 0)
                qp[c] += h, qm[c] -= h;
              else
                qdp[c] += h, qdm[c] -= h;
              RowMat Dp(na, na), Dm(na, na);
              Vec bp(na), bm(na);
              std::vector<double> s1(na * na * na), s2(na * na), s3(na * na);
              v.reduced_model(qp.data(), qdp.data(), nullptr, Dp.data(), bp.data(), s1.data(), s2.data(), s3.data());
              v.reduced_model(qm.data(), qdm.data(), nullptr, Dm.data(), bm.data(), s1.data(), s2.data(), s3.data());
              Vec dbfd = (bp - bm) / (2 * h);
              Vec dban = which == 0 ? Vec(dbq.col(k)) : Vec(dbqd.col(k));
              worst_jac = std::max(worst_jac, (dbfd - dban).norm() / std::max(1.0, dban.norm()));
              if (which == 0) {
                RowMat dDfd = (Dp - Dm) / (2 * h);
                Eigen::Map<RowMat> dDan(dD.data() + k * na * na, na, na);
                worst_jac = std::max(worst_jac, (dDfd - dDan).norm() / std::max(1.0, dDan.norm()));
              }
            }
          }
        }
      }
      CHECK(worst <= 1e-9);
      CHECK(worst_jac <= 1e-6);
    }
}

TEST_CASE("locked model: its accelerations are the full model's constrained to q̈_j = 0, q̇_j = 0") {
  std::mt19937 rng(22);
  for (const Model* mp : models())
    for (int vi = 0; vi < mp->num_variants; ++vi) {
      const Variant& v = mp->variants[vi];
      if (v.kind != VariantKind::locked) continue;
      CAPTURE(v.name);
      const Variant& full = find(*mp, v.phase);
      const int n = full.num_q, j = index_in(full, v.passive_names[0]);
      REQUIRE(j >= 0);
      double worst = 0;
      for (int trial = 0; trial < 100; ++trial) {
        Vec q = rnd(rng, n, 1.5), qd = rnd(rng, n, 2.0), tau = rnd(rng, n, 40.0);
        qd[j] = 0;
        const double lock = q[j];
        // Constrained full model: D q̈ + b = τ + e_j λ, q̈_j = 0.
        RowMat D(n, n);
        Vec b(n);
        full.mass_matrix(q.data(), nullptr, D.data());
        full.bias(q.data(), qd.data(), nullptr, b.data());
        Mat K = Mat::Zero(n + 1, n + 1);
        K.topLeftCorner(n, n) = D;
        K(j, n) = -1;
        K(n, j) = 1;
        Vec rhs = Vec::Zero(n + 1);
        rhs.head(n) = tau - b;
        Vec sol = K.fullPivLu().solve(rhs);
        // The locked model on the remaining coordinates, the same torques on them.
        Vec ql(n - 1), qdl(n - 1), ul(n - 1), expect(n - 1);
        for (int i = 0, k = 0; i < n; ++i) {
          if (i == j) continue;
          REQUIRE(std::string(v.coordinate_names[k]) == full.coordinate_names[i]);
          ql[k] = q[i], qdl[k] = qd[i], ul[k] = tau[i], expect[k] = sol[i];
          ++k;
        }
        Vec got = forward(v, ql, qdl, ul, &lock);
        worst = std::max(worst, (got - expect).norm() / std::max(1.0, expect.norm()));
      }
      CHECK(worst <= 1e-9);
    }
}

TEST_CASE("dynamics_jacobian of every variant agrees with central finite differences") {
  std::mt19937 rng(23);
  for (const Model* mp : models())
    for (int vi = 0; vi < mp->num_variants; ++vi) {
      const Variant& v = mp->variants[vi];
      CAPTURE(v.name);
      const int n = v.num_q, m = v.num_u, nx = 2 * n;
      const double lock = 0.3;
      const double* p = v.num_p ? &lock : nullptr;
      for (int trial = 0; trial < 5; ++trial) {
        Vec q = rnd(rng, n, 1.0), qd = rnd(rng, n, 1.0), u = rnd(rng, m, 30.0);
        RowMat A(nx, nx), B(nx, m);
        v.dynamics_jacobian(q.data(), qd.data(), u.data(), p, A.data(), B.data());
        Mat Afd = Mat::Zero(nx, nx), Bfd = Mat::Zero(nx, m);
        Afd.block(0, n, n, n) = Mat::Identity(n, n);
        const double h = 1e-6;
        for (int k = 0; k < nx; ++k) {
          Vec qp = q, qm = q, qdp = qd, qdm = qd;
          if (k < n)
            qp[k] += h, qm[k] -= h;
          else
            qdp[k - n] += h, qdm[k - n] -= h;
          Afd.block(n, k, n, 1) = (forward(v, qp, qdp, u, p) - forward(v, qm, qdm, u, p)) / (2 * h);
        }
        for (int k = 0; k < m; ++k) {
          Vec up = u, um = u;
          up[k] += h, um[k] -= h;
          Bfd.block(n, k, n, 1) = (forward(v, q, qd, up, p) - forward(v, q, qd, um, p)) / (2 * h);
        }
        CHECK((Mat(A) - Afd).norm() / std::max(1.0, Afd.norm()) <= 1e-6);
        CHECK((Mat(B) - Bfd).norm() / std::max(1.0, Bfd.norm()) <= 1e-6);
      }
    }
}

TEST_CASE("zero torque conserves energy: a free and a locked variant of each phase") {
  for (const char* name : {"right_ssp_free_left_knee", "right_ssp_locked_left_knee", "left_ssp_free_right_knee",
                           "left_ssp_locked_right_knee"}) {
    const Variant& v = find(name);
    CAPTURE(v.name);
    const int n = v.num_q;
    const double lock = -0.6632;
    const double* p = v.num_p ? &lock : nullptr;
    Vec q(n), qd(n), u = Vec::Zero(v.num_u);
    for (int i = 0; i < n; ++i) q[i] = 0.1 * (i + 1) * (i % 2 ? -1 : 1), qd[i] = 0.2 * (i % 3 - 1);
    auto E = [&](const Vec& a, const Vec& ad) {
      return v.kinetic_energy(a.data(), ad.data(), p) + v.potential_energy(a.data(), p);
    };
    const double E0 = E(q, qd), dt = 1e-4;
    for (int s = 0; s < 10000; ++s) {
      auto f = [&](const Vec& a, const Vec& ad) { return forward(v, a, ad, u, p); };
      Vec k1q = qd, k1v = f(q, qd);
      Vec k2q = qd + 0.5 * dt * k1v, k2v = f(q + 0.5 * dt * k1q, qd + 0.5 * dt * k1v);
      Vec k3q = qd + 0.5 * dt * k2v, k3v = f(q + 0.5 * dt * k2q, qd + 0.5 * dt * k2v);
      Vec k4q = qd + dt * k3v, k4v = f(q + dt * k3q, qd + dt * k3v);
      q += dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
      qd += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
    CHECK(std::abs(E(q, qd) - E0) / std::max(std::abs(E0), 1.0) <= 1e-6);
  }
}
