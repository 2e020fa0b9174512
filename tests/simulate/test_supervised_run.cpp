// A run's plant events beyond one fault: several faults and a repair, a supervisor's brakes and
// controller switches (runtime/simulate/supervisor.h), and the bumpless transfer.
#include <doctest/doctest.h>

#include <cmath>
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
gait::Gait right_gait() { return gait::Gait(thesis::right_ssp_conditions(), 0.9); }

ControllerDesign full_controller(double gamma) {
  const LinearModel lm = linearize_at(find_variant(leines(), "right_ssp"), right_gait(), 0.0);
  const CareResult r = lqr_identity_weights(lm.A, lm.B, gamma);
  return ControllerDesign{r.K, lm.state_names, lm.input_names, lm.u_star, "full"};
}

// Brakes `joint` at `on` and releases it at `off`; switches to `other` at `switch_at` (if set).
class ScriptedSupervisor : public Supervisor {
 public:
  double on = 1e9, off = 1e9, switch_at = 1e9, bumpless = 0;
  std::string joint = "left_knee";
  const std::vector<ScheduledController>* other = nullptr;
  std::vector<double> times;
  double period() const override { return 0.01; }
  bool record_samples() const override { return true; }
  SupervisorAction sample(const SupervisorView& v) override {
    times.push_back(v.time);
    SupervisorAction a;
    if (std::abs(v.time - on) < 1e-9) a.brake = joint;
    if (std::abs(v.time - off) < 1e-9) a.release = joint;
    if (std::abs(v.time - switch_at) < 1e-9) a.schedule = other, a.bumpless_time = bumpless;
    return a;
  }
};

SimulationOptions options() {
  SimulationOptions o;
  o.duration = 0.9, o.step = 0.1;
  o.feedforward = true;
  return o;
}

}  // namespace

TEST_CASE("faults in a run: free, repaired, then another joint locked; events and plants in order") {
  const std::vector<ScheduledController> sch{{0.0, full_controller(1e-7)}};
  const std::vector<FaultEvent> faults{{0.2, FaultKind::free, "left_knee", {}},
                                       {0.4, FaultKind::repair, "left_knee", {}},
                                       {0.6, FaultKind::locked, "right_hip", {}}};
  const SimulationResult r = simulate(leines(), "right_ssp", right_gait(), sch, faults, options());
  CHECK(r.completed);
  REQUIRE(r.plant_variants.size() == 4);
  CHECK(r.plant_variants[1] == "right_ssp_free_left_knee");
  CHECK(r.plant_variants[2] == "right_ssp");
  CHECK(r.plant_variants[3] == "right_ssp_locked_right_hip");
  REQUIRE(r.plant_events.size() == 3);
  CHECK(r.plant_events[1].what == "repair:left_knee");
  CHECK(r.plant_events[1].time == doctest::Approx(0.4));
  REQUIRE(r.plant_of_sample.size() == static_cast<std::size_t>(r.trajectory.num_samples()));
  // Torque on the knee only while it is healthy; the hip's velocity zero once locked.
  for (int i = 0; i < r.trajectory.num_samples(); ++i) {
    const double t = r.trajectory.time[i];
    if (t > 0.2 + 1e-9 && t < 0.4 - 1e-9) CHECK(r.trajectory.torque(i, 4) == 0.0);
    if (t > 0.6 + 1e-9) CHECK(r.trajectory.state(i, 5 + 1) == 0.0);  // right_hip: coordinate 1
  }
}

TEST_CASE("faults in a run: out of order, two failed joints, a repair of a healthy joint are refused") {
  const std::vector<ScheduledController> sch{{0.0, full_controller(1e-7)}};
  auto message = [&](const std::vector<FaultEvent>& f) {
    try {
      simulate(leines(), "right_ssp", right_gait(), sch, f, options());
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(message({{0.4, FaultKind::free, "left_knee", {}}, {0.2, FaultKind::repair, "left_knee", {}}})
            .find("time order") != std::string::npos);
  CHECK(message({{0.2, FaultKind::free, "left_knee", {}}, {0.4, FaultKind::free, "right_hip", {}}})
            .find("one passive joint") != std::string::npos);
  CHECK(message({{0.2, FaultKind::repair, "left_knee", {}}}).find("no failed left_knee") != std::string::npos);
}

TEST_CASE("a supervisor brakes a dead joint and releases it: locked between, free after, at its samples") {
  const std::vector<ScheduledController> sch{{0.0, full_controller(1e-7)}};
  ScriptedSupervisor sup;
  sup.on = 0.3, sup.off = 0.5;
  SimulationOptions o = options();
  o.supervisor = &sup;
  const SimulationResult r =
      simulate(leines(), "right_ssp", right_gait(), sch, {{0.1, FaultKind::free, "left_knee", {}}}, o);
  REQUIRE(r.plant_variants.size() == 4);
  CHECK(r.plant_variants[1] == "right_ssp_free_left_knee");
  CHECK(r.plant_variants[2] == "right_ssp_locked_left_knee");
  CHECK(r.plant_variants[3] == "right_ssp_free_left_knee");
  REQUIRE(r.plant_events.size() == 3);
  CHECK(r.plant_events[1].what == "brake:left_knee");
  CHECK(r.plant_events[2].what == "release:left_knee");
  // Sampled every 10 ms from 0 to the end.
  REQUIRE(sup.times.size() == 90);
  CHECK(sup.times[37] == doctest::Approx(0.37));
  double lock_angle = 0;
  for (int i = 0; i < r.trajectory.num_samples(); ++i) {
    const double t = r.trajectory.time[i];
    if (std::abs(t - 0.3) < 1e-12) lock_angle = r.trajectory.state(i, 4);
    if (t > 0.3 + 1e-9 && t < 0.5 - 1e-9) {
      CHECK(r.trajectory.state(i, 9) == 0.0);
      CHECK(r.trajectory.state(i, 4) == lock_angle);
    }
  }
  // A brake on a healthy joint while another has failed is ignored and logged.
  ScriptedSupervisor wrong;
  wrong.on = 0.3, wrong.joint = "right_hip";
  o.supervisor = &wrong;
  const SimulationResult w =
      simulate(leines(), "right_ssp", right_gait(), sch, {{0.1, FaultKind::free, "left_knee", {}}}, o);
  REQUIRE(w.plant_events.size() == 2);
  CHECK(w.plant_events[1].what == "ignored brake:right_hip");
  CHECK(w.plant_variants.size() == 2);
}

TEST_CASE("a supervisor's switch: hard, the command jumps by the new u* and gain; bumpless, it does not") {
  const std::vector<ScheduledController> sch{{0.0, full_controller(1e-7)}};
  std::vector<ScheduledController> other{{0.0, full_controller(1e-5)}};
  other[0].design.u_star *= 0.5;  // a different operating torque: a step in the command
  auto jump_at = [&](double bumpless) {
    ScriptedSupervisor sup;
    sup.switch_at = 0.4, sup.other = &other, sup.bumpless = bumpless;
    SimulationOptions o = options();
    o.supervisor = &sup;
    const SimulationResult r = simulate(leines(), "right_ssp", right_gait(), sch, {}, o);
    REQUIRE(r.completed);
    CHECK(r.controller_switches == 1);
    // The rows at t = 0.4: the end of the stretch before and the start of the one after.
    double jump = 0;
    for (int i = 1; i < r.trajectory.num_samples(); ++i)
      if (std::abs(r.trajectory.time[i] - 0.4) < 1e-12 && std::abs(r.trajectory.time[i - 1] - 0.4) > 1e-12 &&
          i + 1 < r.trajectory.num_samples())
        jump = (r.trajectory.torque.row(i + 1) - r.trajectory.torque.row(i)).cwiseAbs().maxCoeff();
    return jump;
  };
  const double hard = jump_at(0), soft = jump_at(0.05);
  CHECK(hard > 1.0);
  CHECK(soft < 0.1 * hard);
}
