// Tests of the LQR API (runtime/riccati/lqr.h).
#include "runtime/riccati/lqr.h"

#include <cmath>

#include <doctest/doctest.h>
#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "tests/riccati/care_oracle.h"
#include "tests/riccati/test_systems.h"

namespace bipedlqr {
namespace {

using Eigen::MatrixXd;

TEST_CASE("lqr: is the CARE solution, with and without N") {
  const auto sys = testing::biped_like_10x5();
  const MatrixXd Q = MatrixXd::Identity(10, 10), R = 0.1 * MatrixXd::Identity(5, 5);
  const CareResult a = lqr(sys.A, sys.B, Q, R);
  const CareResult b = solve_care(sys.A, sys.B, Q, R);
  CHECK(a.K == b.K);
  CHECK(a.P == b.P);
  const MatrixXd N = 0.01 * MatrixXd::Ones(10, 5);  // Q − NR⁻¹Nᵀ = I − 0.005·11ᵀ ≻ 0
  CHECK(lqr(sys.A, sys.B, Q, R, N).K == solve_care(sys.A, sys.B, Q, R, N).K);
}

TEST_CASE("lqr: u = K(r - x) drives a double integrator to the reference") {
  // ẋ = Ax + BK(r − x): the equilibrium (A − BK)x* = −BKr is x* = r for a position reference.
  const auto sys = testing::double_integrator(2.0);
  const CareResult res = lqr(sys.A, sys.B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  const Eigen::Vector2d r(0.7, 0.0);
  const Eigen::Vector2d x_star = (sys.A - sys.B * res.K).partialPivLu().solve(-sys.B * res.K * r);
  CHECK((x_star - r).norm() <= 1e-14);
  // The gain is positive on the error: pushing forward when behind.
  CHECK(res.K(0, 0) > 0);
}

TEST_CASE("lqr_identity_weights: Q = I, R = gamma I") {
  const auto sys = testing::biped_like_10x5();
  const CareResult a = lqr_identity_weights(sys.A, sys.B, 1e-7);
  const CareResult b = lqr(sys.A, sys.B, MatrixXd::Identity(10, 10), 1e-7 * MatrixXd::Identity(5, 5));
  CHECK(a.K == b.K);
  CHECK_THROWS_AS(lqr_identity_weights(sys.A, sys.B, 0.0), InvalidArgument);
  CHECK_THROWS_AS(lqr_identity_weights(sys.A, sys.B, -1.0), InvalidArgument);
  CHECK_THROWS_AS(lqr_identity_weights(sys.A, sys.B, std::nan("")), InvalidArgument);
}

TEST_CASE("lqr: refusals name lqr and the cause") {
  const MatrixXd A = (MatrixXd(2, 2) << 1, -1, 0, 2).finished();
  const MatrixXd B = (MatrixXd(2, 1) << 1, -1).finished();
  CHECK_THROWS_WITH_AS(lqr(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1)),
                       doctest::Contains("lqr fails: (A, B) is not stabilizable"), NoSolution);
  CHECK_THROWS_WITH_AS(lqr_identity_weights(A, B, 1.0),
                       doctest::Contains("lqr_identity_weights fails: (A, B) is not stabilizable"), NoSolution);
  CHECK_THROWS_AS(lqr(A, B, MatrixXd::Identity(3, 3), MatrixXd::Identity(1, 1)), InvalidArgument);
}

// Issue 4's biped test, on the 10-state/5-input stand-in until the linearization lands: for
// γ from 1 to 1e-12, nres ≤ 1e-10 with refinement, Hamiltonian and pencil agree.
TEST_CASE("lqr: gamma sweep 1 .. 1e-12 on the 10x5 biped stand-in reaches nres <= 1e-10") {
  const auto sys = testing::biped_like_10x5();
  testing::verify_identity_weight_sweep(sys.A, sys.B, testing::issue4_gammas(), 1e-10, 1e-8);
}

}  // namespace
}  // namespace bipedlqr
