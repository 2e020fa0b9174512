// The CAREX benchmark collection (SLICOT BB01AD, 33 cases) against SLICOT SB02OD's solutions
// recorded in tests/data/carex.
#include "tests/riccati/carex.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>

#include <doctest/doctest.h>
#include <Eigen/Dense>

#include "runtime/riccati/care.h"
#include "runtime/riccati/care_residual.h"
#include "tests/riccati/care_oracle.h"

namespace bipedlqr {
namespace {

using testing::CarexCase;
using testing::load_carex;

// Cases with their own test case below.
const std::set<std::string> kSpecial = {"carex-2-8-eps1e-08", "carex-4-4"};

void require_data() {
  REQUIRE_MESSAGE(testing::carex_available(), "CAREX data not found at ", testing::carex_directory(),
                  ": the repository ships it in tests/data/carex (or configure "
                  "-DBIPEDLQR_CAREX_DIR=...)");
}

TEST_CASE("CAREX: the collection is present and complete") {
  require_data();
  CHECK(testing::carex_case_names().size() == 33);
}

// Wherever SB02OD succeeded our nres is no worse than its (or ≤ 1e-12), 10× better wherever it
// was inaccurate (nres > 1e-8: 1.6, 2.1, 2.1 ε = 1e-8 at 0.15, 2.2, 2.2 ε = 1e-12, 2.7 ε = 1e-8,
// 4.1 and 4.1 n = 30 at 1e-3); where the exact solution is known our relative error is no
// worse than SB02OD's (or ≤ 1e-13). Four cases have an indefinite Q (1.3 and 1.4, whose data are
// rounded to a few digits, and the H∞ problems 2.5): the default refuses them with that reason,
// and allow_indefinite_q solves them.
TEST_CASE("CAREX: every case at least as accurate as SLICOT SB02OD") {
  require_data();
  int checked = 0, indefinite = 0;
  for (const auto& name : testing::carex_case_names()) {
    if (kSpecial.count(name) != 0) continue;
    const CarexCase c = load_carex(name);
    CAPTURE(name);
    REQUIRE(c.sb02od_info == 0);
    testing::OracleExpectations expect;
    expect.max_nres = std::max(c.sb02od_nres, 1e-12);
    if (c.sb02od_nres > 1e-8) expect.max_nres = c.sb02od_nres / 10;
    CareOptions options;
    const Eigen::VectorXd q_eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(c.Q).eigenvalues();
    const double q_min = q_eig(0);
    if (q_min < -1e-10 * q_eig.cwiseAbs().maxCoeff()) {
      CAPTURE(q_min);
      CareSolver solver(c.A.rows(), c.B.cols());
      CHECK(solver.compute(c.A, c.B, c.Q, c.R).info() == CareStatus::q_not_positive_semidefinite);
      options.allow_indefinite_q = true;
      expect.positive_semidefinite = false;
      ++indefinite;
    }
    const CareResult res = testing::solve_care_and_verify(c.A, c.B, c.Q, c.R, Eigen::MatrixXd(), options, expect);
    if (c.X_exact && c.sb02od_X) {
      const double ours = (res.P - *c.X_exact).norm() / c.X_exact->norm();
      const double theirs = (*c.sb02od_X - *c.X_exact).norm() / c.X_exact->norm();
      CHECK(ours <= std::max(theirs, 1e-13));
    }
    ++checked;
  }
  CHECK(checked == 31);
  CHECK(indefinite == 4);
}

TEST_CASE("CAREX: the two hard cases SB02OD gets wrong, by name") {
  require_data();
  // 2.1 with ε = 1e-8: (A, B) nearly unstabilizable, ‖X‖ = 2e16; SB02OD: nres 0.15, relerr 0.27.
  // 4.1 with n = 30: ill-conditioned; SB02OD: nres 1.2e-3.
  for (const char* name : {"carex-2-1-eps1e-08", "carex-4-1-n30"}) {
    CAPTURE(name);
    const CarexCase c = load_carex(name);
    const CareResult res = solve_care(c.A, c.B, c.Q, c.R);
    CHECK(res.nres <= c.sb02od_nres / 10);
    CHECK(res.nres <= 1e-14);
  }
}

TEST_CASE("CAREX 2.5: indefinite Q is refused by default and solved on request") {
  // An H-infinity-type equation (Q indefinite) whose Hamiltonian has eigenvalues ±i, defective:
  // rounding splits them by ≈ √ε, so they are numerically off the axis.
  require_data();
  const CarexCase c = load_carex("carex-2-5");
  CareSolver solver(c.A.rows(), c.B.cols());
  CHECK(solver.compute(c.A, c.B, c.Q, c.R).info() == CareStatus::q_not_positive_semidefinite);
  CHECK(solver.result().message.find("Q is not positive semidefinite") != std::string::npos);
  CareOptions options;
  options.allow_indefinite_q = true;
  testing::OracleExpectations expect;
  expect.max_nres = std::max(c.sb02od_nres, 1e-12);
  const CareResult res = testing::solve_care_and_verify(c.A, c.B, c.Q, c.R, Eigen::MatrixXd(), options, expect);
  REQUIRE(c.X_exact);
  const double relerr = (res.P - *c.X_exact).norm() / c.X_exact->norm();
  CHECK(relerr <= 1e-7);  // √ε-sensitive: SB02OD's is 3.2e-8
}

TEST_CASE("CAREX 2.8 with eps = 1e-8: refused, the closed loop is numerically on the axis") {
  // The two oscillators −ε ± i and ε ± i share one input: as ε → 0 the pair is uncontrollable,
  // and the stabilizing closed loop has eigenvalues ≈ −ε²/2 ± i = −5e-17 ± i, below the rounding
  // level of ‖H‖ ≈ 6. SB02OD returns an X whose closed loop has max Re = −2.6e-16, i.e. stable
  // only to within rounding; our solver refuses with the reason.
  require_data();
  const CarexCase c = load_carex("carex-2-8-eps1e-08");
  for (const CareMethod method : {CareMethod::hamiltonian, CareMethod::pencil}) {
    CareOptions options;
    options.method = method;
    CareSolver solver(c.A.rows(), c.B.cols(), options);
    CHECK(solver.compute(c.A, c.B, c.Q, c.R).info() == CareStatus::imaginary_axis_eigenvalues);
    INFO(solver.result().message);
    CHECK(solver.result().message.find("of the imaginary axis") != std::string::npos);
  }
  // With ε = 1e-6 the closed loop sits at −5e-13 ± i, resolvable: solved.
  const CarexCase easier = load_carex("carex-2-8");
  testing::solve_care_and_verify(easier.A, easier.B, easier.Q, easier.R);
}

// 4.4 (rotating axle, n = 421, m = 211): ‖A‖_F ≈ 6e11, entries from 1.5e-4 to 3.3e11. SB02OD
// fails (INFO = 4) and its Hamiltonian fallback returns nres ≈ 1. Balancing plus one Newton step
// reaches the floor of double precision for this metric: |A|ᵀ|P| + |P||A| exceeds AᵀP + PA by
// 1e12, so rounding P itself to double already costs nres ≈ 1e-5. The result says so: not
// accurate at the default nres_tolerance 1e-8, with nres_floor ≈ nres (both 1.6e-5).
TEST_CASE("CAREX 4.4: solved to the rounding floor of its residual") {
  require_data();
  const CarexCase c = load_carex("carex-4-4");
  REQUIRE(c.sb02od_info != 0);
  CareSolver solver(c.A.rows(), c.B.cols());
  solver.compute(c.A, c.B, c.Q, c.R);
  INFO(solver.result().message);
  REQUIRE(solver.info() == CareStatus::success);
  const CareResult& res = solver.result();
  CHECK(res.P == res.P.transpose());
  CHECK(res.closed_loop_eigenvalues.real().maxCoeff() < 0);
  CHECK(res.nres <= 1e-4);
  CHECK(res.refinement_steps >= 1);
  // The floor: the same P with every entry perturbed by about one rounding error.
  Eigen::MatrixXd P = res.P;
  std::mt19937 generator(4);
  std::uniform_real_distribution<double> unit(-1, 1);
  for (Eigen::Index j = 0; j < P.cols(); ++j) {
    for (Eigen::Index i = 0; i <= j; ++i) {
      P(i, j) *= 1 + 1.1e-16 * unit(generator);
      P(j, i) = P(i, j);
    }
  }
  const double floor = care_relative_residual(c.A, c.B, c.Q, c.R, P);
  CAPTURE(floor);
  CHECK(res.nres <= floor);
  // The reported floor: the measured one (one-ulp moves scaled to rounding) to a factor 1.5, and
  // the nres reached within a factor 2 of it.
  CHECK_FALSE(res.accurate);
  const double measured = testing::measured_nres_floor(c.A, c.B, c.Q, c.R, res.P, 2);
  CAPTURE(res.nres_floor);
  CAPTURE(measured);
  CHECK(res.nres_floor <= 1.5 * measured);
  CHECK(res.nres_floor >= measured / 1.5);
  CHECK(res.nres <= 2 * res.nres_floor);
  CHECK(res.nres_floor > 1e-6);
}

}  // namespace
}  // namespace bipedlqr
