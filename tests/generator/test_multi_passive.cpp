// Passive sets of two joints: D_uu is a 2×2 matrix, factored numerically in the kernel.
#include <doctest/doctest.h>

#include <random>
#include <string>

#include <Eigen/Dense>

#include "leines2010-multi-free/registry.h"
#include "leines2010-multi-locked/registry.h"

using bipedlqr::generated::Variant;
using bipedlqr::generated::VariantKind;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

namespace {
const Variant& find(const bipedlqr::generated::Model& m, const std::string& name) {
  for (int i = 0; i < m.num_variants; ++i)
    if (name == m.variants[i].name) return m.variants[i];
  FAIL("no variant " << name);
  throw 0;
}
Vec rnd(std::mt19937& rng, int n, double s) {
  std::uniform_real_distribution<double> u(-s, s);
  Vec v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}
}  // namespace

TEST_CASE("two free joints: the reduced model matches the full model with both torques zero") {
  const auto& m = bipedlqr::generated::leines2010_multi_free::model();
  REQUIRE(m.num_variants == 4);
  std::mt19937 rng(31);
  for (const char* name : {"right_ssp_free_left_knee_right_hip", "left_ssp_free_left_knee_right_hip"}) {
    const Variant& v = find(m, name);
    CAPTURE(v.name);
    REQUIRE(v.num_passive == 2);
    REQUIRE(v.num_u == 3);
    for (int trial = 0; trial < 100; ++trial) {
      Vec q = rnd(rng, 5, 1.5), qd = rnd(rng, 5, 2.0), u = rnd(rng, 3, 40.0), qdd(5);
      v.forward_dynamics(q.data(), qd.data(), u.data(), nullptr, qdd.data());
      RowMat Db(3, 3), s1(9, 3), s2(3, 3), s3(3, 3);
      Vec bb(3);
      v.reduced_model(q.data(), qd.data(), nullptr, Db.data(), bb.data(), s1.data(), s2.data(), s3.data());
      Vec a = Db.ldlt().solve(u - bb), full(3);
      for (int k = 0; k < 3; ++k) full[k] = qdd[v.input_coordinates[k]];
      REQUIRE((a - full).norm() <= 1e-9 * std::max(1.0, full.norm()));
    }
  }
}

TEST_CASE("two locked joints: the 3-DOF model is the full model with both joints held") {
  const auto& m = bipedlqr::generated::leines2010_multi_locked::model();
  std::mt19937 rng(32);
  const Variant& full = find(m, "right_ssp");
  const Variant& v = find(m, "right_ssp_locked_left_knee_right_hip");
  REQUIRE(v.num_q == 3);
  REQUIRE(v.num_p == 2);
  int j1 = -1, j2 = -1;
  for (int i = 0; i < 5; ++i) {
    if (std::string(full.coordinate_names[i]) == "left_knee") j1 = i;
    if (std::string(full.coordinate_names[i]) == "right_hip") j2 = i;
  }
  REQUIRE(j1 >= 0);
  REQUIRE(j2 >= 0);
  for (int trial = 0; trial < 100; ++trial) {
    Vec q = rnd(rng, 5, 1.5), qd = rnd(rng, 5, 2.0), tau = rnd(rng, 5, 40.0);
    qd[j1] = qd[j2] = 0;
    // The lock angles in the variant's parameter order.
    double p[2];
    for (int k = 0; k < 2; ++k) p[k] = std::string(v.param_names[k]) == "lock:left_knee" ? q[j1] : q[j2];
    RowMat D(5, 5);
    Vec b(5);
    full.mass_matrix(q.data(), nullptr, D.data());
    full.bias(q.data(), qd.data(), nullptr, b.data());
    Mat K = Mat::Zero(7, 7);
    K.topLeftCorner(5, 5) = D;
    K(j1, 5) = K(j2, 6) = -1;
    K(5, j1) = K(6, j2) = 1;
    Vec rhs = Vec::Zero(7);
    rhs.head(5) = tau - b;
    Vec sol = K.fullPivLu().solve(rhs);
    Vec ql(3), qdl(3), ul(3), expect(3), got(3);
    for (int i = 0, k = 0; i < 5; ++i) {
      if (i == j1 || i == j2) continue;
      ql[k] = q[i], qdl[k] = qd[i], ul[k] = tau[i], expect[k] = sol[i];
      ++k;
    }
    v.forward_dynamics(ql.data(), qdl.data(), ul.data(), p, got.data());
    REQUIRE((got - expect).norm() <= 1e-9 * std::max(1.0, expect.norm()));
  }
}
