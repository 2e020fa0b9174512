// run_experiment: the unit of every command — designs per schedule entry, the run, its score — and
// its JSON; the thesis preset's settings.
#include <doctest/doctest.h>

#include <string>

#include "runtime/common/error.h"
#include "runtime/experiment/experiment.h"
#include "runtime/experiment/experiment_json.h"
#include "runtime/preset/thesis.h"

using namespace bipedlqr;

TEST_CASE("the thesis preset: its constants and its experiment") {
  const ExperimentSpec s = thesis::experiment();
  CHECK(s.model == "leines2010");
  CHECK(s.phase == "right_ssp");
  CHECK(s.gamma == 1e-7);
  CHECK(s.ssp == 0.9);
  CHECK(s.step == 0.1);
  CHECK(s.torque == OperatingTorque::thesis);
  CHECK(s.reference == gait::ReferenceMode::interpolated);
  CHECK(s.min_hip_height == 0.4);
  CHECK(s.schedule == std::vector<double>{0.0});
  // The gait in the phase's coordinate order, Table 4's numbers.
  CHECK(s.gait.joint_names ==
        std::vector<std::string>{"right_knee", "right_hip", "left_hip", "right_ankle", "left_knee"});
  CHECK(s.gait.q0[1] == -0.6632);
  const ExperimentSpec left = thesis::experiment("leines2010", "left_ssp");
  CHECK(left.gait.joint_names[0] == "left_knee");
  CHECK_THROWS_AS(thesis::experiment("leines2010", "right_ssp_free_left_knee"), InvalidArgument);  // not a phase
}

TEST_CASE("a schedule gives one design per entry; the run and its score cover the SSP") {
  ExperimentSpec s = thesis::experiment();
  s.schedule = {0.0, 0.3, 0.6};
  const ExperimentResult r = run_experiment(s);
  REQUIRE(r.designs.size() == 3);
  CHECK(r.designs[1].linear.x_star != r.designs[0].linear.x_star);  // linearized at another gait time
  CHECK(r.sim.completed);
  CHECK(r.score.reached_end);
  CHECK(r.score.scored_duration == 0.9);
  CHECK(r.score.scored_instants == 10);
  CHECK(r.score.actuated.size() == 5);
  CHECK(r.spec.schedule == s.schedule);
}

TEST_CASE("a fault's joint leaves the actuated PI; a locked plant gets its own design") {
  ExperimentSpec s = thesis::experiment();
  s.faults = {{0.0, FaultKind::locked, "left_knee", {}}};
  s.controller_variant = "right_ssp_locked_left_knee";
  const ExperimentResult r = run_experiment(s);
  CHECK(r.designs.at(0).care.K.rows() == 4);
  CHECK(r.sim.plant_variants == std::vector<std::string>{"right_ssp_locked_left_knee"});
  CHECK(std::find(r.score.actuated.begin(), r.score.actuated.end(), "left_knee") == r.score.actuated.end());
  CHECK(r.score.actuated.size() == 4);
}

TEST_CASE("a design with no stabilizing solution names itself; a bad spec is refused") {
  ExperimentSpec s = thesis::experiment();
  for (const std::string& name : s.gait.joint_names) s.q_by_state["q:" + name] = 0, s.q_by_state["qd:" + name] = 0;
  s.schedule = {0.0, 0.3};
  CHECK_THROWS_WITH_AS(run_experiment(s),
                       doctest::Contains("designing the controller for right_ssp of leines2010 at t = 0 s"),
                       NoSolution);
  ExperimentSpec bad = thesis::experiment();
  bad.ssp = 0;
  CHECK_THROWS_AS(run_experiment(bad), InvalidArgument);
  bad = thesis::experiment();
  bad.model.clear();
  CHECK_THROWS_AS(run_experiment(bad), InvalidArgument);
  bad = thesis::experiment();
  bad.gait = thesis::left_ssp_conditions();  // the other leg's joint names: no right_ankle
  CHECK_THROWS_AS(run_experiment(bad), InvalidArgument);
}

TEST_CASE("an unstable rk4 step reports the step the closed loop needs") {
  ExperimentSpec s = thesis::experiment();
  s.integrator.kind = IntegratorKind::rk4;
  s.integrator.step = 1e-4;
  const ExperimentResult r = run_experiment(s);
  REQUIRE(r.sim.failure_kind == FailureKind::integrator);
  CHECK(r.sim.failure.find("needs dt below") != std::string::npos);
}

TEST_CASE("experiment_json: the summary and every input") {
  ExperimentSpec s = thesis::experiment();
  s.faults = {{0.3, FaultKind::free, "left_knee", {}}};
  s.torque_limit = 400;
  const nlohmann::json j = experiment_json(run_experiment(s));
  REQUIRE(j.contains("inputs"));
  const nlohmann::json& in = j["inputs"];
  for (const char* key :
       {"model",      "phase",       "controller",      "controller_variant", "gamma",          "q_by_state",
        "r_by_input", "ssp_s",       "step_s",          "operating_torque",   "reference",      "schedule_s",
        "faults",     "feedforward", "torque_limit_nm", "integrator",         "lock_angle_rad", "min_hip_height_m",
        "on_failure", "gait"})
    CHECK_MESSAGE(in.contains(key), "missing " << key);
  CHECK(in["ground"] == nlohmann::json{{"kind", "rigid"}});
  CHECK(in["torque_limit_nm"].get<double>() == 400);
  CHECK(in["faults"][0]["time_s"].get<double>() == 0.3);
  CHECK(in["operating_torque"] == "thesis");
  CHECK(in["gait"]["q0_rad"].size() == 5);
  CHECK(j["status"] == "completed");
}
