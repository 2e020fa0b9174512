// Tests of the CARE solver (runtime/riccati/care.h): closed forms, Drake's cases through the
// oracle, refusals, the cross term, method agreement, options and repeated calls.
#include "runtime/riccati/care.h"

#include <cmath>
#include <cstdint>
#include <string>

#include <doctest/doctest.h>
#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "runtime/riccati/care_residual.h"
#include "tests/riccati/care_oracle.h"
#include "tests/riccati/test_systems.h"

namespace bipedlqr {
namespace {

using Eigen::MatrixXd;
using testing::OracleExpectations;
using testing::solve_care_and_verify;

MatrixXd scalar(double v) { return MatrixXd::Constant(1, 1, v); }

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST_CASE("CARE closed form: scalar system") {
  // 2aP − b²P²/r + q = 0 → P = r(a + √(a² + b²q/r))/b², closed loop −√(a² + b²q/r).
  for (const double a : {-2.0, 0.0, 0.5, 30.0}) {
    for (const double r : {1.0, 1e-6, 1e3}) {
      const double b = 1.5, q = 2.0;
      CAPTURE(a);
      CAPTURE(r);
      const double root = std::sqrt(a * a + b * b * q / r);
      // r(a + root)/b², written without cancellation for a < 0.
      const double p = a > 0 ? r * (a + root) / (b * b) : q / (root - a);
      OracleExpectations expect;
      expect.positive_definite = true;
      const CareResult res = solve_care_and_verify(scalar(a), scalar(b), scalar(q), scalar(r), MatrixXd(), {}, expect);
      CHECK(res.P(0, 0) == doctest::Approx(p).epsilon(1e-14));
      CHECK(res.K(0, 0) == doctest::Approx(b * p / r).epsilon(1e-14));
      CHECK(res.closed_loop_eigenvalues(0).real() == doctest::Approx(-root).epsilon(1e-12));
      CHECK(res.closed_loop_eigenvalues(0).imag() == 0.0);
    }
  }
}

TEST_CASE("CARE closed form: double integrator") {
  // ẍ = b u, Q = diag(q₁, q₂), R = r:  K = [√(q₁/r), √((q₂ + 2√(q₁r)/b)/r)] for b > 0.
  struct Case {
    double b, q1, q2, r;
  };
  for (const Case c : {Case{1, 1, 1, 1}, Case{2, 10, 0.5, 0.01}, Case{0.3, 1, 0, 1e-8}, Case{5, 1e4, 1e2, 1}}) {
    CAPTURE(c.b);
    CAPTURE(c.r);
    const auto sys = testing::double_integrator(c.b);
    const MatrixXd Q = Eigen::Vector2d(c.q1, c.q2).asDiagonal();
    OracleExpectations expect;
    expect.positive_definite = true;
    for (const CareMethod method : {CareMethod::hamiltonian, CareMethod::pencil}) {
      CareOptions options;
      options.method = method;
      const CareResult res = solve_care_and_verify(sys.A, sys.B, Q, scalar(c.r), MatrixXd(), options, expect);
      CHECK(res.K(0, 0) == doctest::Approx(std::sqrt(c.q1 / c.r)).epsilon(1e-13));
      CHECK(res.K(0, 1) == doctest::Approx(std::sqrt((c.q2 + 2 * std::sqrt(c.q1 * c.r) / c.b) / c.r)).epsilon(1e-13));
    }
  }
}

// Drake's math/test/continuous_algebraic_riccati_equation_test.cc cases through the oracle.
TEST_CASE("CARE oracle: Drake's test systems") {
  OracleExpectations pd;
  pd.positive_definite = true;
  SUBCASE("TestCare") {
    const MatrixXd A = (MatrixXd(2, 2) << -3, 2, 1, 1).finished();
    solve_care_and_verify(A, (MatrixXd(2, 1) << 0, 1).finished(), 3 * MatrixXd::Identity(2, 2), scalar(3), MatrixXd(),
                          {}, pd);
  }
  SUBCASE("inverted pendulum") {
    const MatrixXd A = (MatrixXd(2, 2) << 0, 1, 10, 0).finished();
    solve_care_and_verify(A, (MatrixXd(2, 1) << 0, 1).finished(), MatrixXd::Identity(2, 2), scalar(1), MatrixXd(), {},
                          pd);
  }
  SUBCASE("stabilizable, detectable, not observable: P only semidefinite") {
    const MatrixXd A = (MatrixXd(3, 3) << 0, 1, 0, 0, 0, 1, -1, -1, -1).finished();
    const MatrixXd Q = (MatrixXd(3, 3) << 1, 1, 0, 1, 1, 0, 0, 0, 0).finished();
    solve_care_and_verify(A, (MatrixXd(3, 1) << 0, 0, 1).finished(), Q, scalar(1));
  }
  SUBCASE("stabilizable but not controllable") {
    const MatrixXd A = (MatrixXd(2, 2) << -11, 30, -4, 11).finished();
    solve_care_and_verify(A, (MatrixXd(2, 1) << 10, 4).finished(), MatrixXd::Identity(2, 2), scalar(1), MatrixXd(), {},
                          pd);
  }
  SUBCASE("(Q, A) not detectable: the stabilizing solution still exists (Drake refuses)") {
    // The unobservable mode λ = 1 is unstable but controllable; the stabilizing P moves it to −1.
    const MatrixXd A = (MatrixXd(2, 2) << 1, 2, 0, 2).finished();
    const MatrixXd Q = (MatrixXd(2, 2) << 0, 0, 0, 1).finished();
    const CareResult res = solve_care_and_verify(A, (MatrixXd(2, 1) << 1, 1).finished(), Q, scalar(1));
    CHECK(res.closed_loop_eigenvalues.real().maxCoeff() < -0.5);
  }
}

TEST_CASE("CARE refusal: (A, B) not stabilizable") {
  const MatrixXd Q = MatrixXd::Identity(2, 2);
  SUBCASE("uncontrollable unstable mode λ = 1 (Drake's case)") {
    const MatrixXd A = (MatrixXd(2, 2) << 1, -1, 0, 2).finished();
    const MatrixXd B = (MatrixXd(2, 1) << 1, -1).finished();
    // With and without refinement: without it, only the trace test of the reported closed loop
    // against A − BK exposes the mode that the feedback cannot move.
    for (const CareMethod method : {CareMethod::hamiltonian, CareMethod::pencil}) {
      for (const bool refine : {true, false}) {
        CAPTURE(refine);
        CareOptions options;
        options.method = method;
        options.refine = refine;
        CareSolver solver(2, 1, options);
        CHECK(solver.compute(A, B, Q, scalar(1)).info() == CareStatus::not_stabilizable);
        INFO(solver.result().message);
        CHECK(contains(solver.result().message, "(A, B) is not stabilizable"));
        CHECK(contains(solver.result().message, "mode 1"));
        CHECK_FALSE(solver.result().P.allFinite());  // nothing that could pass for a gain
        CHECK_FALSE(solver.result().K.allFinite());
      }
    }
    CHECK_THROWS_WITH_AS(solve_care(A, B, Q, scalar(1)),
                         doctest::Contains("solve_care fails: (A, B) is not stabilizable"), NoSolution);
  }
  SUBCASE("uncontrollable mode on the imaginary axis") {
    const MatrixXd A = (MatrixXd(2, 2) << 0, 1, 0, 0).finished();
    const MatrixXd B = (MatrixXd(2, 1) << 1, 0).finished();
    CareSolver solver(2, 1);
    CHECK(solver.compute(A, B, Q, scalar(1)).info() == CareStatus::not_stabilizable);
    INFO(solver.result().message);
    CHECK(contains(solver.result().message, "not stabilizable"));
  }
}

TEST_CASE("CARE refusal: Hamiltonian eigenvalues on the imaginary axis") {
  // ẋ = u with Q = 0: H = [0 −1; 0 0] has the double eigenvalue 0 although (A, B) is controllable.
  CareSolver solver(1, 1);
  CHECK(solver.compute(scalar(0), scalar(1), scalar(0), scalar(1)).info() == CareStatus::imaginary_axis_eigenvalues);
  INFO(solver.result().message);
  CHECK(contains(solver.result().message, "imaginary axis"));
  CHECK_THROWS_AS(solve_care(scalar(0), scalar(1), scalar(0), scalar(1)), NoSolution);
}

TEST_CASE("CARE refusal: R not positive definite or singular") {
  const auto sys = testing::double_integrator(1);
  const MatrixXd B2 = (MatrixXd(2, 2) << 0, 0, 1, 1).finished();
  const MatrixXd Q = MatrixXd::Identity(2, 2);
  CareSolver solver(2, 2);
  SUBCASE("singular R") {
    CHECK(solver.compute(sys.A, B2, Q, MatrixXd::Ones(2, 2)).info() == CareStatus::r_not_positive_definite);
    CHECK(contains(solver.result().message, "R is not positive definite"));
  }
  SUBCASE("zero R") {
    CHECK(solver.compute(sys.A, B2, Q, MatrixXd::Zero(2, 2)).info() == CareStatus::r_not_positive_definite);
  }
  SUBCASE("indefinite R") {
    const MatrixXd R = Eigen::Vector2d(1, -1).asDiagonal();
    CHECK(solver.compute(sys.A, B2, Q, R).info() == CareStatus::r_not_positive_definite);
  }
  SUBCASE("R positive definite in exact arithmetic, singular to working precision") {
    const MatrixXd R = Eigen::Vector2d(1, 1e-17).asDiagonal();
    CHECK(solver.compute(sys.A, B2, Q, R).info() == CareStatus::r_not_positive_definite);
    CHECK(contains(solver.result().message, "singular to working precision"));
  }
  CHECK_THROWS_WITH_AS(solve_care(sys.A, B2, Q, MatrixXd::Ones(2, 2)), doctest::Contains("R is not positive definite"),
                       NoSolution);
}

TEST_CASE("CARE refusal: data too badly scaled for double precision, named with its norms, never a NaN") {
  // The double integrator with Q = I and R = r has the closed-loop eigenvalues near -1 and
  // -r^(-1/2): for r = 1e-300 they are 150 orders of magnitude apart.
  const auto sys = testing::double_integrator(1);
  const MatrixXd I = MatrixXd::Identity(2, 2);
  const MatrixXd A300 = (MatrixXd(2, 2) << 1e300, 1e300, 0, 1e300).finished();
  const MatrixXd B200 = (MatrixXd(2, 1) << 0, 1e200).finished();
  const MatrixXd Bm200 = (MatrixXd(2, 1) << 0, 1e-200).finished();
  const MatrixXd Ab = (MatrixXd(2, 2) << 1, 2, 3, -4).finished();
  const MatrixXd Bb = (MatrixXd(2, 1) << 1, 1).finished();
  struct Case {
    const char* name;
    MatrixXd A, B, Q, R;
    const char* says;
  };
  const Case cases[] = {
      {"R = 1e-300", sys.A, sys.B, I, scalar(1e-300), "too badly scaled"},
      {"R = 1e-300, another A", Ab, Bb, I, scalar(1e-300), "too badly scaled"},
      {"R = 1e-200", sys.A, sys.B, I, scalar(1e-200), "too badly scaled"},
      {"R = 1e200", sys.A, sys.B, I, scalar(1e200), "too badly scaled"},
      {"R = 1e300", sys.A, sys.B, I, scalar(1e300), "too badly scaled"},
      {"Q = 1e300 I", sys.A, sys.B, 1e300 * I, scalar(1), "too badly scaled"},
      {"Q = 1e-300 I", sys.A, sys.B, 1e-300 * I, scalar(1), "too badly scaled"},
      {"A with 1e300 entries", A300, sys.B, I, scalar(1), "too badly scaled"},
      {"B = 1e200", sys.A, B200, I, scalar(1), "B R^-1 B^T overflows"},
      {"B = 1e-200", sys.A, Bm200, I, scalar(1), "B R^-1 B^T underflows"},
  };
  for (const CareMethod method : {CareMethod::automatic, CareMethod::pencil}) {
    CareOptions options;
    options.method = method;
    CareSolver solver(2, 1, options);
    for (const Case& c : cases) {
      CAPTURE(c.name);
      CAPTURE(to_string(method));
      CHECK(solver.compute(c.A, c.B, c.Q, c.R).info() == CareStatus::badly_scaled);
      const std::string& message = solver.result().message;
      CAPTURE(message);
      CHECK(contains(message, c.says));
      CHECK_FALSE(contains(message, "nan"));
      CHECK_FALSE(contains(message, "inf"));
      CHECK(std::isnan(solver.result().P(0, 0)));
    }
  }
  CHECK(std::string(to_string(CareStatus::badly_scaled)) == "badly_scaled");
  SUBCASE("within the limit the answer is accurate: R = 1e-16 puts the eigenvalues 1e8 apart") {
    CareSolver solver(2, 1);
    REQUIRE(solver.compute(sys.A, sys.B, I, scalar(1e-16)).info() == CareStatus::success);
    CHECK(solver.result().accurate);
    CHECK(solver.result().nres < 1e-14);
    // P12 = sqrt(r) exactly (the (1, 1) entry of the equation: q1 - P12^2 / r = 0).
    CHECK(solver.result().P(0, 1) == doctest::Approx(1e-8).epsilon(1e-10));
  }
}

TEST_CASE("CARE refusal: Q indefinite") {
  const auto sys = testing::double_integrator(1);
  const MatrixXd Q = Eigen::Vector2d(1, -1).asDiagonal();
  CareSolver solver(2, 1);
  CHECK(solver.compute(sys.A, sys.B, Q, scalar(1)).info() == CareStatus::q_not_positive_semidefinite);
  CHECK(contains(solver.result().message, "Q is not positive semidefinite (eigenvalue -1"));
  SUBCASE("with a cross term the test is on Q - N R^-1 N^T") {
    const MatrixXd N = (MatrixXd(2, 1) << 2, 0).finished();
    CHECK(solver.compute(sys.A, sys.B, MatrixXd::Identity(2, 2), scalar(1), N).info() ==
          CareStatus::q_not_positive_semidefinite);
    CHECK(contains(solver.result().message, "Q - N R^-1 N^T is not positive semidefinite"));
  }
  CHECK_THROWS_WITH_AS(solve_care(sys.A, sys.B, Q, scalar(1)), doctest::Contains("Q is not positive semidefinite"),
                       NoSolution);
}

TEST_CASE("CARE refusal: U11 singular to working precision") {
  // Under the standard assumptions U11 is invertible; force the test with a tolerance above any
  // rcond to exercise the refusal path.
  const auto sys = testing::double_integrator(1);
  CareOptions options;
  options.u11_rcond_tolerance = 1.5;
  CareSolver solver(2, 1, options);
  CHECK(solver.compute(sys.A, sys.B, MatrixXd::Identity(2, 2), scalar(1)).info() == CareStatus::singular_u11);
  CHECK(contains(solver.result().message, "U11 is singular to working precision (rcond = "));
}

TEST_CASE("CARE rcond_u11: closed form for decoupled modes in a rotated basis") {
  // A = V diag(a) Vᵀ, Q = V diag(q) Vᵀ, B = R = I: P = V diag(p) Vᵀ, p = a + √(a² + q). The
  // stable eigenvectors [vᵢ; pᵢvᵢ] are orthogonal, so (unbalanced, unscaled) the Schur basis is
  // U₁₁ = V diag(1/√(1 + p²)) up to the order and signs of its columns, which leave the 1-norms
  // of U₁₁ and U₁₁⁻¹ = diag(√(1 + p²)) Vᵀ unchanged.
  const double c1 = std::cos(0.7), s1 = std::sin(0.7), c2 = std::cos(-1.3), s2 = std::sin(-1.3);
  const MatrixXd V = (MatrixXd(3, 3) << c1, -s1, 0, s1, c1, 0, 0, 0, 1).finished() *
                     (MatrixXd(3, 3) << 1, 0, 0, 0, c2, -s2, 0, s2, c2).finished();
  const Eigen::Vector3d a(1, -2, 0.5), q(1, 3, 2);
  const Eigen::Vector3d p = a.array() + (a.array().square() + q.array()).sqrt();
  const MatrixXd A = V * a.asDiagonal() * V.transpose(), Q = V * q.asDiagonal() * V.transpose();
  const Eigen::Vector3d d = (1 + p.array().square()).sqrt();
  const double u11_norm = (V * d.cwiseInverse().asDiagonal()).cwiseAbs().colwise().sum().maxCoeff();
  const double inv_norm = (d.asDiagonal() * V.transpose()).cwiseAbs().colwise().sum().maxCoeff();
  for (const CareMethod method : {CareMethod::hamiltonian, CareMethod::pencil}) {
    CAPTURE(static_cast<int>(method));
    CareOptions options;
    options.method = method;
    options.balance = false;
    options.scale = false;
    CareSolver solver(3, 3, options);
    REQUIRE(solver.compute(A, MatrixXd::Identity(3, 3), Q, MatrixXd::Identity(3, 3)).info() == CareStatus::success);
    CHECK((solver.result().P - V * p.asDiagonal() * V.transpose()).norm() <= 1e-13);
    CHECK(solver.result().rcond_u11 == doctest::Approx(1 / (u11_norm * inv_norm)).epsilon(1e-12));
  }
}

TEST_CASE("CARE rcond_u11 is 1/cond1(U11), within the norm equivalence of cond2(U11)") {
  // Without balancing and scaling, [U11; U21] = [I; P]U11 has orthonormal columns, so
  // U11 U11ᵀ = (I + P²)⁻¹ and cond2(U11) = sqrt((1 + λmax(P)²) / (1 + λmin(P)²)); cond1 lies
  // within a factor n of cond2.
  const auto sys = testing::biped_like_10x5();
  for (const CareMethod method : {CareMethod::hamiltonian, CareMethod::pencil}) {
    for (const double gamma : {1.0, 1e-4}) {
      CAPTURE(static_cast<int>(method));
      CAPTURE(gamma);
      CareOptions options;
      options.method = method;
      options.balance = false;
      options.scale = false;
      options.refine = false;
      CareSolver solver(10, 5, options);
      REQUIRE(solver.compute(sys.A, sys.B, MatrixXd::Identity(10, 10), gamma * MatrixXd::Identity(5, 5)).info() ==
              CareStatus::success);
      const Eigen::VectorXd lambda =
          Eigen::SelfAdjointEigenSolver<MatrixXd>(solver.result().P).eigenvalues().cwiseAbs();
      const double cond2 =
          std::sqrt((1 + lambda.maxCoeff() * lambda.maxCoeff()) / (1 + lambda.minCoeff() * lambda.minCoeff()));
      const double rcond = solver.result().rcond_u11;
      CHECK(rcond >= 1 / (10 * cond2));
      CHECK(rcond <= 10 / cond2);
    }
  }
}

TEST_CASE("CARE caller errors throw InvalidArgument") {
  const auto sys = testing::double_integrator(1);
  const MatrixXd Q = MatrixXd::Identity(2, 2), R = scalar(1);
  CareSolver solver(2, 1);
  CHECK_THROWS_WITH_AS(solver.compute(MatrixXd::Identity(3, 3), sys.B, Q, R),
                       doctest::Contains("A is 3x3, expected 2x2"), InvalidArgument);
  CHECK_THROWS_WITH_AS(solver.compute(sys.A, MatrixXd::Ones(2, 2), Q, R), doctest::Contains("B is 2x2, expected 2x1"),
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(solver.compute(sys.A, sys.B, MatrixXd::Identity(3, 3), R), doctest::Contains("Q is 3x3"),
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(solver.compute(sys.A, sys.B, Q, MatrixXd::Identity(2, 2)), doctest::Contains("R is 2x2"),
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(solver.compute(sys.A, sys.B, Q, R, MatrixXd::Ones(1, 1)), doctest::Contains("N is 1x1"),
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(solver.compute(sys.A, sys.B, (MatrixXd(2, 2) << 1, 1, 0, 1).finished(), R),
                       doctest::Contains("Q is not symmetric"), InvalidArgument);
  MatrixXd A = sys.A;
  A(0, 0) = std::nan("");
  CHECK_THROWS_WITH_AS(solver.compute(A, sys.B, Q, R), doctest::Contains("non-finite"), InvalidArgument);
  CHECK_THROWS_AS(CareSolver(0, 1), InvalidArgument);
  CHECK_THROWS_AS(solve_care(MatrixXd(0, 0), MatrixXd(0, 1), Q, R), InvalidArgument);
}

TEST_CASE("CARE cross term N: equals the N = 0 equation with A - BR^-1N^T, Q - NR^-1N^T") {
  const auto sys = testing::biped_like_10x5();
  const MatrixXd Q = MatrixXd::Identity(10, 10);
  MatrixXd R = MatrixXd::Identity(5, 5);
  R(0, 1) = R(1, 0) = 0.3;
  MatrixXd N = MatrixXd::Zero(10, 5);
  for (int i = 0; i < 5; ++i) N(i, i) = 0.2 * (i + 1);
  OracleExpectations expect;
  expect.positive_definite = true;
  const CareResult with_n = solve_care_and_verify(sys.A, sys.B, Q, R, N, {}, expect);
  const MatrixXd Rinv_Nt = R.llt().solve(N.transpose());
  const CareResult reduced =
      solve_care_and_verify(sys.A - sys.B * Rinv_Nt, sys.B, Q - N * Rinv_Nt, R, MatrixXd(), {}, expect);
  CHECK((with_n.P - reduced.P).norm() <= 1e-10 * reduced.P.norm());
  CHECK((with_n.K - (reduced.K + Rinv_Nt)).norm() <= 1e-10 * with_n.K.norm());
}

TEST_CASE("CARE methods agree: Hamiltonian and extended pencil") {
  const auto sys = testing::biped_like_10x5();
  const MatrixXd Q = MatrixXd::Identity(10, 10);
  for (const double gamma : {1.0, 1e-4, 1e-8}) {
    CAPTURE(gamma);
    const MatrixXd R = gamma * MatrixXd::Identity(5, 5);
    for (const bool refine : {false, true}) {
      CAPTURE(refine);
      CareOptions h, p;
      h.method = CareMethod::hamiltonian;
      p.method = CareMethod::pencil;
      h.refine = p.refine = refine;
      OracleExpectations expect;
      expect.max_nres = refine ? 1e-14 : 1e-9;
      const CareResult rh = solve_care_and_verify(sys.A, sys.B, Q, R, MatrixXd(), h, expect);
      const CareResult rp = solve_care_and_verify(sys.A, sys.B, Q, R, MatrixXd(), p, expect);
      CHECK((rh.P - rp.P).norm() <= (refine ? 1e-12 : 1e-6) * rh.P.norm());
    }
  }
}

TEST_CASE("CARE options: refinement switch, cap and target") {
  const auto sys = testing::biped_like_10x5();
  const MatrixXd Q = MatrixXd::Identity(10, 10), R = 1e-10 * MatrixXd::Identity(5, 5);
  CareOptions off;
  off.refine = false;
  const CareResult direct = solve_care(sys.A, sys.B, Q, R, off);
  CHECK(direct.refinement_steps == 0);
  CHECK(direct.nres == direct.nres_direct);
  const CareResult refined = solve_care(sys.A, sys.B, Q, R);
  CHECK(refined.refinement_steps >= 1);
  CHECK(refined.refinement_steps <= CareOptions().max_refinement_steps);
  CHECK(refined.nres_direct == direct.nres_direct);
  CHECK(refined.nres < direct.nres);
  CHECK(refined.nres <= 1e-14);
  CareOptions capped;
  capped.max_refinement_steps = 1;
  CHECK(solve_care(sys.A, sys.B, Q, R, capped).refinement_steps <= 1);
  CareOptions loose;
  loose.refinement_target = 1.0;  // any direct solution is good enough: no step
  CHECK(solve_care(sys.A, sys.B, Q, R, loose).refinement_steps == 0);
}

// accurate is nres against nres_tolerance, not a status: an inaccurate solution is still returned
// (solve_care does not throw) and refusals leave it false with a NaN floor.
TEST_CASE("CARE accuracy: accurate flag from nres_tolerance, nres_floor beside it") {
  const auto sys = testing::biped_like_10x5();
  const MatrixXd Q = MatrixXd::Identity(10, 10), R = 1e-7 * MatrixXd::Identity(5, 5);
  const CareResult r = solve_care(sys.A, sys.B, Q, R);
  CHECK(r.accurate);
  CHECK(r.nres_floor > 0);
  CHECK(r.nres_floor < 1e-14);
  CHECK(r.nres <= 4 * r.nres_floor);  // refined to its rounding floor
  CareOptions strict;
  strict.nres_tolerance = r.nres / 2;
  const CareResult s = solve_care(sys.A, sys.B, Q, R, strict);
  CHECK(s.status == CareStatus::success);
  CHECK_FALSE(s.accurate);
  CHECK(s.P == r.P);
  CHECK(s.nres_floor == r.nres_floor);
  CareSolver refusing(2, 1);
  MatrixXd A(2, 2), B(2, 1);
  A << 1, 0, 0, -1;
  B << 0, 1;
  CHECK(refusing.compute(A, B, MatrixXd::Identity(2, 2), scalar(1)).info() == CareStatus::not_stabilizable);
  CHECK_FALSE(refusing.result().accurate);
  CHECK(std::isnan(refusing.result().nres_floor));
}

TEST_CASE("CARE automatic: chooses by the conditioning of R, and an ill-conditioned R reaches 1e-10") {
  const auto sys = testing::biped_like_10x5();
  const MatrixXd Q = MatrixXd::Identity(10, 10);
  // R = γI is perfectly conditioned however small γ is: the Hamiltonian.
  CHECK(solve_care(sys.A, sys.B, Q, 1e-12 * MatrixXd::Identity(5, 5)).method == CareMethod::hamiltonian);
  // Weights spread over 12 decades: rcond(R) = 1e-12 < 1e-8, the pencil.
  const MatrixXd R = (Eigen::VectorXd(5) << 1, 1e-3, 1e-6, 1e-9, 1e-12).finished().asDiagonal();
  OracleExpectations expect;
  expect.max_nres = 1e-10;
  const CareResult res = solve_care_and_verify(sys.A, sys.B, Q, R, MatrixXd(), {}, expect);
  CHECK(res.method == CareMethod::pencil);
  CHECK(res.rcond_r == doctest::Approx(1e-12).epsilon(1e-6));
  // Forcing the other method works too.
  CareOptions h;
  h.method = CareMethod::hamiltonian;
  solve_care_and_verify(sys.A, sys.B, Q, R, MatrixXd(), h, expect);
}

TEST_CASE("CARE without balancing or scaling still solves well-scaled problems") {
  const auto sys = testing::biped_like_10x5();
  const MatrixXd Q = MatrixXd::Identity(10, 10), R = MatrixXd::Identity(5, 5);
  for (const CareMethod method : {CareMethod::hamiltonian, CareMethod::pencil}) {
    CareOptions options;
    options.method = method;
    options.balance = false;
    options.scale = false;
    solve_care_and_verify(sys.A, sys.B, Q, R, MatrixXd(), options);
  }
}

TEST_CASE("CARE solver reuse: a second call reproduces the first exactly") {
  const auto sys = testing::biped_like_10x5();
  const MatrixXd Q = MatrixXd::Identity(10, 10);
  for (const CareMethod method : {CareMethod::hamiltonian, CareMethod::pencil}) {
    CareOptions options;
    options.method = method;
    CareSolver solver(10, 5, options);
    solver.compute(sys.A, sys.B, Q, 1e-3 * MatrixXd::Identity(5, 5));
    REQUIRE(solver.info() == CareStatus::success);
    const CareResult first = solver.result();
    // A different problem in between, including a refusal, leaves no trace.
    solver.compute(sys.A, sys.B, -Q, MatrixXd::Identity(5, 5));
    CHECK(solver.info() == CareStatus::q_not_positive_semidefinite);
    solver.compute(sys.A, sys.B, Q, MatrixXd::Identity(5, 5));
    CHECK(solver.info() == CareStatus::success);
    solver.compute(sys.A, sys.B, Q, 1e-3 * MatrixXd::Identity(5, 5));
    REQUIRE(solver.info() == CareStatus::success);
    CHECK(solver.result().P == first.P);
    CHECK(solver.result().K == first.K);
    CHECK(solver.result().nres == first.nres);
    CHECK(solver.result().refinement_steps == first.refinement_steps);
    CHECK(solver.result().message.empty());
  }
}

TEST_CASE("CARE refinement stops at the rounding floor, where more steps buy no digit") {
  // A random 200-state, 20-input system (uniform entries, A scaled so that its eigenvalues fill
  // the unit disc): the direct nres is far above the floor, and one Newton step reaches it.
  const int n = 200, m = 20;
  std::uint64_t state = 12345;
  const auto uniform = [&state] {  // a fixed LCG: the same matrices on every platform
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) / 9007199254740992.0 * 2 - 1;
  };
  MatrixXd A(n, n), B(n, m);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) A(i, j) = uniform() * std::sqrt(3.0 / n);
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) B(i, j) = uniform();
  }
  const MatrixXd Q = MatrixXd::Identity(n, n), R = MatrixXd::Identity(m, m);
  CareOptions unbounded;  // only the step cap and the 1e-14 target stop it
  unbounded.refinement_floor_factor = 0;
  unbounded.refinement_min_gain = 1;
  CareSolver bounded_solver(n, m), unbounded_solver(n, m, unbounded);
  REQUIRE(bounded_solver.compute(A, B, Q, R).info() == CareStatus::success);
  REQUIRE(unbounded_solver.compute(A, B, Q, R).info() == CareStatus::success);
  const CareResult& b = bounded_solver.result();
  const CareResult& u = unbounded_solver.result();
  CAPTURE(b.nres_direct);
  CAPTURE(b.nres);
  CAPTURE(b.nres_floor);
  CAPTURE(u.nres);
  CAPTURE(u.refinement_steps);
  CHECK(b.nres_direct > 100 * b.nres_floor);
  CHECK(b.refinement_steps == 1);
  CHECK(b.refinement_steps <= u.refinement_steps);
  CHECK(b.nres <= CareOptions().refinement_floor_factor * b.nres_floor);
  // The steps it skips buy no digit: the unbounded result is no better than half the bounded nres.
  CHECK(u.nres >= 0.5 * b.nres);
}

TEST_CASE("automatic falls back on the pencil where the Hamiltonian's rounding refuses badly scaled data") {
  // A random 8-state system scaled by a diagonal similarity from 4e-5 to 6e5 (a review's random
  // search found it): the Hamiltonian's solution does not stabilize, the pencil's does (SciPy's
  // QZ finds it too).
  Eigen::MatrixXd A(8, 8);
  A << -0.3485547799388668, 2.5091872838852245, 10.501130380390848, -0.6261333372628832, 0.013573333246797289,
      -3.5780385966941796e-06, -197794.3636985855, 1.1356470191706969, -0.000919412139667661, 1.180865887295831,
      0.006268819048514187, 0.002162729360626428, -6.42349492939984e-05, 7.416582321340447e-09, -279.9551844555942,
      0.016507287624335783, 0.01399747893909063, 41.39557318017747, 1.5551516962071734, 0.1663713693267881,
      -0.002052928333833433, -4.605801635866904e-07, 1940.9249955486762, 0.19481381829880934, 0.16561444733934796,
      -299.5291574550223, -7.969489337792365, 0.03524296982972989, 0.02294487515921423, -2.9427700777838466e-06,
      17761.236034721132, 2.3698443514655176, -11.259382993956988, -56046.25251995285, 255.8973214172099,
      -136.5366316871251, -0.1683469055764318, -0.00030514175368560745, -2641502.688964641, 335.84088730076917,
      -351441.75352665724, -141549703.1289249, -1777719.0573112497, -318364.31927670375, -47.49473374396317,
      -0.21580452925769147, 1774256925.427709, -43646.409216958265, -8.28528131535958e-08, 0.010275635362550268,
      -0.0001494862634937846, 4.3534638056039944e-06, -4.8320372498543024e-08, 4.331635359903441e-11,
      -2.913136814773375, -9.85250263415162e-05, 0.032530287426157656, -6.6568530068952265, 1.537251801436567,
      -0.30932306088657313, 0.0063743860698065565, 2.2498242743868838e-07, -3542.9051304421337, -0.8406607852362498;
  Eigen::MatrixXd B(8, 1);
  B << -3.8722356773815325, -0.004353847337995091, 0.0010742561248267605, -1.751446881399858, 44.38744652652014,
      -330789.89988885436, 2.16806181701318e-05, -0.3104948356559484;
  Eigen::MatrixXd Q(8, 8);
  Q << 5.5315882961721545, 0.31383350122452464, 2.1280496601475622, -2.7409153834141016, 0.42639321390598683,
      4.361374604739386, 1.941975197085792, 3.6509809151923416, 0.31383350122452464, 8.464299030876104,
      -2.9999226714482945, 2.9977480104475784, 2.931399107369107, -0.6558857978159622, 5.7957297010016555,
      2.047315508649985, 2.1280496601475622, -2.9999226714482945, 9.310407960754477, -0.7809173205956703,
      -0.630685899854869, 4.589838989099518, 0.12442173157425242, 7.804263387812919, -2.7409153834141016,
      2.9977480104475784, -0.7809173205956703, 8.771732066607614, -1.8485705289187373, -3.7080219389107882,
      3.2419474556416863, -1.300019726100288, 0.42639321390598683, 2.931399107369107, -0.630685899854869,
      -1.8485705289187373, 5.135958503932301, 2.417625815040417, 2.2873080943373956, 2.0804703823045156,
      4.361374604739386, -0.6558857978159622, 4.589838989099518, -3.7080219389107882, 2.417625815040417,
      9.477549564824875, 1.551365799215239, 2.3455744219791157, 1.941975197085792, 5.7957297010016555,
      0.12442173157425242, 3.2419474556416863, 2.2873080943373956, 1.551365799215239, 6.617614717212802,
      3.7663885167879942, 3.6509809151923416, 2.047315508649985, 7.804263387812919, -1.300019726100288,
      2.0804703823045156, 2.3455744219791157, 3.7663885167879942, 13.26818088624101;
  Eigen::MatrixXd R(1, 1);
  R << 1.0;
  CareOptions hamiltonian;
  hamiltonian.method = CareMethod::hamiltonian;
  CareSolver h(8, 1, hamiltonian);
  h.compute(A, B, Q, R);
  CHECK(h.info() != CareStatus::success);
  CareSolver s(8, 1);
  s.compute(A, B, Q, R);
  REQUIRE(s.info() == CareStatus::success);
  CHECK(s.result().method == CareMethod::pencil);
  CHECK(s.result().nres <= 1e-9);
  for (Eigen::Index i = 0; i < 8; ++i) CHECK(s.result().closed_loop_eigenvalues(i).real() < 0);
}

}  // namespace
}  // namespace bipedlqr
