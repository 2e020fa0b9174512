// Identities and cross-checks of the generated full-model kernels of every model and both phases.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "five-link-walker/registry.h"
#include "generator/model/link_table.h"
#include "leines2010-anatomical/registry.h"
#include "leines2010/registry.h"
#include "reference_model.h"
#include "tree10-free/registry.h"

using bipedlqr::generated::Model;
using bipedlqr::generated::Variant;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

namespace {

struct Case {
  const Model* model;
  std::string toml;
  bool mirrored = true;  ///< left and right are mirror images (the walkers; not tree10)
};

std::vector<Case> cases() {
  return {{&bipedlqr::generated::leines2010::model(), MODELS_DIR "/leines2010.toml"},
          {&bipedlqr::generated::leines2010_anatomical::model(), MODELS_DIR "/leines2010-anatomical.toml"},
          {&bipedlqr::generated::five_link_walker::model(), MODELS_DIR "/five-link-walker.toml"},
          {&bipedlqr::generated::tree10_free::model(), DATA_DIR "/tree10.toml", false}};
}

const Variant& find(const Model& m, const std::string& name) {
  for (int i = 0; i < m.num_variants; ++i)
    if (name == m.variants[i].name) return m.variants[i];
  FAIL("no variant " << name << " in " << m.name);
  throw 0;
}

std::vector<const Variant*> full_variants(const Model& m) {
  std::vector<const Variant*> v;
  for (int i = 0; i < m.num_variants; ++i)
    if (m.variants[i].kind == bipedlqr::generated::VariantKind::full) v.push_back(&m.variants[i]);
  return v;
}

Vec random_vec(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vec v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

Mat mass(const Variant& v, const Vec& q) {
  Mat D(v.num_q, v.num_q);
  std::vector<double> d(v.num_q * v.num_q);
  v.mass_matrix(q.data(), nullptr, d.data());
  for (int i = 0; i < v.num_q; ++i)
    for (int j = 0; j < v.num_q; ++j) D(i, j) = d[i * v.num_q + j];
  return D;
}

Vec bias(const Variant& v, const Vec& q, const Vec& qd) {
  Vec b(v.num_q);
  v.bias(q.data(), qd.data(), nullptr, b.data());
  return b;
}

Vec grav(const Variant& v, const Vec& q) {
  Vec g(v.num_q);
  v.gravity(q.data(), nullptr, g.data());
  return g;
}

Vec fd(const Variant& v, const Vec& q, const Vec& qd, const Vec& u) {
  Vec a(v.num_q);
  v.forward_dynamics(q.data(), qd.data(), u.data(), nullptr, a.data());
  return a;
}

double rel(const Mat& a, const Mat& b) { return (a - b).norm() / std::max(1.0, b.norm()); }

std::vector<std::string> names(const char* const* n, int k) { return std::vector<std::string>(n, n + k); }

int stance_of(const bipedlqr::gen::LinkTable& t, const Variant& v) {
  return std::string(v.phase) == t.feet[0].name + "_ssp" ? 0 : 1;
}

}  // namespace

TEST_CASE("every model has a full variant per support phase with consistent sizes") {
  for (const Case& c : cases()) {
    auto fv = full_variants(*c.model);
    REQUIRE(fv.size() == 2);
    const int links = static_cast<int>(bipedlqr::gen::read_link_table(c.toml).links.size());
    for (const Variant* v : fv) {
      CHECK(v->num_q == links);
      CHECK(v->num_u == links);
      CHECK(v->num_p == 0);
      CHECK(v->num_points == links + 1);  // the coordinates' joints and the swing ankle
      CHECK(v->num_links == links);
    }
  }
}

TEST_CASE("D is symmetric positive definite at 1000 random states") {
  std::mt19937 rng(1);
  for (const Case& c : cases())
    for (const Variant* v : full_variants(*c.model))
      for (int trial = 0; trial < 1000; ++trial) {
        Vec q = random_vec(rng, v->num_q, M_PI);
        Mat D = mass(*v, q);
        REQUIRE((D - D.transpose()).norm() <= 1e-14 * D.norm());
        Eigen::SelfAdjointEigenSolver<Mat> es(D);
        REQUIRE(es.eigenvalues().minCoeff() > 0);
      }
}

TEST_CASE("Ddot - 2C is skew-symmetric, with Ddot from the generated dD/dq") {
  std::mt19937 rng(2);
  for (const Case& c : cases())
    for (const Variant* v : full_variants(*c.model))
      for (int trial = 0; trial < 200; ++trial) {
        const int n = v->num_q;
        Vec q = random_vec(rng, n, M_PI), qd = random_vec(rng, n, 3.0);
        std::vector<double> dD(n * n * n), C(n * n);
        v->mass_matrix_partials(q.data(), nullptr, dD.data());
        v->coriolis_matrix(q.data(), qd.data(), nullptr, C.data());
        Mat N(n, n);
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) {
            double Dd = 0;
            for (int k = 0; k < n; ++k) Dd += dD[k * n * n + i * n + j] * qd[k];
            N(i, j) = Dd - 2 * C[i * n + j];
          }
        REQUIRE((N + N.transpose()).norm() <= 1e-12 * std::max(1.0, N.norm()));
        // C q̇ + g equals the bias kernel.
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> Cm(C.data(), n, n);
        REQUIRE(rel(Cm * qd + grav(*v, q), bias(*v, q, qd)) <= 1e-13);
      }
}

TEST_CASE("generated D, C qd and g agree with an independent numeric model (both phases, every model)") {
  std::mt19937 rng(3);
  for (const Case& c : cases()) {
    auto table = bipedlqr::gen::read_link_table(c.toml);
    for (const Variant* v : full_variants(*c.model)) {
      CAPTURE(c.model->name);
      CAPTURE(v->name);
      const int n = v->num_q;
      reference::PlanarTree ref(table, stance_of(table, *v), names(v->coordinate_names, n));
      double worst_D = 0, worst_b = 0, worst_g = 0;
      for (int trial = 0; trial < 200; ++trial) {
        Vec q = random_vec(rng, n, M_PI), qd = random_vec(rng, n, 3.0);
        auto Dr = ref.mass_matrix(q.data());
        Mat Dref = Eigen::Map<Mat>(Dr.data(), n, n);  // symmetric: storage order irrelevant
        auto gr = ref.gravity(q.data());
        auto cr = ref.coriolis_times_qd(q.data(), qd.data());
        Vec gref = Eigen::Map<Vec>(gr.data(), n), cref = Eigen::Map<Vec>(cr.data(), n);
        worst_D = std::max(worst_D, rel(mass(*v, q), Dref));
        worst_g = std::max(worst_g, rel(grav(*v, q), gref));
        worst_b = std::max(worst_b, rel(bias(*v, q, qd), cref + gref));
      }
      CHECK(worst_D <= 1e-9);
      CHECK(worst_g <= 1e-9);
      CHECK(worst_b <= 1e-9);
    }
  }
}

TEST_CASE("dynamics_jacobian agrees with central finite differences of forward_dynamics") {
  std::mt19937 rng(4);
  for (const Case& c : cases())
    for (const Variant* v : full_variants(*c.model))
      for (int trial = 0; trial < 20; ++trial) {
        const int n = v->num_q, m = v->num_u, nx = 2 * n;
        Vec q = random_vec(rng, n, 1.0), qd = random_vec(rng, n, 1.0), u = random_vec(rng, m, 50.0);
        std::vector<double> A(nx * nx), B(nx * m);
        v->dynamics_jacobian(q.data(), qd.data(), u.data(), nullptr, A.data(), B.data());
        Mat Afd = Mat::Zero(nx, nx), Bfd = Mat::Zero(nx, m);
        const double h = 1e-6;
        for (int k = 0; k < nx; ++k) {
          Vec qp = q, qm = q, qdp = qd, qdm = qd;
          if (k < n)
            qp[k] += h, qm[k] -= h;
          else
            qdp[k - n] += h, qdm[k - n] -= h;
          Vec dqdd = (fd(*v, qp, qdp, u) - fd(*v, qm, qdm, u)) / (2 * h);
          Afd.block(n, k, n, 1) = dqdd;
        }
        Afd.block(0, n, n, n) = Mat::Identity(n, n);
        for (int k = 0; k < m; ++k) {
          Vec up = u, um = u;
          up[k] += h, um[k] -= h;
          Bfd.block(n, k, n, 1) = (fd(*v, q, qd, up) - fd(*v, q, qd, um)) / (2 * h);
        }
        Mat Ag = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(A.data(), nx, nx);
        Mat Bg = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(B.data(), nx, m);
        REQUIRE(rel(Ag, Afd) <= 1e-6);
        REQUIRE(rel(Bg, Bfd) <= 1e-6);
      }
}

TEST_CASE("with u = 0 a fine RK4 integration over 1 s conserves energy to 1e-6") {
  for (const Case& c : cases())
    for (const Variant* v : full_variants(*c.model)) {
      const int n = v->num_q;
      Vec q(n), qd = Vec::Zero(n), u = Vec::Zero(v->num_u);
      // A moderate pose with some velocity: every link tilted a little.
      for (int i = 0; i < n; ++i) q[i] = 0.1 * (i + 1) * (i % 2 ? -1 : 1), qd[i] = 0.2 * (i % 3 - 1);
      auto energy = [&](const Vec& a, const Vec& ad) {
        return v->kinetic_energy(a.data(), ad.data(), nullptr) + v->potential_energy(a.data(), nullptr);
      };
      const double E0 = energy(q, qd);
      const double dt = 1e-4;
      for (int step = 0; step < 10000; ++step) {
        auto f = [&](const Vec& a, const Vec& ad) { return fd(*v, a, ad, u); };
        Vec k1q = qd, k1v = f(q, qd);
        Vec k2q = qd + 0.5 * dt * k1v, k2v = f(q + 0.5 * dt * k1q, qd + 0.5 * dt * k1v);
        Vec k3q = qd + 0.5 * dt * k2v, k3v = f(q + 0.5 * dt * k2q, qd + 0.5 * dt * k2v);
        Vec k4q = qd + dt * k3v, k4v = f(q + dt * k3q, qd + dt * k3v);
        q += dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
        qd += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
      }
      // Relative to the energy's scale: |E0| or the kinetic energy swing, whichever is larger.
      const double scale = std::max({std::abs(E0), v->kinetic_energy(q.data(), qd.data(), nullptr), 1.0});
      CAPTURE(v->name);
      CHECK(std::abs(energy(q, qd) - E0) / scale <= 1e-6);
    }
}

TEST_CASE("the left support phase mirrors the right one under the right/left relabelling") {
  std::mt19937 rng(5);
  auto swap_side = [](std::string s) {
    if (s.rfind("right_", 0) == 0) return "left_" + s.substr(6);
    if (s.rfind("left_", 0) == 0) return "right_" + s.substr(5);
    return s;
  };
  for (const Case& c : cases()) {
    if (!c.mirrored) continue;
    const Variant& R = find(*c.model, "right_ssp");
    const Variant& L = find(*c.model, "left_ssp");
    const int n = R.num_q;
    // Coordinate i of the left phase is the mirror of some coordinate of the right phase.
    std::vector<int> perm(n);
    for (int i = 0; i < n; ++i) {
      std::string want = swap_side(L.coordinate_names[i]);
      perm[i] = -1;
      for (int j = 0; j < n; ++j)
        if (want == R.coordinate_names[j]) perm[i] = j;
      REQUIRE(perm[i] >= 0);
    }
    for (int trial = 0; trial < 100; ++trial) {
      Vec qr = random_vec(rng, n, M_PI), ql(n);
      for (int i = 0; i < n; ++i) ql[i] = qr[perm[i]];
      Mat Dr = mass(R, qr), Dl = mass(L, ql), Dp(n, n);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) Dp(i, j) = Dr(perm[i], perm[j]);
      Vec gr = grav(R, qr), gl = grav(L, ql), gp(n);
      for (int i = 0; i < n; ++i) gp[i] = gr[perm[i]];
      CHECK(rel(Dl, Dp) <= 1e-12);
      CHECK(rel(gl, gp) <= 1e-12);
    }
  }
}
