// Fault walks whose nominal controller is the walk's periodic TV-LQR or its MPC (runtime/fault with
// runtime/tvlqr): before the fault the commands are those of the healthy walk with the same
// controller, the detection switches to the per-mode controller (or, without a reaction, the
// nominal one keeps acting: the plain walk with the same fault), the observer reads the commands
// the nominal controller gives (no alarm on a healthy walk), and the MPC keeps to its torque limit.
// On bipedlqr gait design's gait (one start), where both walk; 10 ms control periods keep it quick.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "runtime/common/error.h"
#include "runtime/fault/fault_walk.h"
#include "runtime/fault/fault_walk_json.h"
#include "runtime/gait_design/gait_design.h"
#include "tests/fault/fault_test_setup.h"

using namespace bipedlqr;

namespace {

const gait_design::GaitDesignResult& designed_gait() {
  static const gait_design::GaitDesignResult r = [] {
    gait_design::GaitDesignOptions o;
    o.model = thesis::kModel;
    o.starts = 1;
    return gait_design::design_gait(o);
  }();
  return r;
}

// The designed gait walked as `bipedlqr walk --gait <it> --feedforward --controller <kind> --period
// 0.01 [--horizon 0.1]` does: its polynomial reference, feed-forward, γ = 1e-7.
FaultWalkSpec designed_spec(ControllerKind kind, int steps) {
  const gait_design::GaitDesignResult& d = designed_gait();
  REQUIRE(d.feasible);
  FaultWalkSpec s = testing::fault_walk_spec(steps);
  ExperimentSpec& e = s.walk.step;
  e.gait = d.conditions;
  e.ssp = d.options.duration;
  e.reference = gait::ReferenceMode::polynomial;
  e.feedforward = true;
  e.controller_kind = kind;
  e.control_period = 0.01;
  e.mpc_horizon = 0.1;
  return s;
}

// The largest difference of the torques of two runs of one step over the samples both have, up
// to step time `until`, relative to the largest torque of `b` there; and how many samples.
struct Gap {
  double relative = 0;
  int samples = 0;
};
Gap torque_gap(const WalkStep& a, const WalkStep& b, double until) {
  const metrics::Trajectory &ta = a.run.trajectory, &tb = b.run.trajectory;
  double worst = 0, scale = 0;
  Gap g;
  for (int i = 0, j = 0; i < ta.num_samples() && ta.time[i] <= until; ++i) {
    while (j < tb.num_samples() && tb.time[j] < ta.time[i] - 1e-12) ++j;
    if (j == tb.num_samples()) break;
    if (std::abs(tb.time[j] - ta.time[i]) > 1e-12) continue;
    worst = std::max(worst, (ta.torque.row(i) - tb.torque.row(j)).cwiseAbs().maxCoeff());
    scale = std::max(scale, tb.torque.row(j).cwiseAbs().maxCoeff());
    ++g.samples;
  }
  g.relative = scale > 0 ? worst / scale : worst;
  return g;
}

const ModeChange* detected(const FaultWalkResult& r) {
  for (const ModeChange& m : r.modes)
    if (m.cause.rfind("detected ", 0) == 0) return &m;
  return nullptr;
}

}  // namespace

TEST_CASE("fault walk, nominal TV-LQR: its commands until the fault, the per-mode LQR after the detection") {
  FaultWalkSpec s = designed_spec(ControllerKind::tvlqr, 2);
  Walker healthy_walker(s.walk);
  const WalkResult healthy = healthy_walker.walk();
  REQUIRE(healthy.completed);
  s.strategy = FaultStrategy::switching;
  s.faults = {parse_walk_fault("free:left_knee@step:2:0.3")};  // the stance knee of the second step
  const FaultWalkResult r = run_fault_walk(s);
  REQUIRE(r.walk.steps.size() == 2);
  // The first step and the second up to the fault: the TV-LQR's commands, sample by sample.
  const Gap first = torque_gap(r.walk.steps[0], healthy.steps[0], 1e9);
  CHECK(first.samples == healthy.steps[0].run.trajectory.num_samples());
  CHECK(first.relative <= 1e-9);
  const Gap second = torque_gap(r.walk.steps[1], healthy.steps[1], 0.3);
  CHECK(second.samples > 20);
  CHECK(second.relative <= 1e-9);
  CHECK(r.walk.steps[0].run.controller_switches == 0);
  // The detection switches, once, to the free knee's reduced LQR: the commands leave the TV-LQR's.
  REQUIRE(r.detection_latency);
  CHECK(r.detected_correctly);
  const ModeChange* m = detected(r);
  REQUIRE(m);
  CHECK(m->mode == "free:left_knee");
  CHECK(m->controller == "free:left_knee LQR");
  CHECK(r.walk.steps[1].run.controller_switches == 1);
  const double switched = m->time - r.walk.steps[1].start_time;
  CHECK(torque_gap(r.walk.steps[1], healthy.steps[1], switched + 0.05).relative > 1e-3);
  // The walk's document names the nominal controller and the switch.
  const nlohmann::json j = fault_walk_json(s, r);
  CHECK(j["controller"] == "tvlqr");
  CHECK(j["control_period_s"].get<double>() == doctest::Approx(0.01));
  CHECK(j["cycle_sweeps"].get<int>() >= 2);
  CHECK(j["fault_tolerance"]["modes"][0]["controller"] == "free:left_knee LQR");
}

TEST_CASE("fault walk, nominal TV-LQR: without a reaction it keeps acting — the plain walk with the fault") {
  FaultWalkSpec s = designed_spec(ControllerKind::tvlqr, 2);
  s.strategy = FaultStrategy::none;
  s.faults = {parse_walk_fault("free:left_knee@step:2:0.3")};
  const FaultWalkResult r = run_fault_walk(s);
  REQUIRE(r.detection_latency);  // detected, and reported, but not acted on
  const ModeChange* m = detected(r);
  REQUIRE(m);
  CHECK(m->controller == "nominal tvlqr");
  // The walk without a supervisor, its step spec's fault in step 2: the same commands throughout.
  WalkSpec plain = s.walk;
  plain.step.faults = {{0.3, FaultKind::free, "left_knee", {}}};
  plain.fault_step = 1;
  Walker walker(plain);
  const WalkResult p = walker.walk();
  REQUIRE(p.steps.size() == r.walk.steps.size());
  for (std::size_t k = 0; k < p.steps.size(); ++k) {
    CAPTURE(k);
    CHECK(r.walk.steps[k].run.controller_switches == 0);
    const Gap g = torque_gap(r.walk.steps[k], p.steps[k], 1e9);
    CHECK(g.samples == p.steps[k].run.trajectory.num_samples());
    CHECK(g.relative <= 1e-9);
  }
}

TEST_CASE("fault walk, nominal TV-LQR and MPC: the observer reads their commands — no alarm on a healthy walk") {
  for (ControllerKind kind : {ControllerKind::tvlqr, ControllerKind::mpc}) {
    CAPTURE(to_string(kind));
    FaultWalkSpec s = designed_spec(kind, 2);
    s.strategy = FaultStrategy::switching;
    const FaultWalkResult r = run_fault_walk(s);
    CHECK(r.walk.completed);
    CHECK(r.detections.empty());
    CHECK(r.false_alarms == 0);
    CHECK(r.modes.empty());
  }
}

TEST_CASE("fault walk, nominal MPC under a torque limit: the MPC's commands within the limit until the detection") {
  const double limit = 12;  // below the designed gait's own peak of about 17.6 N·m
  FaultWalkSpec s = designed_spec(ControllerKind::mpc, 2);
  s.walk.step.torque_limit = limit;
  Walker healthy_walker(s.walk);
  const WalkResult healthy = healthy_walker.walk();
  REQUIRE(healthy.completed);
  REQUIRE(healthy.mpc);
  s.strategy = FaultStrategy::switching;
  s.faults = {parse_walk_fault("free:right_knee@0.3")};  // the first step's stance knee
  const FaultWalkResult r = run_fault_walk(s);
  const ModeChange* m = detected(r);
  REQUIRE(m);
  CHECK(m->controller == "free:right_knee LQR");
  // Until the fault the commands are the healthy MPC walk's; until the detection its own, which
  // keep to the limit (the plant clips any command at it: the MPC's own largest |u| is the test).
  const Gap g = torque_gap(r.walk.steps[0], healthy.steps[0], 0.3);
  CHECK(g.samples > 20);
  CHECK(g.relative <= 1e-9);
  REQUIRE(r.walk.mpc);
  CHECK(r.walk.mpc->solves > 20);
  CHECK(r.walk.mpc->max_abs_command <= limit * (1 + 1e-12));
  CHECK(r.walk.mpc->max_abs_command >= 0.99 * limit);  // the limit binds
  const metrics::Trajectory& tr = r.walk.steps[0].run.trajectory;
  for (int i = 0; i < tr.num_samples() && tr.time[i] < m->time; ++i)
    CHECK(tr.torque.row(i).cwiseAbs().maxCoeff() <= limit * (1 + 1e-12));
  // After the detection the MPC does not solve: the per-mode LQR acts.
  CHECK(r.walk.mpc->solves < healthy.mpc->solves);
}

TEST_CASE("fault walk, nominal MPC: a control period and a detection period that do not nest are refused") {
  FaultWalkSpec s = designed_spec(ControllerKind::mpc, 1);
  s.walk.step.control_period = 0.02;
  s.detection.period = 0.003;
  CHECK_THROWS_WITH_AS(run_fault_walk(s), doctest::Contains("whole multiple"), InvalidArgument);
}
