// A limping gait (runtime/gait_design/limping_gait.h): the left knee's actuator failed free, the
// walk a cycle of two steps whose passive joint follows its zero dynamics. Checked against the
// walk's impact map, the free variant's own dynamics re-simulated, and a Richardson difference.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "runtime/common/error.h"
#include "runtime/gait_design/gait_design.h"
#include "runtime/gait_design/limping_gait.h"
#include "tests/gait_design/difference_check.h"

using namespace bipedlqr;
using namespace bipedlqr::gait_design;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using gait_design_test::relative_difference;

namespace {

GaitDesignOptions limping_options() {
  GaitDesignOptions o;
  o.model = "leines2010";
  o.torque_limit = 60.0;
  o.free_joint = "left_knee";
  o.samples = 20;
  o.starts = 1;
  return o;
}

}  // namespace

TEST_CASE("limping gait: the passive joint's torque is zero along the motion (the zero dynamics)") {
  const LimpingGaitProblem problem(limping_options());
  std::mt19937_64 rng(5);
  const VectorXd x = problem.perturbed_guess(rng, 0.02);
  const LimpingGaitProblem::Motion mo = problem.motion(x);
  for (int k = 0; k < 2; ++k) {
    const Variant& v = problem.phase(k).variant();
    const int p = problem.passive_index(k);
    CHECK(std::string(v.coordinate_names[p]) == "left_knee");
    double worst = 0, peak = 0;
    for (Eigen::Index r = 0; r < mo.q[k].rows(); ++r) {
      const VectorXd q = mo.q[k].row(r).transpose(), qd = mo.qd[k].row(r).transpose(),
                     qdd = mo.qdd[k].row(r).transpose();
      VectorXd tau(v.num_q);
      v.inverse_dynamics(q.data(), qd.data(), qdd.data(), nullptr, tau.data());
      worst = std::max(worst, std::abs(tau[p]));
      peak = std::max(peak, tau.cwiseAbs().maxCoeff());
    }
    CHECK(worst < 1e-9 * std::max(1.0, peak));
  }
}

TEST_CASE("limping gait: the gradients against a Richardson-extrapolated difference (relative 1e-6)") {
  const LimpingGaitProblem problem(limping_options());
  std::mt19937_64 rng(9);
  const VectorXd x = problem.perturbed_guess(rng, 0.02);
  VectorXd g, g1, g2;
  MatrixXd Ji, Je, Ji1, Je1, Ji2, Je2;
  problem.gradients(x, g, Ji, Je);
  problem.gradients(x, g1, Ji1, Je1, 1e-3);
  problem.gradients(x, g2, Ji2, Je2, 5e-4);
  CHECK(relative_difference(g, (4 * g2 - g1) / 3) < 1e-6);
  CHECK(relative_difference(Ji, (4 * Ji2 - Ji1) / 3) < 1e-6);
  CHECK(relative_difference(Je, (4 * Je2 - Je1) / 3) < 1e-6);
}

TEST_CASE("limping gait: designed with the left knee free, periodic over two steps, re-simulated on the free model") {
  const GaitDesignResult r = design_gait(limping_options());
  MESSAGE("limping: cost " << r.margins.cost << " over two steps, passive fit " << r.passive_fit_error
                           << " rad, re-simulation deviation " << r.verification.max_deviation << ", periodicity "
                           << r.verification.margins.periodicity_error << ", " << r.wall_time_s << " s");
  REQUIRE(r.feasible);
  REQUIRE(r.next_conditions);
  CHECK(r.conditions.joint_names.front() == "right_knee");       // right SSP's coordinates
  CHECK(r.next_conditions->joint_names.front() == "left_knee");  // left SSP's: its own gait, not the mirror
  CHECK(r.margins.periodicity_error < 1e-8);                     // the design's equality
  // The free variant's own dynamics, driven to realize the actuated joints' motion, follow the
  // design's zero dynamics, and the cycle closes through the impact.
  REQUIRE(r.verification.completed);
  CHECK(r.verification.max_deviation < 1e-3);
  CHECK(r.verification.margins.periodicity_error < 1e-5);
  CHECK(r.verification.margins.max_torque_ratio <= 1 + 1e-3);
  CHECK(r.verification.margins.min_normal_force_n > 0);
  CHECK(r.verification_failures.empty());
  CHECK(r.passive_fit_error < 1e-3);
  // Limping costs more than walking: two healthy steps of the same gait cost 2 × one.
  GaitDesignOptions healthy = limping_options();
  healthy.free_joint.clear();
  const GaitDesignResult h = design_gait(healthy);
  REQUIRE(h.feasible);
  MESSAGE("two healthy steps " << 2 * h.margins.cost);
  CHECK(r.margins.cost > 2 * h.margins.cost);
}

TEST_CASE("limping gait: a joint that is not a joint of both phases is refused, naming it") {
  GaitDesignOptions o = limping_options();
  o.free_joint = "right_ankle";
  CHECK_THROWS_WITH_AS(validate(o), doctest::Contains("right_ankle"), InvalidArgument);
  o.free_joint = "elbow";
  CHECK_THROWS_WITH_AS(validate(o), doctest::Contains("--free"), InvalidArgument);
}
