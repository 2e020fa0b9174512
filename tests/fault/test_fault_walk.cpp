// The fault-tolerant walk: the momentum observer's residual, detection and its classification,
// false alarms under noise, delay detection, several faults and a repair, the brakes' mode sequence
// and the MJLS designs on the biped (runtime/fault).
#include "runtime/fault/fault_walk.h"

#include <cmath>

#include <doctest/doctest.h>

#include "runtime/common/error.h"
#include "tests/fault/fault_test_setup.h"

using namespace bipedlqr;

namespace {

const ModeChange* find_mode(const FaultWalkResult& r, const std::string& cause) {
  for (const ModeChange& m : r.modes)
    if (m.cause == cause) return &m;
  return nullptr;
}

// Records the observer's residual and the command at every sample of one SSP.
class Recorder : public Supervisor {
 public:
  explicit Recorder(const Variant& phase) : observer_(phase, 20.0) {}
  double period() const override { return 1e-3; }
  SupervisorAction sample(const SupervisorView& v) override {
    if (times.empty())
      observer_.reset(v.x->data()), observer_.update(period(), v.x->data(), v.command->data());
    else
      observer_.update(period(), v.x->data(), v.command->data());
    times.push_back(v.time), residual.push_back(observer_.residual()), command.push_back(*v.command);
    return {};
  }
  std::vector<double> times;
  std::vector<Eigen::VectorXd> residual, command;

 private:
  MomentumObserver observer_;
};

}  // namespace

TEST_CASE("momentum observer: no residual without a fault; a free joint's residual is its lost command") {
  const FaultWalkSpec spec = testing::fault_walk_spec(1);
  Walker walker(spec.walk);
  const Variant& phase = find_variant(find_model(spec.walk.step.model), "right_ssp");
  Recorder clean(phase), faulty(phase);
  walker.run_step(0, std::nullopt, 0, {}, nullptr, &clean);
  // After the first tenth of a second (the start's transient), the residual is below 0.05 N·m.
  double worst = 0;
  for (std::size_t i = 0; i < clean.times.size(); ++i)
    if (clean.times[i] > 0.1) worst = std::max(worst, clean.residual[i].cwiseAbs().maxCoeff());
  CHECK(worst < 0.05);
  // left_knee (coordinate 4) fails free at 0.3 s: r_4 → −u_4 with time constant 1/K_O = 50 ms; the
  // other coordinates stay quiet (the lost torque acts on that coordinate alone).
  walker.run_step(0, std::nullopt, 0, {{0.3, FaultKind::free, "left_knee", {}}}, nullptr, &faulty);
  int checked = 0;
  for (std::size_t i = 0; i < faulty.times.size(); ++i) {
    const double t = faulty.times[i];
    if (t < 0.3 + 5 / 20.0 || t > 0.75) continue;
    const double u = faulty.command[i][4], r = faulty.residual[i][4];
    // The filtered lost command: within the command's change over one time constant.
    CHECK(std::abs(r + u) < 0.2 * std::abs(u) + 0.5);
    for (int c = 0; c < 4; ++c) CHECK(std::abs(faulty.residual[i][c]) < 0.05);
    ++checked;
  }
  CHECK(checked > 100);
}

TEST_CASE("detection: a free fault and a locked one are declared within 40 ms and classified") {
  for (FaultKind kind : {FaultKind::free, FaultKind::locked}) {
    FaultWalkSpec s = testing::fault_walk_spec(1);
    s.strategy = FaultStrategy::switching;
    s.faults = {{kind, "left_knee", 0.5, -1}};
    s.detection.noise_q = 1e-4, s.detection.noise_qd = 1e-3;
    const FaultWalkResult r = run_fault_walk(s);
    CAPTURE(to_string(kind));
    REQUIRE(r.fault_time);
    CHECK(*r.fault_time == doctest::Approx(0.5));
    REQUIRE(r.detection_latency);
    CHECK(*r.detection_latency >= s.detection.dwell - 1e-9);
    CHECK(*r.detection_latency <= 0.04);
    CHECK(r.detected_correctly);
    CHECK(r.false_alarms == 0);
    REQUIRE(!r.detections.empty());
    CHECK(r.detections[0].joint == "left_knee");
    CHECK(r.detections[0].kind == kind);
    // The switch to the fault mode's controller at the detection.
    REQUIRE(!r.modes.empty());
    CHECK(r.modes[0].mode == std::string(kind == FaultKind::free ? "free" : "locked") + ":left_knee");
    CHECK(r.modes[0].time == r.detections[0].time);
  }
}

TEST_CASE("detection: no false alarm in a noisy fault-free 10-step walk at the default threshold") {
  FaultWalkSpec s = testing::fault_walk_spec(10);
  s.strategy = FaultStrategy::none;
  s.detection.noise_q = 1e-3, s.detection.noise_qd = 1e-2;
  const FaultWalkResult r = run_fault_walk(s);
  CHECK(r.walk.completed);
  CHECK(r.walk.steps_completed == 10);
  CHECK(r.detections.empty());
  CHECK(r.false_alarms == 0);
  // The same walk with the margin for that noise taken away does raise alarms: the check can fail.
  s.detection.noise_margin = 0;
  CHECK(run_fault_walk(s).false_alarms > 0);
}

TEST_CASE("detection: a fixed delay declares the true fault that long after it, and a repair") {
  FaultWalkSpec s = testing::fault_walk_spec(3);
  s.strategy = FaultStrategy::switching;
  s.detection.kind = DetectionKind::delay, s.detection.delay = 0.02;
  s.faults = {parse_walk_fault("free:left_hip@0.2"), parse_walk_fault("repair:left_hip@0.5")};
  const FaultWalkResult r = run_fault_walk(s);
  REQUIRE(r.plant_events.size() >= 2);
  CHECK(r.plant_events[0].what == "free:left_hip");
  CHECK(r.plant_events[1].what == "repair:left_hip");
  CHECK(r.plant_events[1].time == doctest::Approx(0.5));
  REQUIRE(r.detection_latency);
  CHECK(*r.detection_latency == doctest::Approx(0.02).epsilon(1e-9));
  REQUIRE(r.modes.size() == 2);
  CHECK(r.modes[0].mode == "free:left_hip");
  CHECK(r.modes[1].mode == "full");
  CHECK(r.modes[1].time == doctest::Approx(0.52));
  CHECK(r.faults_not_reached.empty());
}

TEST_CASE("faults in a walk: a step's own time, a later step's, and one the walk never reaches") {
  FaultWalkSpec s = testing::fault_walk_spec(2);
  s.strategy = FaultStrategy::none;
  s.faults = {parse_walk_fault("free:right_hip@step:2:0.3")};
  const FaultWalkResult r = run_fault_walk(s);
  REQUIRE(r.fault_time);
  REQUIRE(r.walk.steps.size() >= 2);
  CHECK(*r.fault_time == doctest::Approx(r.walk.steps[0].duration + 0.3));
  // A step's time past its touchdown is not carried into the next step.
  s.faults = {parse_walk_fault("free:right_hip@step:1:1.3")};
  const FaultWalkResult late = run_fault_walk(s);
  CHECK(!late.fault_time);
  REQUIRE(late.faults_not_reached.size() == 1);
  CHECK(late.faults_not_reached[0] == "free:right_hip@step:1:1.3");
}

TEST_CASE("brakes: a free hip is locked when it passes its reference and released when the error grows") {
  FaultWalkSpec s = testing::fault_walk_spec(1);
  s.strategy = FaultStrategy::switching_brakes;
  s.faults = {parse_walk_fault("free:left_hip@0.3")};
  s.record_samples = true;  // the state the supervisor saw, at every sample
  const FaultWalkResult r = run_fault_walk(s);
  const ModeChange* detected = find_mode(r, "detected free:left_hip");
  const ModeChange* brake = find_mode(r, "brake");
  const ModeChange* release = find_mode(r, "release");
  REQUIRE(detected);
  REQUIRE(brake);
  REQUIRE(release);
  CHECK(detected->mode == "free:left_hip");
  CHECK(brake->mode == "locked:left_hip");
  CHECK(release->mode == "free:left_hip");
  CHECK(detected->time <= brake->time);
  CHECK(brake->time < release->time);
  // The designed instants, from the run: the brake at the first sample from the detection on where
  // |q − r| < window (noise-free sensors), the release at the first where |θ_lock − r| > the error.
  const metrics::Trajectory& tr = r.walk.steps[0].run.trajectory;
  const int q = 2;  // left_hip in right_ssp
  const Walker walker(s.walk);
  const gait::Gait& g = walker.gait(0);
  const int gj = g.joint_index("left_hip");
  auto state_at = [&](double t) {
    for (int i = tr.num_samples() - 1; i >= 0; --i)
      if (std::abs(tr.time[i] - t) < 1e-12) return tr.state(i, q);
    FAIL("no sample at " << t);
    return 0.0;
  };
  double expected_brake = -1, expected_release = -1, lock = 0;
  for (int k = static_cast<int>(std::lround(detected->time / 1e-3)); k * 1e-3 < release->time + 1e-9; ++k) {
    const double t = k * 1e-3, ref = g.position(t)[gj];
    if (expected_brake < 0 && std::abs(state_at(t) - ref) < s.brakes.lock_window)
      expected_brake = t, lock = state_at(t);
    else if (expected_brake >= 0 && t > expected_brake && std::abs(lock - ref) > s.brakes.release_error) {
      expected_release = t;
      break;
    }
  }
  CHECK(brake->time == doctest::Approx(expected_brake).epsilon(1e-12));
  CHECK(release->time == doctest::Approx(expected_release).epsilon(1e-12));
  // Locked in between: the plant's events and the joint's velocity.
  bool braked = false, released = false;
  for (const PlantEvent& e : r.plant_events)
    braked |= e.what == "brake:left_hip", released |= e.what == "release:left_hip";
  CHECK(braked);
  CHECK(released);
  for (int i = 0; i < tr.num_samples(); ++i)
    if (tr.time[i] > brake->time + 1e-9 && tr.time[i] < release->time - 1e-9) CHECK(tr.state(i, 5 + q) == 0.0);
}

TEST_CASE("MJLS on the biped: every coupled residual below 1e-9; locked gains ignore the locked joint") {
  const FaultWalkSpec s = testing::fault_walk_spec(2);
  Walker walker(s.walk);
  ModeControllers mc(walker, failable_joints(walker), 0.05, MjlsOptions{});
  for (bool brakes : {false, true}) {
    const auto& full = mc.mjls(0, FaultMode{}, brakes);
    REQUIRE(full.size() == 1);
    CHECK(full[0].design.K.rows() == 5);
    const auto& locked = mc.mjls(0, FaultMode{ModeKind::locked, "left_knee", 0.3}, brakes);
    const ControllerDesign& d = locked[0].design;
    CHECK(d.K.rows() == 4);
    CHECK(d.K.cols() == 10);
    for (std::size_t c = 0; c < d.state_names.size(); ++c)
      if (d.state_names[c] == "q:left_knee" || d.state_names[c] == "qd:left_knee")
        CHECK(d.K.col(static_cast<Eigen::Index>(c)).norm() == 0.0);
    const auto& free = mc.mjls(0, FaultMode{ModeKind::free, "left_knee", 0}, brakes);
    CHECK(std::find(free[0].design.input_names.begin(), free[0].design.input_names.end(), "left_knee") ==
          free[0].design.input_names.end());
  }
  REQUIRE(mc.mjls_reports().size() == 2);
  for (const MjlsReport& rep : mc.mjls_reports()) {
    CHECK(rep.modes.size() == 9);  // full and free/locked for each of four joints
    CHECK(rep.iterations > 1);
    CHECK(rep.max_residual <= 1e-9);
  }
  // Without jumps the full mode's MJLS gain is the walk's own LQR gain.
  FaultWalkSpec z = s;
  z.mjls.fault_rate = 0;
  Walker w2(z.walk);
  ModeControllers zero(w2, failable_joints(w2), 0.05, z.mjls);
  const Eigen::MatrixXd K0 = zero.mjls(0, FaultMode{}, false)[0].design.K;
  const Eigen::MatrixXd K = w2.controllers(0)[0].design.K;
  CHECK((K0 - K).norm() <= 1e-9 * K.norm());
}

TEST_CASE("fault walk: bad input is refused with its reason") {
  FaultWalkSpec s = testing::fault_walk_spec(2);
  s.faults = {parse_walk_fault("free:right_ankle@0.3")};  // the stance ankle: not a joint of both phases
  CHECK_THROWS_WITH_AS(run_fault_walk(s), doctest::Contains("not a joint that can fail"), InvalidArgument);
  s.faults = {};
  s.detection.dwell = 0;
  CHECK_THROWS_WITH_AS(run_fault_walk(s), doctest::Contains("dwell"), InvalidArgument);
  s.detection = DetectionOptions{};
  s.detection.observer_gain = 2000;
  CHECK_THROWS_WITH_AS(run_fault_walk(s), doctest::Contains("below 1"), InvalidArgument);
  s.detection = DetectionOptions{};
  s.brakes.touchdown_guard = 1;
  CHECK_THROWS_WITH_AS(run_fault_walk(s), doctest::Contains("touchdown guard"), InvalidArgument);
  s.brakes = BrakeOptions{};
  s.walk.step.faults = {{0.1, FaultKind::free, "left_knee", {}}};
  CHECK_THROWS_AS(run_fault_walk(s), InvalidArgument);
}

TEST_CASE("fault walk: nothing is reported after the walk ends (a foot that lifts cuts the step)") {
  FaultWalkSpec s = testing::fault_walk_spec(2);
  s.strategy = FaultStrategy::switching;
  s.faults = {parse_walk_fault("free:right_knee@0.5"), parse_walk_fault("repair:right_knee@0.6"),
              parse_walk_fault("locked:left_hip@0.7")};
  const FaultWalkResult r = run_fault_walk(s);
  REQUIRE(!r.walk.completed);
  double end = 0;
  for (const WalkStep& st : r.walk.steps) end = st.start_time + st.duration;
  CAPTURE(end);
  for (const PlantEvent& e : r.plant_events) CHECK(e.time <= end + 1e-12);
  for (const DetectedFault& d : r.detections) CHECK(d.time <= end + 1e-12);
  for (const ModeChange& m : r.modes) CHECK(m.time <= end + 1e-12);
  // The step's trajectory, its plants and its events end together.
  const WalkStep& last = r.walk.steps.back();
  CHECK(last.run.plant_of_sample.size() == static_cast<std::size_t>(last.run.trajectory.num_samples()));
  CHECK(last.run.plant_variants.size() == static_cast<std::size_t>(last.run.plant_of_sample.back() + 1));
  if (end < 0.6) CHECK(r.faults_not_reached.size() == 2);
}
