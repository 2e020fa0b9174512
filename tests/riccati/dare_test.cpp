// Tests of the DARE solver (runtime/riccati/dare.h): the CAREX systems discretized exactly, checked
// against the Riccati difference recursion; a scalar closed form; the cross term; refusals;
// refinement; options and repeated calls.
#include "runtime/riccati/dare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include <doctest/doctest.h>
#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include "runtime/common/error.h"
#include "tests/riccati/carex.h"

namespace bipedlqr {
namespace {

using Eigen::MatrixXd;

MatrixXd scalar(double v) { return MatrixXd::Constant(1, 1, v); }

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

double spectral_radius(const MatrixXd& M) {
  return Eigen::EigenSolver<MatrixXd>(M, false).eigenvalues().cwiseAbs().maxCoeff();
}

struct Discrete {
  MatrixXd A, B;
};

// Zero-order-hold discretization with period h: exp([A B; 0 0]h) = [Ad Bd; 0 I], Ad = exp(Ah),
// Bd = ∫₀ʰ exp(As) ds B.
Discrete discretize(const MatrixXd& A, const MatrixXd& B, double h) {
  const Eigen::Index n = A.rows(), m = B.cols();
  MatrixXd M = MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = A * h;
  M.topRightCorner(n, m) = B * h;
  const MatrixXd E = M.exp();
  return {E.topLeftCorner(n, n), E.topRightCorner(n, m)};
}

struct Recursion {
  MatrixXd P;
  bool converged = false;
  int iterations = 0;
};

// The Riccati difference recursion P ← Q + AᵀPA − (AᵀPB + N)(R + BᵀPB)⁻¹(BᵀPA + Nᵀ) from P = Q, the
// value iteration of the LQR problem: it converges to the stabilizing solution when (A, B) is
// stabilizable and the cost detects the unstable modes, at the rate ρ(A − BK)² per step (in its
// slowest direction; a small change early on can hide a mode still converging, so it runs
// at least min_iterations), and knows nothing of pencils. It is evaluated in the equal form P ← AₖᵀPAₖ + Q − NKₖ −
// KₖᵀNᵀ + KₖᵀRKₖ, Aₖ = A − BKₖ, Kₖ = (R + BᵀPB)⁻¹(BᵀPA + Nᵀ), which keeps P positive semidefinite in rounding (the
// difference form diverges on CAREX 2.6 sampled, ‖P‖ = 3e19). Converged: a relative change below
// 1e-12 (the rounding noise of the ill-conditioned cases, 4.1, stays above 1e-14) after at least
// min_iterations steps, by when the slowest mode has settled.
Recursion riccati_recursion(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                            const MatrixXd& N, int max_iterations, int min_iterations = 0) {
  Recursion r;
  r.P = Q;
  for (r.iterations = 1; r.iterations <= max_iterations; ++r.iterations) {
    const MatrixXd S = R + B.transpose() * r.P * B;
    const MatrixXd K = S.ldlt().solve(B.transpose() * r.P * A + N.transpose());
    const MatrixXd Ak = A - B * K;
    MatrixXd next = Ak.transpose() * r.P * Ak + Q - N * K - K.transpose() * N.transpose() + K.transpose() * R * K;
    next = 0.5 * (next + next.transpose());
    const double change = (next - r.P).stableNorm() / next.stableNorm();
    r.P.swap(next);
    if (!std::isfinite(change)) return r;
    if (change <= 1e-12 && r.iterations >= min_iterations) {
      r.converged = true;
      return r;
    }
  }
  return r;
}

MatrixXd zero_n(const MatrixXd& B) { return MatrixXd::Zero(B.rows(), B.cols()); }

// The checks every returned solution passes: symmetric, nres from an independent evaluation equal
// to the reported one, the gain that of P, and a Schur-stable closed loop whose reported
// eigenvalues are those of A − BK.
void check_solution(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, const MatrixXd& N,
                    const DareResult& res, double max_nres) {
  REQUIRE(res.status == DareStatus::success);
  CHECK(res.message.empty());
  CHECK((res.P - res.P.transpose()).norm() == 0.0);
  const double nres = dare_relative_residual(A, B, Q, R, N, res.P);
  CHECK(nres == doctest::Approx(res.nres).epsilon(1e-6));
  CHECK(res.nres <= max_nres);
  CHECK(res.nres <= res.nres_direct);
  const MatrixXd S = R + B.transpose() * res.P * B;
  const MatrixXd K = S.ldlt().solve(B.transpose() * res.P * A + N.transpose());
  CHECK((K - res.K).norm() <= 1e-10 * std::max(1.0, K.norm()));
  const MatrixXd Ac = A - B * res.K;
  const double radius = spectral_radius(Ac);
  CHECK(radius < 1);
  CHECK(res.closed_loop_eigenvalues.cwiseAbs().maxCoeff() == doctest::Approx(radius).epsilon(1e-8));
  CHECK(res.accurate == (res.nres <= 1e-8));
}

void require_data() {
  REQUIRE_MESSAGE(testing::carex_available(), "CAREX data not found at ", testing::carex_directory());
}

TEST_CASE("DARE closed form: scalar system") {
  // a²p − p − a²b²p²/(r + b²p) + q = 0  ⇔  b²p² − cp − qr = 0 with c = (a² − 1)r + qb²:
  // p = (c + √(c² + 4b²qr))/(2b²); closed loop a − bk = ar/(r + b²p), k = abp/(r + b²p).
  for (const double a : {-3.0, 0.0, 0.5, 1.0, 2.0, 40.0}) {
    for (const double r : {1.0, 1e-6, 1e3}) {
      const double b = 1.5, q = 2.0;
      CAPTURE(a);
      CAPTURE(r);
      const double c = (a * a - 1) * r + q * b * b;
      const double root = std::sqrt(c * c + 4 * b * b * q * r);
      // Without cancellation for c < 0.
      const double p = c > 0 ? (c + root) / (2 * b * b) : 2 * q * r / (root - c);
      const DareResult res = solve_dare(scalar(a), scalar(b), scalar(q), scalar(r));
      check_solution(scalar(a), scalar(b), scalar(q), scalar(r), scalar(0), res, 4e-15);
      CHECK(res.P(0, 0) == doctest::Approx(p).epsilon(1e-13));
      CHECK(res.K(0, 0) == doctest::Approx(a * b * p / (r + b * b * p)).epsilon(1e-12));
      CHECK(res.closed_loop_eigenvalues(0).real() == doctest::Approx(a * r / (r + b * b * p)).epsilon(1e-10));
      CHECK(std::abs(res.closed_loop_eigenvalues(0).imag()) <= 1e-300);
    }
  }
}

TEST_CASE("DARE closed form: a large A against B = Q = R = 1 is solved to the closed form or refused as badly_scaled") {
  // p = (a² + √(a⁴ + 4))/2, closed loop a/(1 + p) ≈ 1/a. The old residual form AᵀPA − P − … had
  // nres 5e-20 at a P 6% off (a = 1e15), and a ≥ 1e16 was called not stabilizable.
  for (const double a : {1e8, 1e10, 1e12, 1e14, 1e15, -1e15}) {
    CAPTURE(a);
    const double p = (a * a + std::sqrt(a * a * a * a + 4)) / 2;
    const DareResult res = solve_dare(scalar(a), scalar(1), scalar(1), scalar(1));
    check_solution(scalar(a), scalar(1), scalar(1), scalar(1), scalar(0), res, 1e-15);
    CHECK(std::abs(res.P(0, 0) / p - 1) <= 1e-10);
    DareOptions direct;
    direct.refine = false;
    DareSolver s(1, 1, direct);
    s.compute(scalar(a), scalar(1), scalar(1), scalar(1));
    INFO(s.result().message);
    // Unrefined: correct, or flagged by its nres (now of the size of P's error), or refused.
    if (s.info() == DareStatus::success) {
      CHECK((s.result().accurate ? std::abs(s.result().P(0, 0) / p - 1) <= 1e-7 : s.result().nres > 1e-8));
    } else {
      CHECK(s.info() == DareStatus::badly_scaled);
    }
  }
  for (const double a : {1e16, 1e20, -1e18}) {
    CAPTURE(a);
    for (const bool refine : {true, false}) {
      DareOptions o;
      o.refine = refine;
      DareSolver s(1, 1, o);
      s.compute(scalar(a), scalar(1), scalar(1), scalar(1));
      INFO(s.result().message);
      CHECK(s.info() == DareStatus::badly_scaled);
      CHECK(contains(s.result().message, "too badly scaled for double precision: ||A||_1 = "));
      CHECK_FALSE(contains(s.result().message, "not stabilizable"));
      CHECK(std::isnan(s.result().P(0, 0)));
    }
  }
  // A truly uncontrollable mode beside a large one is still named.
  DareSolver s(2, 1);
  s.compute(Eigen::Vector2d(1e16, 2).asDiagonal().toDenseMatrix(), (MatrixXd(2, 1) << 1, 0).finished(),
            MatrixXd::Identity(2, 2), scalar(1));
  INFO(s.result().message);
  CHECK(s.info() == DareStatus::not_stabilizable);
  CHECK(contains(s.result().message, "the mode 2+0i of A"));
  CHECK(std::string(to_string(DareStatus::badly_scaled)) == "badly_scaled");
}

// The CAREX systems (SLICOT BB01AD, tests/data/carex) sampled with a zero-order hold at the period
// h = min(1, 1/‖A‖₁), so that exp(Ah) stays representable and well conditioned. Cases whose Q is
// indefinite (1.3, 1.4, 2.5) must be refused as such, and 2.8 with ε = 1e-8 as the CARE refuses it:
// its closed loop e^{(−5e-17 ± i)h} lies 5e-18 inside the unit circle, below rounding. 4.4 is not
// sampled: its modes span 1.5e-4 to 3e11 rad/s, and at h = 1/‖A‖₁ = 1.5e-12 the sampled B is
// rounded against A ≈ I to an uncontrollable pair. Every other case (27) is solved to
// nres ≤ 1e-12 with a Schur-stable closed loop, and compared with the recursion where it can
// converge: it needs about 35/(−ln ρ²) steps to settle its slowest mode (ρ the closed loop's
// spectral radius), beyond the cap (1e5 steps for n ≤ 4, 2e4 for n ≤ 30, 3000 above) for 1.6,
// 2.3 with ε = 1e8, 2.4, 2.7, 2.8, 2.9, 4.2 and 4.3 (closed loops within 0.004 of the circle at
// these periods), and its rounding noise stays near 1e-7 on the ill-conditioned 4.1 (rcond(Z₁₁) =
// 1.5e-11), so 12 cases are compared.
TEST_CASE("DARE: the CAREX systems discretized against the Riccati recursion") {
  require_data();
  const bool verbose = std::getenv("BIPEDLQR_DARE_TEST_VERBOSE") != nullptr;
  int solved = 0, compared = 0, indefinite = 0;
  for (const std::string& name : testing::carex_case_names()) {
    CAPTURE(name);
    const testing::CarexCase c = testing::load_carex(name);
    const Eigen::Index n = c.A.rows();
    if (name == "carex-4-4") continue;
    const double a_norm = c.A.cwiseAbs().colwise().sum().maxCoeff();
    const double h = std::min(1.0, 1 / a_norm);
    CAPTURE(h);
    const Discrete sys = discretize(c.A, c.B, h);
    REQUIRE(sys.A.allFinite());
    REQUIRE(sys.B.allFinite());
    const MatrixXd N0 = zero_n(c.B);
    const Eigen::VectorXd q_eig = Eigen::SelfAdjointEigenSolver<MatrixXd>(c.Q).eigenvalues();
    DareSolver solver(n, c.B.cols());
    solver.compute(sys.A, sys.B, c.Q, c.R);
    INFO(solver.result().message);
    if (q_eig(0) < -1e-10 * q_eig.cwiseAbs().maxCoeff()) {
      CHECK(solver.info() == DareStatus::q_not_positive_semidefinite);
      CHECK(contains(solver.result().message, "Q is not positive semidefinite"));
      ++indefinite;
      continue;
    }
    if (name == "carex-2-8-eps1e-08") {
      CHECK(solver.info() == DareStatus::unit_circle_eigenvalues);
      CHECK(contains(solver.result().message, "of the unit circle"));
      continue;
    }
    const DareResult& res = solver.result();
    check_solution(sys.A, sys.B, c.Q, c.R, N0, res, 1e-12);
    ++solved;
    const double radius = res.closed_loop_eigenvalues.cwiseAbs().maxCoeff();
    const double needed = std::ceil(35 / (-2 * std::log(radius)));
    const int cap = n <= 4 ? 100000 : n <= 30 ? 20000 : 3000;
    Recursion rec;
    if (needed <= cap) rec = riccati_recursion(sys.A, sys.B, c.Q, c.R, N0, cap, static_cast<int>(needed));
    const double difference = rec.converged ? (rec.P - res.P).norm() / res.P.norm() : 0.0;
    if (verbose) {
      std::printf("%-22s n %3ld h %-8.3g nres %.1e direct %.1e steps %d rho %.8f recursion %s (%d)", name.c_str(),
                  static_cast<long>(n), h, res.nres, res.nres_direct, res.refinement_steps, radius,
                  rec.converged ? "converged" : "not run or not converged", rec.iterations);
      std::printf(rec.converged ? " difference %.1e\n" : "\n", difference);
    }
    if (!rec.converged) continue;
    CHECK(difference <= 1e-8);
    ++compared;
  }
  CHECK(indefinite == 4);
  CHECK(solved == 27);
  CHECK(compared >= 12);
}

TEST_CASE("DARE with a cross term N: the recursion and the equivalent problem without N") {
  // x_{k+1} = Ax + Bu with the cost xᵀQx + 2xᵀNu + uᵀRu. Substituting u = v − R⁻¹Nᵀx gives the
  // same P for Ā = A − BR⁻¹Nᵀ, Q̄ = Q − NR⁻¹Nᵀ, N = 0, and K = K̄ + R⁻¹Nᵀ.
  const MatrixXd A = (MatrixXd(3, 3) << 1.1, 0.2, 0, -0.1, 0.9, 0.3, 0.05, 0, 1.2).finished();
  const MatrixXd B = (MatrixXd(3, 2) << 1, 0, 0.5, 0.2, 0, 1).finished();
  const MatrixXd Q = (MatrixXd(3, 3) << 3, 0.5, 0, 0.5, 2, 0.1, 0, 0.1, 1).finished();
  const MatrixXd R = (MatrixXd(2, 2) << 2, 0.3, 0.3, 1).finished();
  const MatrixXd N = (MatrixXd(3, 2) << 0.5, 0.1, -0.2, 0.3, 0.1, -0.4).finished();
  REQUIRE(Eigen::SelfAdjointEigenSolver<MatrixXd>(Q - N * R.inverse() * N.transpose()).eigenvalues()(0) > 0);
  const DareResult res = solve_dare(A, B, Q, R, N);
  check_solution(A, B, Q, R, N, res, 1e-15);

  const Recursion rec = riccati_recursion(A, B, Q, R, N, 20000);
  REQUIRE(rec.converged);
  CHECK((rec.P - res.P).norm() <= 1e-12 * res.P.norm());

  const MatrixXd Abar = A - B * R.ldlt().solve(N.transpose());
  const MatrixXd Qbar = Q - N * R.ldlt().solve(N.transpose());
  const DareResult bar = solve_dare(Abar, B, 0.5 * (Qbar + Qbar.transpose()), R);
  CHECK((bar.P - res.P).norm() <= 1e-12 * res.P.norm());
  CHECK((bar.K + R.ldlt().solve(N.transpose()) - res.K).norm() <= 1e-12 * res.K.norm());

  // N = 0 given explicitly is the equation without N.
  const DareResult plain = solve_dare(A, B, Q, R);
  const DareResult zero = solve_dare(A, B, Q, R, MatrixXd::Zero(3, 2));
  CHECK((plain.P - zero.P).norm() <= 1e-14 * plain.P.norm());
  CHECK((plain.P - res.P).norm() > 1e-3 * plain.P.norm());  // N matters here

  // Q − NR⁻¹Nᵀ indefinite although Q ≻ 0: refused naming the combination.
  DareSolver solver(3, 2);
  solver.compute(A, B, Q, R, 3 * N);
  CHECK(solver.info() == DareStatus::q_not_positive_semidefinite);
  CHECK(contains(solver.result().message, "Q - N R^-1 N^T is not positive semidefinite"));
}

TEST_CASE("DARE: a singular A (eigenvalues of the pencil at 0 and infinity)") {
  // A nilpotent shift register: the pencil has infinite eigenvalues, never selected.
  const MatrixXd A = (MatrixXd(3, 3) << 0, 1, 0, 0, 0, 1, 0, 0, 0).finished();
  const MatrixXd B = (MatrixXd(3, 1) << 0, 0, 1).finished();
  const MatrixXd Q = MatrixXd::Identity(3, 3), R = scalar(0.5);
  const DareResult res = solve_dare(A, B, Q, R);
  check_solution(A, B, Q, R, zero_n(B), res, 1e-15);
  const Recursion rec = riccati_recursion(A, B, Q, R, zero_n(B), 1000);
  REQUIRE(rec.converged);
  CHECK((rec.P - res.P).norm() <= 1e-12 * res.P.norm());
}

TEST_CASE("DARE refusals are reported and not thrown with NaN results and solve_dare throws NoSolution") {
  const MatrixXd I2 = MatrixXd::Identity(2, 2);
  const auto refused = [](const DareSolver& s, DareStatus status, const std::string& part) {
    INFO(s.result().message);
    CHECK(s.info() == status);
    CHECK(s.result().status == status);
    CHECK(contains(s.result().message, part));
    CHECK(std::isnan(s.result().P(0, 0)));
    CHECK(std::isnan(s.result().K(0, 0)));
    CHECK(std::isnan(s.result().nres));
    CHECK_FALSE(s.result().accurate);
  };
  SUBCASE("R singular or indefinite") {
    DareSolver s(2, 2);
    const MatrixXd A = (MatrixXd(2, 2) << 1.2, 1, 0, 0.5).finished();
    s.compute(A, I2, I2, (MatrixXd(2, 2) << 1, 0, 0, 0).finished());
    refused(s, DareStatus::r_not_positive_definite, "R is not positive definite");
    s.compute(A, I2, I2, (MatrixXd(2, 2) << 1, 0, 0, -1).finished());
    refused(s, DareStatus::r_not_positive_definite, "R is not positive definite");
    s.compute(A, I2, I2, (MatrixXd(2, 2) << 1, 0, 0, 1e-300).finished());
    refused(s, DareStatus::r_not_positive_definite, "R is singular to working precision");
    CHECK_THROWS_AS(solve_dare(A, I2, I2, (MatrixXd(2, 2) << 1, 0, 0, 0).finished()), NoSolution);
  }
  SUBCASE("an uncontrollable unstable mode") {
    const MatrixXd A = Eigen::Vector2d(2, 0.5).asDiagonal();
    const MatrixXd B = (MatrixXd(2, 1) << 0, 1).finished();
    DareSolver s(2, 1);
    s.compute(A, B, I2, scalar(1));
    refused(s, DareStatus::not_stabilizable, "the mode 2+0i of A");
    try {
      solve_dare(A, B, I2, scalar(1));
      FAIL("solve_dare did not throw");
    } catch (const NoSolution& e) {
      CHECK(contains(e.what(), "solve_dare fails: (A, B) is not stabilizable"));
    }
    // The same mode made stable (|λ| = 0.9) is no obstacle.
    const MatrixXd As = Eigen::Vector2d(0.9, 0.5).asDiagonal();
    check_solution(As, B, I2, scalar(1), zero_n(B), solve_dare(As, B, I2, scalar(1)), 1e-15);
  }
  SUBCASE("an uncontrollable mode on the unit circle") {
    const MatrixXd A = Eigen::Vector2d(-1, 3).asDiagonal();
    const MatrixXd B = (MatrixXd(2, 1) << 0, 1).finished();
    DareSolver s(2, 1);
    s.compute(A, B, I2, scalar(1));
    refused(s, DareStatus::not_stabilizable, "(A, B) is not stabilizable");
  }
  SUBCASE("an uncontrollable rotation on the unit circle (B = 0)") {
    // The pencil's eigenvalues ±i are defective, rounding splits them by √ε, and the closed loop
    // A itself has modulus 1 (to 2e-16): it was returned with P = 2e15 I (6e7 I unrefined).
    const MatrixXd A = (MatrixXd(2, 2) << 0, 1, -1, 0).finished();
    for (const bool refine : {true, false}) {
      DareOptions o;
      o.refine = refine;
      DareSolver s(2, 1, o);
      s.compute(A, MatrixXd::Zero(2, 1), I2, scalar(1));
      refused(s, DareStatus::not_stabilizable, "the mode 0+1i of A (modulus 1) is uncontrollable");
    }
    DareSolver s(1, 1);
    s.compute(scalar(1), scalar(0), scalar(1), scalar(1));
    refused(s, DareStatus::not_stabilizable, "(A, B) is not stabilizable");
  }
  SUBCASE("an unobserved mode on the unit circle") {
    // a = ±1 with q = 0: the cost never sees the mode, the optimal gain is 0 and the pencil's
    // eigenvalue ±1 is on the circle.
    for (const double a : {1.0, -1.0}) {
      DareSolver s(1, 1);
      s.compute(scalar(a), scalar(1), scalar(0), scalar(1));
      refused(s, DareStatus::unit_circle_eigenvalues, "of the unit circle");
    }
    // A tolerance beyond the distance of the eigenvalues 0.5 and 2 from the circle refuses them.
    DareOptions wide;
    wide.unit_circle_tolerance = 0.6;
    DareSolver s(1, 1, wide);
    s.compute(scalar(0.5), scalar(1), scalar(0), scalar(1));
    refused(s, DareStatus::unit_circle_eigenvalues, "within 0.6 of the unit circle");
    // An unobserved rotation: the pencil's double eigenvalues e^{±iθ} are defective, rounding splits
    // them by about √ε, and the solution returned is the limit of stabilizing ones (as for the
    // CARE, care.h): its closed loop keeps the rotation on the circle to within that splitting.
    const double t = 0.3;
    MatrixXd A = MatrixXd::Zero(3, 3);
    A.topLeftCorner(2, 2) << std::cos(t), -std::sin(t), std::sin(t), std::cos(t);
    A(2, 2) = 0.5;
    const MatrixXd B = MatrixXd::Identity(3, 3).rightCols(2);
    const MatrixXd Q = Eigen::Vector3d(0, 0, 1).asDiagonal();
    DareSolver rotation(3, 2);
    rotation.compute(A, B, Q, MatrixXd::Identity(2, 2));
    if (rotation.info() == DareStatus::success) {
      CHECK(rotation.result().closed_loop_eigenvalues.cwiseAbs().maxCoeff() > 1 - 1e-7);
    } else {
      CHECK(rotation.info() == DareStatus::unit_circle_eigenvalues);
    }
  }
  SUBCASE("indefinite Q") {
    DareSolver s(2, 2);
    s.compute(0.5 * I2, I2, Eigen::Vector2d(1, -0.1).asDiagonal().toDenseMatrix(), I2);
    refused(s, DareStatus::q_not_positive_semidefinite, "Q is not positive semidefinite (eigenvalue -0.1");
  }
}

TEST_CASE("DARE caller errors throw InvalidArgument") {
  const MatrixXd A = MatrixXd::Identity(2, 2), B = MatrixXd::Ones(2, 1), Q = MatrixXd::Identity(2, 2);
  const MatrixXd R = scalar(1);
  DareSolver s(2, 1);
  CHECK_THROWS_AS(s.compute(MatrixXd::Identity(3, 3), B, Q, R), InvalidArgument);
  CHECK_THROWS_AS(s.compute(A, MatrixXd::Ones(2, 2), Q, R), InvalidArgument);
  CHECK_THROWS_AS(s.compute(A, B, MatrixXd::Identity(3, 3), R), InvalidArgument);
  CHECK_THROWS_AS(s.compute(A, B, Q, MatrixXd::Identity(2, 2)), InvalidArgument);
  CHECK_THROWS_AS(s.compute(A, B, Q, R, MatrixXd::Ones(1, 2)), InvalidArgument);
  MatrixXd bad = A;
  bad(0, 1) = std::nan("");
  CHECK_THROWS_AS(s.compute(bad, B, Q, R), InvalidArgument);
  bad(0, 1) = INFINITY;
  CHECK_THROWS_AS(s.compute(A, B, bad, R), InvalidArgument);
  CHECK_THROWS_AS(s.compute(A, B, (MatrixXd(2, 2) << 1, 0.5, 0, 1).finished(), R), InvalidArgument);
  try {
    s.compute(A, B, (MatrixXd(2, 2) << 1, 0.5, 0, 1).finished(), R);
  } catch (const InvalidArgument& e) {
    CHECK(contains(e.what(), "DareSolver::compute: Q is not symmetric"));
  }
  CHECK_THROWS_AS(DareSolver(0, 1), InvalidArgument);
  CHECK_THROWS_AS(DareSolver(1, 0), InvalidArgument);
  CHECK_THROWS_AS(solve_dare(MatrixXd(0, 0), MatrixXd(0, 0), MatrixXd(0, 0), MatrixXd(0, 0)), InvalidArgument);
  CHECK_THROWS_AS(solve_dare(A, B, Q, R, MatrixXd::Ones(2, 3)), InvalidArgument);
  CHECK_THROWS_AS(dare_relative_residual(A, B, Q, R, MatrixXd(), MatrixXd::Identity(3, 3)), InvalidArgument);
}

TEST_CASE("DARE refinement lowers or keeps nres and without it nres is the direct solution's") {
  require_data();
  int improved = 0;
  for (const std::string& name : testing::carex_case_names()) {
    const testing::CarexCase c = testing::load_carex(name);
    if (c.A.rows() > 60) continue;
    CAPTURE(name);
    const double a_norm = c.A.cwiseAbs().colwise().sum().maxCoeff();
    const Discrete sys = discretize(c.A, c.B, a_norm <= 10 ? 0.1 : 1 / a_norm);
    DareOptions direct_options;
    direct_options.refine = false;
    DareSolver direct(c.A.rows(), c.B.cols(), direct_options), refined(c.A.rows(), c.B.cols());
    if (direct.compute(sys.A, sys.B, c.Q, c.R).info() != DareStatus::success) continue;
    REQUIRE(refined.compute(sys.A, sys.B, c.Q, c.R).info() == DareStatus::success);
    CHECK(direct.result().refinement_steps == 0);
    CHECK(direct.result().nres == direct.result().nres_direct);
    CHECK(refined.result().nres_direct == direct.result().nres);
    CHECK(refined.result().nres <= refined.result().nres_direct);
    CHECK((refined.result().refinement_steps > 0) == (refined.result().nres < refined.result().nres_direct));
    if (refined.result().nres < refined.result().nres_direct) ++improved;
  }
  CHECK(improved >= 1);
}

TEST_CASE("DARE options: balancing agrees with none and the solver is reusable") {
  const MatrixXd A = (MatrixXd(3, 3) << 1.05, 1e3, 0, 0, 0.98, 1e-3, 1e2, 0, 0.7).finished();
  const MatrixXd B = (MatrixXd(3, 1) << 0, 0, 1).finished();
  const MatrixXd Q = Eigen::Vector3d(1e4, 1, 1e-2).asDiagonal();
  const MatrixXd R = scalar(1e-2);
  DareOptions plain;
  plain.balance = false;
  const DareResult balanced = solve_dare(A, B, Q, R), unbalanced = solve_dare(A, B, Q, R, plain);
  check_solution(A, B, Q, R, zero_n(B), balanced, 1e-14);
  check_solution(A, B, Q, R, zero_n(B), unbalanced, 1e-14);
  CHECK((balanced.P - unbalanced.P).norm() <= 1e-10 * balanced.P.norm());

  // One solver, two systems, then the first again: the same answer as a fresh solve.
  DareSolver s(3, 1);
  const DareResult first = s.compute(A, B, Q, R).result();
  s.compute(0.5 * A, B, Q, R);
  CHECK(s.info() == DareStatus::success);
  CHECK((s.result().P - first.P).norm() > 1e-6 * first.P.norm());
  s.compute(A, MatrixXd::Zero(3, 1), Q, R);  // a refusal in between
  CHECK(s.info() == DareStatus::not_stabilizable);
  s.compute(A, B, Q, R);
  CHECK(s.info() == DareStatus::success);
  CHECK(s.result().message.empty());
  CHECK((s.result().P - first.P).norm() == 0.0);
  CHECK(s.n() == 3);
  CHECK(s.m() == 1);
  DareOptions o;
  o.refine = false;
  s.set_options(o);
  CHECK_FALSE(s.options().refine);
  CHECK(s.compute(A, B, Q, R).result().refinement_steps == 0);
  CHECK(std::string(to_string(DareStatus::unit_circle_eigenvalues)) == "unit_circle_eigenvalues");
  CHECK(std::string(to_string(DareStatus::success)) == "success");
}

}  // namespace
}  // namespace bipedlqr
