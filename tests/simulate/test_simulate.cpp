// Closed-loop simulation of the default biped: collapse without control, tracking with the thesis'
// LQR, agreement of the integrators, faults, and bad input.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "runtime/gait/gait.h"
#include "runtime/linearize/linearize.h"
#include "runtime/metrics/performance_index.h"
#include "runtime/preset/thesis.h"
#include "runtime/riccati/lqr.h"
#include "runtime/simulate/simulate.h"

using namespace bipedlqr;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

const Model& leines() { return find_model("leines2010"); }
gait::Gait right_gait() { return gait::Gait(thesis::right_ssp_conditions(), 0.9); }

ControllerDesign design(const LinearModel& lm, double gamma, const std::string& label) {
  CareResult r = lqr_identity_weights(lm.A, lm.B, gamma);
  return ControllerDesign{r.K, lm.state_names, lm.input_names, lm.u_star, label};
}

ControllerDesign thesis_controller(double gamma, double t = 0.0) {
  LinearizationOptions o = thesis::linearization_options();
  return design(linearize_at(find_variant(leines(), "right_ssp"), right_gait(), t, o), gamma, "full");
}

double max_peak_deg(const SimulationResult& r) {
  metrics::MetricsOptions mo;
  mo.duration = thesis::kSspDuration;
  mo.step = thesis::kStep;
  return metrics::compute_metrics(r.trajectory, mo).peak_position_error_deg.maxCoeff();
}

}  // namespace

TEST_CASE("without a controller the stance knee buckles at once and the run fails") {
  ControllerDesign none = thesis_controller(1e-7);
  none.K.setZero();
  SimulationOptions o = thesis::simulation_options();
  o.integrator.kind = IntegratorKind::dopri5;
  SimulationResult r = simulate(leines(), "right_ssp", right_gait(), {{0.0, none}}, {}, o);
  CHECK_FALSE(r.completed);
  CHECK(r.failed_at < 0.9);
  // Some joint more than 10° off the gait within 0.1 s.
  double worst = 0;
  for (int i = 0; i < r.trajectory.num_samples() && r.trajectory.time[i] <= 0.1 + 1e-12; ++i)
    for (int j = 0; j < 5; ++j)
      worst = std::max(worst, std::abs(r.trajectory.reference(i, j) - r.trajectory.state(i, j)) * 180 / M_PI);
  CHECK(worst > 10.0);
  MESSAGE("uncontrolled: failed at " << r.failed_at << " s (" << r.failure << ")");
}

TEST_CASE("a result carries the t_f and Δ it ran with, also when it failed early; run_step_grid reads them") {
  ControllerDesign none = thesis_controller(1e-7);
  none.K.setZero();
  SimulationOptions o = thesis::simulation_options();
  o.step = 0.15;
  const SimulationResult r = simulate(leines(), "right_ssp", right_gait(), {{0.0, none}}, {}, o);
  REQUIRE_FALSE(r.completed);
  CHECK(r.duration == 0.9);  // the run's t_f, not where it stopped
  CHECK(r.step == 0.15);
  CHECK(run_step_grid(r, "test").count == 6);
  const SimulationResult untimed;
  CHECK_THROWS_WITH_AS(
      run_step_grid(untimed, "caller"),
      doctest::Contains("caller: the run's duration t_f = 0 s and step Δ = 0 s must be finite and > 0"),
      InvalidArgument);
}

TEST_CASE("the thesis' gamma = 1e-7 LQR completes the right SSP with peak errors under 5 degrees") {
  SimulationOptions o = thesis::simulation_options();
  SimulationResult r = simulate(leines(), "right_ssp", right_gait(), {{0.0, thesis_controller(1e-7)}}, {}, o);
  REQUIRE(r.completed);
  CHECK(max_peak_deg(r) < 5.0);
  MESSAGE("gamma 1e-7: peak " << max_peak_deg(r) << " deg, " << r.steps << " steps, " << r.wall_time_s * 1e3 << " ms");
}

TEST_CASE("RK4, Dormand-Prince and BDF agree on the final state at gamma = 1e-7; BDF at 1e-10") {
  auto run = [&](double gamma, IntegratorOptions io) {
    SimulationOptions o = thesis::simulation_options();
    o.integrator = io;
    SimulationResult r = simulate(leines(), "right_ssp", right_gait(), {{0.0, thesis_controller(gamma)}}, {}, o);
    REQUIRE(r.completed);
    return VectorXd(r.trajectory.state.bottomRows(1).transpose());
  };
  IntegratorOptions rk4;
  rk4.kind = IntegratorKind::rk4;
  rk4.step = 2e-5;
  IntegratorOptions dp;
  dp.kind = IntegratorKind::dopri5;
  dp.rtol = 1e-11, dp.atol = 1e-12;
  IntegratorOptions bdf;
  bdf.kind = IntegratorKind::bdf;
  bdf.rtol = 1e-10, bdf.atol = 1e-12;
  VectorXd a = run(1e-7, rk4), b = run(1e-7, dp), c = run(1e-7, bdf);
  CHECK((a - b).cwiseAbs().maxCoeff() <= 1e-6);
  CHECK((b - c).cwiseAbs().maxCoeff() <= 1e-6);
  // γ = 1e-10 (gains ~1e5): the default integrator against a fine Dormand–Prince reference.
  VectorXd d = run(1e-10, IntegratorOptions{}), e = run(1e-10, dp);
  CHECK((d - e).cwiseAbs().maxCoeff() <= 1e-5);
}

TEST_CASE("faults: a free left knee under the full and the reduced controller; a locked knee keeps its angle") {
  const Variant& free_knee = find_variant(leines(), "right_ssp_free_left_knee");
  const Variant& full = find_variant(leines(), "right_ssp");
  LinearizationOptions th = thesis::linearization_options();
  ControllerDesign reduced = design(linearize_reduced_at(free_knee, full, right_gait(), 0.0, th), 1e-7, "reduced");
  REQUIRE(reduced.K.rows() == 4);
  REQUIRE(reduced.K.cols() == 8);
  SimulationOptions o = thesis::simulation_options();
  std::vector<FaultEvent> fault{{0.0, FaultKind::free, "left_knee", {}}};
  SimulationResult with_full =
      simulate(leines(), "right_ssp", right_gait(), {{0.0, thesis_controller(1e-7)}}, fault, o);
  SimulationResult with_reduced = simulate(leines(), "right_ssp", right_gait(), {{0.0, reduced}}, fault, o);
  REQUIRE(with_reduced.plant_variants.front() == "right_ssp_free_left_knee");
  // The free knee's motor applies nothing.
  CHECK(with_reduced.trajectory.torque.col(4).cwiseAbs().maxCoeff() == 0.0);
  // Both controllers carry the biped through the SSP with the knee swinging free, and the error is
  // the free knee's: the actuated joints track to within a few percent of the whole PI (Fig. 33, 37).
  CHECK(with_full.completed);
  CHECK(with_reduced.completed);
  for (const SimulationResult* r : {&with_full, &with_reduced}) {
    metrics::MetricsOptions mo;
    mo.duration = thesis::kSspDuration;
    mo.step = thesis::kStep;
    mo.subset = {"right_knee", "right_hip", "left_hip", "right_ankle"};
    const metrics::TrajectoryMetrics m = metrics::compute_metrics(r->trajectory, mo);
    CHECK(m.subset.position < 0.05 * m.all.position);
    CHECK(m.peak_position_error_deg.head(4).maxCoeff() < 5.0);  // the actuated joints, in the phase's order
    CHECK(m.peak_position_error_deg[4] > 20.0);                 // the free left knee drifts
  }
  // Locked at its initial angle: the plant is the 4-DOF locked model; the angle never moves.
  std::vector<FaultEvent> lock{{0.0, FaultKind::locked, "left_knee", {}}};
  SimulationResult locked = simulate(leines(), "right_ssp", right_gait(), {{0.0, thesis_controller(1e-7)}}, lock, o);
  REQUIRE(locked.plant_variants.front() == "right_ssp_locked_left_knee");
  const double q0 = locked.trajectory.state(0, 4);
  CHECK((locked.trajectory.state.col(4).array() - q0).abs().maxCoeff() == 0.0);
  CHECK(locked.trajectory.state.col(9).cwiseAbs().maxCoeff() == 0.0);
  CHECK(locked.trajectory.torque.col(4).cwiseAbs().maxCoeff() == 0.0);

  // A motor that fails mid-run under the full controller (which still commands it): the recorded
  // torque is what the plant receives, the command before the fault and nothing after it.
  std::vector<FaultEvent> later{{0.3, FaultKind::free, "left_knee", {}}};
  SimulationResult mid = simulate(leines(), "right_ssp", right_gait(), {{0.0, thesis_controller(1e-7)}}, later, o);
  REQUIRE(mid.plant_variants.size() == 2);
  double before = 0, after = 0;
  for (Eigen::Index i = 0; i < mid.trajectory.torque.rows(); ++i) {
    const double t = mid.trajectory.time[i], u = std::abs(mid.trajectory.torque(i, 4));
    if (t < 0.3 - 1e-12) before = std::max(before, u);
    if (t > 0.3 + 1e-12) after = std::max(after, u);  // t = 0.3 has a row before and one after
  }
  CHECK(before > 0.1);
  CHECK(after == 0.0);
}

TEST_CASE("a fall is a fall: its kind, the default criterion from the model, and a run continued to t_f") {
  ControllerDesign none = thesis_controller(1e-7);
  none.K.setZero();
  SimulationOptions o = thesis::simulation_options();
  const SimulationResult stopped = simulate(leines(), "right_ssp", right_gait(), {{0.0, none}}, {}, o);
  REQUIRE_FALSE(stopped.completed);
  CHECK(stopped.failure_kind == FailureKind::fall);
  CHECK(stopped.trajectory.time[stopped.trajectory.num_samples() - 1] == doctest::Approx(stopped.failed_at));

  // Continued: the same first failure, and the trajectory goes on to t_f.
  o.on_failure = OnFailure::continue_to_end;
  const SimulationResult continued = simulate(leines(), "right_ssp", right_gait(), {{0.0, none}}, {}, o);
  CHECK_FALSE(continued.completed);
  CHECK(continued.failure_kind == FailureKind::fall);
  CHECK(continued.failed_at == stopped.failed_at);
  CHECK(continued.failure == stopped.failure);
  CHECK(continued.trajectory.time[continued.trajectory.num_samples() - 1] == doctest::Approx(0.9).epsilon(1e-12));
  CHECK(continued.trajectory.num_samples() > stopped.trajectory.num_samples());

  // Without a criterion the hip may sink to half its height in the home pose: for this model
  // (shank 0.4403 m + thigh 0.4222 m) that is 0.43125 m, above the thesis' 0.4 m, so the fall
  // comes earlier.
  o = thesis::simulation_options();
  o.min_hip_height.reset();
  const SimulationResult own = simulate(leines(), "right_ssp", right_gait(), {{0.0, none}}, {}, o);
  REQUIRE(own.failure_kind == FailureKind::fall);
  CHECK(own.failure.find("0.43125 m") != std::string::npos);
  CHECK(own.failed_at < stopped.failed_at);
  o.min_hip_height = std::nan("");
  CHECK_THROWS_AS(simulate(leines(), "right_ssp", right_gait(), {{0.0, none}}, {}, o), InvalidArgument);
}

TEST_CASE("an unstable fixed step is the integrator's failure, not the biped's") {
  // At gamma = 1e-7 the closed loop has an eigenvalue near -3.5e4 1/s: RK4 at 1e-4 s is outside
  // its stability region (|h lambda| <= 2.785) and blows up within a few steps.
  const ControllerDesign c = thesis_controller(1e-7);
  SimulationOptions o = thesis::simulation_options();
  o.integrator.kind = IntegratorKind::rk4;
  o.integrator.step = 1e-4;
  const SimulationResult blown = simulate(leines(), "right_ssp", right_gait(), {{0.0, c}}, {}, o);
  REQUIRE_FALSE(blown.completed);
  CHECK(blown.failure_kind == FailureKind::integrator);
  CHECK(blown.failed_at < 0.01);
  CHECK(blown.failure.find("numerical instability") != std::string::npos);
  // A stable step completes.
  o.integrator.step = 2e-5;
  const SimulationResult fine = simulate(leines(), "right_ssp", right_gait(), {{0.0, c}}, {}, o);
  CHECK(fine.completed);
  CHECK(fine.failure_kind == FailureKind::none);
}

TEST_CASE("every integrator honours max_steps, and a tiny rk4 step is refused up front") {
  // Regression: in one-step mode CVODE's own step limit never bound (each call takes one step), so
  // bdf ran on whatever max_steps said; and rk4 cast a step count of 1e308 to long.
  OdeSystem sys;
  sys.n = 1;
  sys.rhs = [](double, const double* y, double* dy) { dy[0] = -y[0]; };
  sys.jacobian = [](double, const double*, double* J, double* dfdt) {
    J[0] = -1.0;
    if (dfdt) dfdt[0] = 0.0;
  };
  for (IntegratorKind kind :
       {IntegratorKind::rk4, IntegratorKind::dopri5, IntegratorKind::bdf, IntegratorKind::rodas}) {
    CAPTURE(to_string(kind));
    IntegratorOptions o;
    o.kind = kind;
    o.rtol = 1e-12, o.atol = 1e-14;  // many steps for the adaptive methods
    o.step = 1e-3;                   // 1000 steps for rk4
    o.max_steps = 5;
    double y = 1.0;
    long observed = 0;
    const IntegrateResult r = integrate(sys, 0.0, 1.0, &y, o, [&](double, const double*) { return ++observed, true; });
    CHECK_FALSE(r.ok);
    CHECK(r.out_of_steps);
    CHECK(r.steps <= 5);
    CHECK(observed <= 5);
    CHECK(r.t < 1.0);
  }
  IntegratorOptions o;
  o.kind = IntegratorKind::rk4;
  o.step = 1e-300;
  double y = 1.0;
  const IntegrateResult r = integrate(sys, 0.0, 1.0, &y, o, [](double, const double*) { return true; });
  CHECK_FALSE(r.ok);
  CHECK(r.out_of_steps);
  CHECK(r.steps == 0);
  CHECK(y == 1.0);
}

TEST_CASE("a run's integrator work is bounded as a whole: past max_run_steps it is an integrator failure") {
  // Every stretch (0.1 s) fits max_steps, but the run as a whole does not fit its budget: before the
  // budget a fine rk4 step ran for minutes.
  const ControllerDesign c = thesis_controller(1e-7);
  SimulationOptions o = thesis::simulation_options();
  CHECK(o.max_run_steps == kMaxRunSteps);
  o.integrator.kind = IntegratorKind::rk4;
  o.integrator.step = 2e-5;  // stable, 5000 steps a stretch, 45000 in all
  o.max_run_steps = 12'000;
  const SimulationResult r = simulate(leines(), "right_ssp", right_gait(), {{0.0, c}}, {}, o);
  REQUIRE_FALSE(r.completed);
  CHECK(r.failure_kind == FailureKind::integrator);
  CHECK(r.failure.find("the run's budget of 12000 integrator steps is spent at t = 0.2 s") != std::string::npos);
  CHECK(r.failed_at == doctest::Approx(0.2));
  CHECK(r.steps == 10'000);  // two stretches; the third needs 5000 steps and 2000 are left
  // The adaptive methods stop at the step that would exceed it.
  o.integrator.kind = IntegratorKind::rodas;
  o.max_run_steps = 100;
  const SimulationResult rodas = simulate(leines(), "right_ssp", right_gait(), {{0.0, c}}, {}, o);
  REQUIRE_FALSE(rodas.completed);
  CHECK(rodas.failure_kind == FailureKind::integrator);
  CHECK(rodas.steps == 100);
  CHECK(rodas.failure.find("budget of 100 integrator steps") != std::string::npos);
  CHECK(rodas.trajectory.time[rodas.trajectory.time.size() - 1] < 0.9);
  // The default budget leaves the thesis' runs alone.
  o.max_run_steps = kMaxRunSteps;
  CHECK(simulate(leines(), "right_ssp", right_gait(), {{0.0, c}}, {}, o).completed);
  o.max_run_steps = 0;
  CHECK_THROWS_AS(simulate(leines(), "right_ssp", right_gait(), {{0.0, c}}, {}, o), InvalidArgument);
}

TEST_CASE("bad input: step, duration, schedule order, gain size, fault joint") {
  ControllerDesign c = thesis_controller(1e-7);
  SimulationOptions o = thesis::simulation_options();
  auto g = right_gait();
  SimulationOptions bad = o;
  bad.step = 0.0;
  CHECK_THROWS_AS(simulate(leines(), "right_ssp", g, {{0.0, c}}, {}, bad), InvalidArgument);
  bad = o;
  bad.step = 0.2;  // does not divide 0.9
  CHECK_THROWS_AS(simulate(leines(), "right_ssp", g, {{0.0, c}}, {}, bad), InvalidArgument);
  bad = o;
  bad.duration = -1;
  CHECK_THROWS_AS(simulate(leines(), "right_ssp", g, {{0.0, c}}, {}, bad), InvalidArgument);
  CHECK_THROWS_AS(simulate(leines(), "right_ssp", g, {{0.0, c}, {0.6, c}, {0.3, c}}, {}, o), InvalidArgument);
  CHECK_THROWS_AS(simulate(leines(), "right_ssp", g, {}, {}, o), InvalidArgument);
  ControllerDesign wrong = c;
  wrong.K = MatrixXd::Zero(5, 9);
  CHECK_THROWS_AS(simulate(leines(), "right_ssp", g, {{0.0, wrong}}, {}, o), InvalidArgument);
  CHECK_THROWS_AS(simulate(leines(), "right_ssp", g, {{0.0, c}}, {{0.0, FaultKind::free, "nose", {}}}, o),
                  InvalidArgument);
  CHECK_THROWS_AS(simulate(leines(), "right_ssp_free_left_knee", g, {{0.0, c}}, {}, o), InvalidArgument);
}

TEST_CASE("RODAS on a scalar stiff non-autonomous problem: accurate with few steps (uses the analytic df/dt)") {
  // y' = −λ (y − sin t) + cos t, y(0) = 1: y = sin t + e^{−λt}. λ = 1e6: explicit methods need ~1e6 steps.
  const double lambda = 1e6;
  OdeSystem sys;
  sys.n = 1;
  sys.rhs = [&](double t, const double* y, double* dy) { dy[0] = -lambda * (y[0] - std::sin(t)) + std::cos(t); };
  sys.jacobian = [&](double t, const double*, double* J, double* dfdt) {
    J[0] = -lambda;
    if (dfdt) dfdt[0] = lambda * std::cos(t) - std::sin(t);
  };
  IntegratorOptions o;
  o.kind = IntegratorKind::rodas;
  o.rtol = 1e-8, o.atol = 1e-10;
  double y = 1.0;
  long observed = 0;
  IntegrateResult r = integrate(sys, 0.0, 1.0, &y, o, [&](double, const double*) { return ++observed, true; });
  REQUIRE(r.ok);
  CHECK(r.t == 1.0);
  CHECK(observed == r.steps);
  CHECK(std::abs(y - std::sin(1.0)) < 1e-8);
  CHECK(r.steps < 300);
  MESSAGE("rodas, lambda 1e6: " << r.steps << " steps, error " << std::abs(y - std::sin(1.0)));
  CHECK(parse_integrator("rodas") == IntegratorKind::rodas);
  CHECK(std::string(to_string(IntegratorKind::rodas)) == "rodas");
  sys.jacobian = nullptr;
  y = 1.0;
  CHECK_FALSE(integrate(sys, 0.0, 1.0, &y, o, [](double, const double*) { return true; }).ok);
}

TEST_CASE("RODAS agrees with tight BDF: gamma 1e-7 and 1e-10, held and polynomial references, faults, saturation") {
  IntegratorOptions ro;
  ro.kind = IntegratorKind::rodas;
  ro.rtol = 1e-6, ro.atol = 1e-8;
  IntegratorOptions tight;
  tight.kind = IntegratorKind::bdf;
  tight.rtol = 1e-10, tight.atol = 1e-12;
  const Variant& free_knee = find_variant(leines(), "right_ssp_free_left_knee");
  LinearizationOptions th = thesis::linearization_options();
  const ControllerDesign reduced = design(
      linearize_reduced_at(free_knee, find_variant(leines(), "right_ssp"), right_gait(), 0.0, th), 1e-7, "reduced");
  struct Case {
    std::string name;
    double gamma;
    std::vector<FaultEvent> faults;
    gait::ReferenceMode reference = gait::ReferenceMode::interpolated;
    std::optional<double> torque_limit;
    bool reduced = false;
  };
  const auto interp = gait::ReferenceMode::interpolated;
  const std::vector<Case> cases = {
      {"gamma 1e-7", 1e-7, {}, interp, std::nullopt, false},
      {"gamma 1e-10", 1e-10, {}, interp, std::nullopt, false},
      {"held reference", 1e-7, {}, gait::ReferenceMode::held, std::nullopt, false},
      {"polynomial reference", 1e-7, {}, gait::ReferenceMode::polynomial, std::nullopt, false},
      {"locked left knee (8 states)", 1e-7, {{0.0, FaultKind::locked, "left_knee", {}}}, interp, std::nullopt, false},
      {"left knee freed at 0.3 s, reduced controller",
       1e-7,
       {{0.3, FaultKind::free, "left_knee", {}}},
       interp,
       std::nullopt,
       true},
      {"torque limit 300 N m", 1e-7, {}, interp, 300.0, false},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    SimulationOptions o = thesis::simulation_options();
    o.reference = c.reference;
    o.torque_limit = c.torque_limit;
    std::vector<ScheduledController> schedule{{0.0, thesis_controller(c.gamma)}};
    if (c.reduced) schedule.push_back({0.3, reduced});
    o.integrator = ro;
    const SimulationResult a = simulate(leines(), "right_ssp", right_gait(), schedule, c.faults, o);
    o.integrator = tight;
    const SimulationResult b = simulate(leines(), "right_ssp", right_gait(), schedule, c.faults, o);
    REQUIRE(a.completed == b.completed);
    if (!a.completed) {
      CHECK(a.failed_at == doctest::Approx(b.failed_at).epsilon(1e-3));
      continue;
    }
    const VectorXd xa = a.trajectory.state.bottomRows(1).transpose(), xb = b.trajectory.state.bottomRows(1).transpose();
    CHECK((xa - xb).cwiseAbs().maxCoeff() <= 1e-6);
    MESSAGE(c.name << ": rodas " << a.steps << " steps, tight bdf " << b.steps << ", final-state difference "
                   << (xa - xb).cwiseAbs().maxCoeff());
  }
}
