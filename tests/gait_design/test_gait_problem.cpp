// The gait design problem's pieces: the parametrization's periodicity through the impact, and the
// finite-difference gradients against a Richardson-extrapolated difference.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "runtime/common/error.h"
#include "runtime/gait/gait.h"
#include "runtime/gait_design/gait_problem.h"
#include "runtime/walk/impact.h"
#include "tests/gait_design/difference_check.h"

using namespace bipedlqr;
using namespace bipedlqr::gait_design;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using gait_design_test::relative_difference;

namespace {

GaitDesignOptions default_options() {
  GaitDesignOptions o;
  o.model = "leines2010";
  o.torque_limit = 150.0;
  return o;
}

}  // namespace

TEST_CASE("gait_design: every gait of the family is periodic through the impact (an independent impact map)") {
  const GaitProblem problem(default_options());
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 3; ++trial) {
    const VectorXd x = problem.perturbed_guess(rng, 0.05);
    const gait::Gait right(problem.conditions(x), problem.options().duration);
    const Variant& v = problem.variant();
    const double T = right.duration();
    const ImpactResult impact = impact_map(v, right.position(T), right.velocity(T));
    // The other phase walks the mirror: its coordinate "left_knee" follows the right gait's "right_knee".
    const Variant& other = find_variant(find_model("leines2010"), v.touchdown_phase);
    const gait::Gait left(gait::mirror(right.conditions()), T);
    double error = 0;
    for (int i = 0; i < other.num_q; ++i) {
      const int j = left.joint_index(other.coordinate_names[i]);
      error = std::max(
          {error, std::abs(left.position(0)[j] - impact.q_plus[i]), std::abs(left.velocity(0)[j] - impact.qd_plus[i])});
    }
    CHECK(error < 1e-12);
    CHECK(problem.evaluate(x).margins.periodicity_error < 1e-12);
  }
}

TEST_CASE("gait_design: the gradients against a Richardson-extrapolated central difference (relative 1e-6)") {
  for (GaitObjective objective : {GaitObjective::torque, GaitObjective::energy}) {
    GaitDesignOptions o = default_options();
    o.objective = objective;
    const GaitProblem problem(o);
    std::mt19937_64 rng(3);
    const VectorXd x = problem.perturbed_guess(rng, 0.03);
    VectorXd g;
    MatrixXd Ji, Je;
    problem.gradients(x, g, Ji, Je);
    // Richardson: D(h) and D(h/2) central, (4 D(h/2) − D(h)) / 3 is accurate to O(h⁴).
    VectorXd g1, g2;
    MatrixXd Ji1, Ji2, Je1, Je2;
    problem.gradients(x, g1, Ji1, Je1, 1e-3);
    problem.gradients(x, g2, Ji2, Je2, 5e-4);
    const VectorXd gr = (4 * g2 - g1) / 3;
    const MatrixXd Jir = (4 * Ji2 - Ji1) / 3, Jer = (4 * Je2 - Je1) / 3;
    INFO("objective " << to_string(objective));
    CHECK(relative_difference(g, gr) < 1e-6);
    CHECK(relative_difference(Ji, Jir) < 1e-6);
    CHECK(relative_difference(Je, Jer) < 1e-6);
    // The check itself can fail: a gradient of the wrong sign or scale is far off.
    CHECK(relative_difference(1.01 * g, gr) > 1e-6);
  }
}

TEST_CASE("gait_design: options out of range are refused naming the option") {
  auto refused = [](auto change, const char* option) {
    GaitDesignOptions o = default_options();
    change(o);
    try {
      validate(o);
      return false;
    } catch (const InvalidArgument& e) {
      return std::string(e.what()).find(option) != std::string::npos;
    }
  };
  CHECK(refused([](GaitDesignOptions& o) { o.step_length = -0.1; }, "--step-length"));
  CHECK(refused([](GaitDesignOptions& o) { o.duration = 0; }, "--duration"));
  CHECK(refused([](GaitDesignOptions& o) { o.degree = 2; }, "--degree"));
  CHECK(refused([](GaitDesignOptions& o) { o.friction = 0; }, "--friction"));
  CHECK(refused([](GaitDesignOptions& o) { o.torque_limit = -1; }, "--torque-limit"));
  CHECK(refused([](GaitDesignOptions& o) { o.samples = 7; }, "--samples"));
  CHECK(refused([](GaitDesignOptions& o) { o.phase = "right_ssp_free_left_knee"; }, "--phase"));
  CHECK(refused([](GaitDesignOptions& o) { o.model = "no-such-model"; }, "no-such-model"));
}
