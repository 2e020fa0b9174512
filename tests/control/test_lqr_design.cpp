// design_lqr: the weights it solves with, the gain it packages, the reduced and locked designs, and
// what it refuses.
#include <doctest/doctest.h>

#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "runtime/control/lqr_design.h"
#include "runtime/preset/thesis.h"

using namespace bipedlqr;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

const Model& leines() { return find_model("leines2010"); }
gait::Gait right_gait() { return thesis::gait(leines(), "right_ssp"); }

LqrDesignOptions options(double gamma) {
  LqrDesignOptions o;
  o.gamma = gamma;
  o.linearization = thesis::linearization_options();
  return o;
}

double max_real(const Eigen::VectorXcd& v) { return v.real().maxCoeff(); }

}  // namespace

TEST_CASE("Q = I and R = γI by default; the gain is R⁻¹BᵀP and stabilizes the linearization") {
  const LqrDesign d = design_lqr(leines(), "right_ssp", right_gait(), options(1e-7));
  REQUIRE(d.Q.rows() == 10);
  CHECK(d.Q.isApprox(MatrixXd::Identity(10, 10)));
  CHECK(d.R.isApprox(1e-7 * MatrixXd::Identity(5, 5)));
  const MatrixXd K = d.R.ldlt().solve(d.linear.B.transpose() * d.care.P);
  CHECK((K - d.care.K).norm() <= 1e-9 * d.care.K.norm());
  const Eigen::VectorXcd eig = (d.linear.A - d.linear.B * d.care.K).eigenvalues();
  CHECK(max_real(eig) < 0);
  CHECK(d.care.nres < 1e-10);
  // The controller simulate() takes: the same gain, named states and inputs, the operating torque.
  CHECK(d.controller.K == d.care.K);
  CHECK(d.controller.state_names == d.linear.state_names);
  CHECK(d.controller.input_names == d.linear.input_names);
  CHECK(d.controller.u_star == d.linear.u_star);
}

TEST_CASE("weights by name serve every design: a name the design lacks is ignored") {
  LqrDesignOptions o = options(1e-6);
  o.q_by_state = {{"q:right_knee", 5.0}, {"qd:left_knee", 0.5}, {"q:nose", 7.0}};
  o.r_by_input = {{"right_ankle", 3.0}, {"left_knee", 2.0}};
  const LqrDesign full = design_lqr(leines(), "right_ssp", right_gait(), o);
  CHECK(full.Q(0, 0) == 5.0);  // q:right_knee is the first state
  CHECK(full.Q(9, 9) == 0.5);  // qd:left_knee the last
  CHECK(full.Q(1, 1) == 1.0);
  CHECK(full.R(3, 3) == doctest::Approx(3e-6));  // right_ankle is the fourth input
  CHECK(full.R(4, 4) == doctest::Approx(2e-6));
  o.reduced = true;
  const LqrDesign reduced = design_lqr(leines(), "right_ssp_free_left_knee", right_gait(), o);
  REQUIRE(reduced.care.K.rows() == 4);
  REQUIRE(reduced.care.K.cols() == 8);
  for (const std::string& s : reduced.linear.state_names) CHECK(s.find("left_knee") == std::string::npos);
  CHECK(reduced.R(3, 3) == doctest::Approx(3e-6));
  // An explicit diagonal wins over the names.
  o.reduced = false;
  o.q_diag = VectorXd::Constant(10, 2.0);
  CHECK(design_lqr(leines(), "right_ssp", right_gait(), o).Q.isApprox(2.0 * MatrixXd::Identity(10, 10)));
}

TEST_CASE("a locked variant is designed at its lock angle, default the gait's angle at t") {
  const LqrDesign d = design_lqr(leines(), "right_ssp_locked_left_knee", right_gait(), options(1e-7));
  CHECK(d.care.K.rows() == 4);
  CHECK(d.care.K.cols() == 8);
  REQUIRE(d.linear.params.size() == 1);
  CHECK(d.linear.params[0] == doctest::Approx(-0.6632));  // q0 of the left knee (Table 4)
  CHECK(max_real(d.care.closed_loop_eigenvalues) < 0);
}

TEST_CASE("bad options are refused; a weight set with no stabilizing solution is a NoSolution") {
  LqrDesignOptions o = options(0);
  CHECK_THROWS_AS(design_lqr(leines(), "right_ssp", right_gait(), o), InvalidArgument);
  o = options(1e-7);
  o.q_diag = VectorXd::Ones(9);
  CHECK_THROWS_WITH_AS(design_lqr(leines(), "right_ssp", right_gait(), o), doctest::Contains("needs 10"),
                       InvalidArgument);
  o = options(1e-7);
  o.r_by_input = {{"right_knee", -1.0}};
  CHECK_THROWS_WITH_AS(design_lqr(leines(), "right_ssp", right_gait(), o), doctest::Contains("right_knee"),
                       InvalidArgument);
  o = options(1e-7);
  o.reduced = true;
  CHECK_THROWS_WITH_AS(design_lqr(leines(), "right_ssp", right_gait(), o), doctest::Contains("free variant"),
                       InvalidArgument);
  CHECK_THROWS_AS(design_lqr(leines(), "no_such_variant", right_gait(), options(1e-7)), InvalidArgument);
  // Q = 0: the swing leg hangs like a pendulum, whose undamped modes put Hamiltonian eigenvalues on
  // the imaginary axis.
  o = options(1e-7);
  o.q_diag = VectorXd::Zero(10);
  CHECK_THROWS_AS(design_lqr(leines(), "right_ssp", right_gait(), o), NoSolution);
}
