// Tests of the long-double CARE residual nres (runtime/riccati/care_residual.h).
#include "runtime/riccati/care_residual.h"

#include <cmath>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "runtime/riccati/care.h"
#include "tests/riccati/care_oracle.h"
#include "tests/riccati/carex.h"
#include "tests/riccati/test_systems.h"

namespace bipedlqr {
namespace {

using testing::load_carex;

TEST_CASE("nres: an exact solution has zero residual (CAREX 1.1, integer X)") {
  REQUIRE_MESSAGE(testing::carex_available(), "CAREX data missing at ", testing::carex_directory());
  const auto c = load_carex("carex-1-1");
  REQUIRE(c.X_exact.has_value());
  CHECK(care_relative_residual(c.A, c.B, c.Q, c.R, *c.X_exact) == 0.0);
  // One unit in the last place of one entry is visible.
  Eigen::MatrixXd X = *c.X_exact;
  X(0, 0) = std::nextafter(X(0, 0), 3.0);
  const double nres = care_relative_residual(c.A, c.B, c.Q, c.R, X);
  CHECK(nres > 0.0);
  CHECK(nres < 1e-15);
}

// gen_carex.c evaluated nres of SB02OD's X with its own long-double code (Gaussian elimination for
// R⁻¹Bᵀ, a different summation order): an independent implementation of the same definition.
TEST_CASE("nres: agrees with the CAREX reference values computed by gen_carex.c") {
  REQUIRE_MESSAGE(testing::carex_available(), "CAREX data missing at ", testing::carex_directory());
  int compared = 0;
  for (const auto& name : testing::carex_case_names()) {
    if (name == "carex-4-4") continue;  // no valid SB02OD solution; 5 MB of JSON
    const auto c = load_carex(name);
    if (!c.sb02od_X) continue;
    CAPTURE(name);
    const double ours = care_relative_residual(c.A, c.B, c.Q, c.R, *c.sb02od_X);
    CHECK(std::abs(ours - c.sb02od_nres) <= 1e-2 * c.sb02od_nres + 1e-19);
    if (c.X_exact) {
      CHECK(care_relative_residual(c.A, c.B, c.Q, c.R, *c.X_exact) <= 1e-14);
    }
    ++compared;
  }
  CHECK(compared == 32);
}

TEST_CASE("nres: with a cross term it is the residual of the equation as written") {
  // AᵀP + PA − (PB + N)R⁻¹(BᵀP + Nᵀ) + Q equals ĀᵀP + PĀ − PBR⁻¹BᵀP + Q̄ with Ā = A − BR⁻¹Nᵀ,
  // Q̄ = Q − NR⁻¹Nᵀ: the residual matrices agree, whatever P.
  Eigen::MatrixXd A(3, 3), B(3, 2), Q(3, 3), R(2, 2), N(3, 2), P(3, 3);
  A << 0.1, 1, 0, -2, -0.3, 0.5, 0.2, 0, -1;
  B << 1, 0, 0.5, 1, 0, 2;
  Q << 4, 1, 0, 1, 3, 0.5, 0, 0.5, 2;
  R << 2, 0.5, 0.5, 1;
  N << 0.3, 0, 0.1, 0.2, 0, 0.4;
  P << 2, 0.3, 0.1, 0.3, 1.5, 0.2, 0.1, 0.2, 1;
  const Eigen::MatrixXd Rinv_Nt = R.llt().solve(N.transpose());
  const Eigen::MatrixXd Abar = A - B * Rinv_Nt, Qbar = Q - N * Rinv_Nt;
  CareResidual residual(3, 2);
  Eigen::MatrixXd with_n(3, 3), reduced(3, 3), K(2, 3);
  residual.evaluate(A, B, Q, R, N, P, &with_n, &K);
  residual.evaluate(Abar, B, Qbar, R, Eigen::MatrixXd(), P, &reduced);
  CHECK((with_n - reduced).norm() <= 1e-13 * with_n.norm());
  CHECK((K - R.llt().solve(B.transpose() * P + N.transpose())).norm() <= 1e-14 * K.norm());
  CHECK(with_n == with_n.transpose());
}

// W = PB + N and F = R⁻¹Wᵀ are stored as exact pairs hi + lo of doubles while every entry lies in
// [2^-1000, DBL_MAX], as 80-bit values otherwise (below 2^-1011 the lo part would lose bits).
// P, Q, R → 2^-1015·(P, Q, R) is exact here (every entry stays a normal double), scales Res, W
// and the norms by 2^-1015 exactly in long double and leaves F and K unchanged: nres and K must
// agree bit for bit, although the scaled W needs the 80-bit copies. Q makes P a solution up to
// rounding, so that nres ≈ 1e-16 resolves the last bits of the long-double terms.
TEST_CASE("nres: an exact power-of-2 scaling leaves nres and K unchanged (pairs and 80-bit path)") {
  Eigen::MatrixXd A(4, 4), B(4, 2), P(4, 4);
  A << 0, 0, 1, 0, 0, 0, 0, 1, 3.1, -1.7, 0, 0, -2.3, 5.9, 0, 0;
  B << 0, 0, 0, 0, 1.3, 2.9, -1.1, 3.7;
  P << 7.3, 2.1, 1.7, -1.3, 2.1, 9.7, 3.1, 2.3, 1.7, 3.1, 6.1, 1.9, -1.3, 2.3, 1.9, 8.3;
  P /= 3;  // entries with full 53-bit mantissas
  const double s = std::ldexp(1.0, -1015);
  for (const bool diagonal_r : {true, false}) {
    CAPTURE(diagonal_r);
    Eigen::MatrixXd R(2, 2);
    R << 3.3, diagonal_r ? 0 : 1.1, diagonal_r ? 0 : 1.1, 5.7;
    const Eigen::MatrixXd G = B * R.llt().solve(B.transpose());
    Eigen::MatrixXd Q = -(A.transpose() * P + P * A - P * G * P);
    Q = (0.5 * (Q + Q.transpose())).eval();
    REQUIRE(((s * Q) / s).cwiseEqual(Q).all());  // the scaling is exact
    REQUIRE((s * P * B).cwiseAbs().maxCoeff() < std::ldexp(1.0, -1011));
    CareResidual residual(4, 2);
    Eigen::MatrixXd K(2, 4), K_scaled(2, 4);
    const double nres = residual.evaluate(A, B, Q, R, Eigen::MatrixXd(), P, nullptr, &K);
    const double nres_scaled = residual.evaluate(A, B, s * Q, s * R, Eigen::MatrixXd(), s * P, nullptr, &K_scaled);
    CHECK(nres > 0.0);
    CHECK(nres < 1e-15);
    CHECK(nres_scaled == nres);
    CHECK(K_scaled == K);
    CHECK((K - R.llt().solve(B.transpose() * P)).norm() <= 1e-15 * K.norm());
  }
}

TEST_CASE("nres: singular R, non-finite P and wrong sizes") {
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(2, 2), B = Eigen::MatrixXd::Ones(2, 1);
  Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(2, 2), P = Eigen::MatrixXd::Identity(2, 2);
  CHECK(std::isinf(care_relative_residual(A, B, Q, Eigen::MatrixXd::Zero(1, 1), P)));
  P(0, 1) = std::nan("");
  CHECK(std::isnan(care_relative_residual(A, B, Q, Eigen::MatrixXd::Ones(1, 1), P)));
  CHECK_THROWS_AS(care_relative_residual(A, B, Q, Eigen::MatrixXd::Ones(2, 2), P), InvalidArgument);
  CHECK_THROWS_AS(CareResidual(0, 1), InvalidArgument);
}

// care_nres_floor's model checked against a measurement (one-ulp moves of every entry of P,
// scaled to rounding's variance; testing::measured_nres_floor): within a factor 1.5 on the biped
// stand-in and on CAREX cases of very different scales. On CAREX 4.4 (carex_test.cpp) both are
// 1.6e-5.
TEST_CASE("nres_floor: the rounding floor's estimate agrees with the measured floor") {
  const auto sys = testing::biped_like_10x5();
  struct Case {
    std::string name;
    Eigen::MatrixXd A, B, Q, R;
  };
  std::vector<Case> cases;
  for (const double gamma : {1.0, 1e-10}) {
    cases.push_back({"biped gamma " + std::to_string(gamma), sys.A, sys.B, Eigen::MatrixXd::Identity(10, 10),
                     gamma * Eigen::MatrixXd::Identity(5, 5)});
  }
  for (const char* name : {"carex-1-2", "carex-2-2", "carex-2-9", "carex-4-2", "carex-4-3"}) {
    const auto c = load_carex(name);
    cases.push_back({name, c.A, c.B, c.Q, c.R});
  }
  for (const Case& c : cases) {
    CAPTURE(c.name);
    const CareResult r = solve_care(c.A, c.B, c.Q, c.R);
    const double measured = testing::measured_nres_floor(c.A, c.B, c.Q, c.R, r.P);
    CAPTURE(r.nres_floor);
    CAPTURE(measured);
    CHECK(r.nres_floor > 0);
    CHECK(r.nres_floor <= 1.5 * measured);
    CHECK(r.nres_floor >= measured / 1.5);
    // The definition, recomputed from the public function.
    CareResidual residual(c.A.rows(), c.B.cols());
    residual.evaluate(c.A, c.B, c.Q, c.R, Eigen::MatrixXd(), r.P);
    CHECK(r.nres_floor == care_nres_floor(c.A - c.B * r.K, r.P, residual.denominator()));
  }
}

TEST_CASE("nres_floor: closed form of the model on a 1x1 equation, zeros, NaN and sizes") {
  // n = 1: Res moves by 2·ac·δp, var δp = ulp(p)²/12, so the floor is 2|ac|·ulp(p)/√12 / denominator.
  const double p = 3.0, ac = -1.5, denominator = 7.0;
  const double ulp = std::ldexp(1.0, -51);  // 3 = 1.5·2¹
  const double floor =
      care_nres_floor(Eigen::MatrixXd::Constant(1, 1, ac), Eigen::MatrixXd::Constant(1, 1, p), denominator);
  CHECK(floor == doctest::Approx(2 * 1.5 * ulp / std::sqrt(12.0) / denominator).epsilon(1e-15));
  CHECK(care_nres_floor(Eigen::MatrixXd::Ones(2, 2), Eigen::MatrixXd::Zero(2, 2), 1.0) == 0.0);
  CHECK(std::isinf(care_nres_floor(Eigen::MatrixXd::Ones(2, 2), Eigen::MatrixXd::Ones(2, 2), 0.0)));
  Eigen::MatrixXd bad = Eigen::MatrixXd::Ones(2, 2);
  bad(1, 0) = std::nan("");
  CHECK(std::isnan(care_nres_floor(bad, Eigen::MatrixXd::Ones(2, 2), 1.0)));
  CHECK(std::isnan(care_nres_floor(Eigen::MatrixXd::Ones(2, 2), bad, 1.0)));
  CHECK_THROWS_AS(care_nres_floor(Eigen::MatrixXd::Ones(2, 3), Eigen::MatrixXd::Ones(2, 2), 1.0), InvalidArgument);
}

}  // namespace
}  // namespace bipedlqr
