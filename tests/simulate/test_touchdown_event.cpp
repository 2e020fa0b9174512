// Touchdown as an event: located where the swing foot's height crosses zero, to the integrator's
// accuracy, converging as the tolerances shrink; a step that outlasts its gait; bad options.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "runtime/gait/gait.h"
#include "runtime/linearize/linearize.h"
#include "runtime/preset/thesis.h"
#include "runtime/riccati/lqr.h"
#include "runtime/simulate/simulate.h"

using namespace bipedlqr;
using Eigen::VectorXd;

namespace {

const Model& leines() { return find_model("leines2010"); }
gait::Gait right_gait() { return gait::Gait(thesis::right_ssp_conditions(), thesis::kSspDuration); }

ControllerDesign controller(double gamma) {
  const LinearModel lm = linearize_at(find_variant(leines(), "right_ssp"), right_gait(), 0.0, LinearizationOptions{});
  const CareResult r = lqr_identity_weights(lm.A, lm.B, gamma);
  return ControllerDesign{r.K, lm.state_names, lm.input_names, lm.u_star, "full"};
}

SimulationOptions touchdown_options() {
  SimulationOptions o;
  o.duration = thesis::kSspDuration;
  o.step = thesis::kStep;
  o.min_hip_height = thesis::kMinHipHeight;
  o.touchdown = TouchdownEvent{};
  return o;
}

// The swing foot's height and the position of every point at a phase state.
double swing_height(const VectorXd& x) {
  const Variant& v = find_variant(leines(), "right_ssp");
  std::vector<double> P(2 * static_cast<std::size_t>(v.num_points));
  v.joint_positions(x.data(), nullptr, P.data());
  return P.back();
}

}  // namespace

TEST_CASE("touchdown ends the step where the generated swing-foot height is zero") {
  const ControllerDesign c = controller(1e-7);
  SimulationOptions o = touchdown_options();
  const SimulationResult r = simulate(leines(), "right_ssp", right_gait(), {{0.0, c}}, {}, o);
  INFO(r.failure);
  REQUIRE(r.completed);
  REQUIRE(r.touchdown.has_value());
  const TouchdownState& td = *r.touchdown;
  CHECK(td.time > o.touchdown->min_fraction * o.duration);
  CHECK(td.time < o.duration * (1 + o.touchdown->max_overrun));
  // The reported state is the run's last sample and has the foot on the ground.
  CHECK(r.trajectory.time[r.trajectory.num_samples() - 1] == td.time);
  CHECK(std::abs(swing_height(td.x)) < 1e-9);
  CHECK(std::abs(td.height - swing_height(td.x)) < 1e-15);
  // It is the first downward crossing since the watch began (the thesis' gait drags the swing foot
  // below the ground line in the step's first half: that is scuffing, not a touchdown), and the
  // sample before it has the foot above the ground.
  const int last = r.trajectory.num_samples() - 1;
  auto height_at = [&](int i) { return swing_height(r.trajectory.state.row(i).transpose()); };
  for (int i = 0; i + 1 < last; ++i)
    if (r.trajectory.time[i] >= o.touchdown->min_fraction * o.duration - 1e-12)
      CHECK_FALSE((height_at(i) > 0 && height_at(i + 1) <= 0));
  CHECK(height_at(last - 1) > 0);
}

TEST_CASE("the touchdown time converges as the tolerances shrink") {
  const ControllerDesign c = controller(1e-7);
  auto touchdown_time = [&](double rtol) {
    SimulationOptions o = touchdown_options();
    o.integrator.rtol = rtol;
    o.integrator.atol = rtol * 1e-2;
    const SimulationResult r = simulate(leines(), "right_ssp", right_gait(), {{0.0, c}}, {}, o);
    REQUIRE(r.touchdown.has_value());
    return r.touchdown->time;
  };
  const double reference = touchdown_time(1e-12);
  std::vector<double> tolerances = {1e-4, 1e-5, 1e-6, 1e-7, 1e-8}, errors;
  for (double tol : tolerances) errors.push_back(std::abs(touchdown_time(tol) - reference));
  for (std::size_t k = 0; k < errors.size(); ++k) MESSAGE("rtol " << tolerances[k] << ": |Δt| = " << errors[k] << " s");
  // The error falls with the tolerance, roughly in proportion (RODAS' error control: order ≈ 1 in
  // the tolerance), and is within a small multiple of it.
  const double order = std::log10(errors.front() / errors.back()) / std::log10(tolerances.front() / tolerances.back());
  MESSAGE("observed order in the tolerance: " << order);
  CHECK(order > 0.6);
  CHECK(errors.back() < errors.front());
  for (std::size_t k = 0; k < errors.size(); ++k) CHECK(errors[k] < 100 * tolerances[k]);
}

TEST_CASE("the integrators agree on the touchdown") {
  const ControllerDesign c = controller(1e-7);
  std::vector<double> times;
  for (IntegratorKind kind : {IntegratorKind::rodas, IntegratorKind::bdf, IntegratorKind::dopri5}) {
    SimulationOptions o = touchdown_options();
    o.integrator.kind = kind;
    o.integrator.rtol = 1e-9, o.integrator.atol = 1e-11;
    const SimulationResult r = simulate(leines(), "right_ssp", right_gait(), {{0.0, c}}, {}, o);
    INFO(to_string(kind), " ", r.failure);
    REQUIRE(r.touchdown.has_value());
    CHECK(std::abs(swing_height(r.touchdown->x)) < 1e-9);
    times.push_back(r.touchdown->time);
  }
  for (double t : times) CHECK(std::abs(t - times.front()) < 1e-6);
}

TEST_CASE("a step that sees no touchdown in its window fails as such") {
  // Without a watch long enough the foot cannot reach the ground: min_fraction just below 1 and no
  // overrun leave a window of 1 % of the step, which the foot's crossing does not fall into unless
  // it lands in the last 9 ms.
  const ControllerDesign c = controller(1e-7);
  SimulationOptions o = touchdown_options();
  const SimulationResult base = simulate(leines(), "right_ssp", right_gait(), {{0.0, c}}, {}, o);
  REQUIRE(base.touchdown.has_value());
  o.touchdown->min_fraction = 0.99;
  o.touchdown->max_overrun = 0;
  if (base.touchdown->time < 0.99 * o.duration) {
    const SimulationResult r = simulate(leines(), "right_ssp", right_gait(), {{0.0, c}}, {}, o);
    CHECK_FALSE(r.completed);
    CHECK(r.failure_kind == FailureKind::no_touchdown);
    CHECK(r.failure.find("did not touch down") != std::string::npos);
    CHECK_FALSE(r.touchdown.has_value());
  }
}

TEST_CASE("bad touchdown options are refused") {
  const ControllerDesign c = controller(1e-7);
  for (double f : {0.0, 1.0, -0.5, 1.5, std::nan("")}) {
    SimulationOptions o = touchdown_options();
    o.touchdown->min_fraction = f;
    CHECK_THROWS_AS(simulate(leines(), "right_ssp", right_gait(), {{0.0, c}}, {}, o), InvalidArgument);
  }
  for (double over : {-0.1, std::nan(""), HUGE_VAL}) {
    SimulationOptions o = touchdown_options();
    o.touchdown->max_overrun = over;
    CHECK_THROWS_AS(simulate(leines(), "right_ssp", right_gait(), {{0.0, c}}, {}, o), InvalidArgument);
  }
}
