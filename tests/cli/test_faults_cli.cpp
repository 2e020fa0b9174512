// Fault-tolerant walking from the command line: `walk --fault … --strategy …` and the `faults` study,
// their documented JSON, determinism across threads, the heat maps, the TV-LQR and the MPC as the
// nominal controller, and bad input (exit 2).
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/cli/cli_run.h"

using cli_test::run;
using cli_test::run_all;
using cli_test::run_json;
using nlohmann::json;
namespace fs = std::filesystem;

TEST_CASE("walk --fault --strategy: the fault tolerance's JSON; several faults and a repair") {
  const json j = run_json(
      "walk --steps 3 --fault free:left_hip@0.2 --fault repair:left_hip@0.5 --fault locked:right_hip@step:2:0.3 "
      "--strategy switch --detect delay:0.02 --json");
  REQUIRE(j.contains("fault_tolerance"));
  const json& f = j["fault_tolerance"];
  cli_test::has_keys(f, {"strategy", "detection", "faults", "plant_events", "modes", "detections", "fault_time_s",
                         "detection_latency_s", "detected_correctly", "false_alarms", "faults_not_reached"});
  CHECK(f["strategy"] == "switch");
  CHECK(f["detection"]["kind"] == "delay");
  REQUIRE(f["faults"].size() == 3);
  CHECK(f["faults"][2] == "locked:right_hip@step:2:0.3");
  REQUIRE(f["plant_events"].size() >= 2);
  CHECK(f["plant_events"][0]["event"] == "free:left_hip");
  CHECK(f["plant_events"][1]["event"] == "repair:left_hip");
  CHECK(f["detection_latency_s"].get<double>() == doctest::Approx(0.02));
  CHECK(f["modes"][0]["mode"] == "free:left_hip");
  CHECK(f["modes"][1]["mode"] == "full");
  // The walk's own document is all there.
  cli_test::has_keys(j, {"status", "steps_completed", "steps", "designs"});
}

TEST_CASE("walk --fault: the observer detects it; the text report says so") {
  const auto r = run("walk --steps 2 --fault free:left_knee@0.5 --strategy switch+brakes --noise-qd 0.001");
  REQUIRE(r.status == 0);
  CHECK(r.out.find("strategy switch+brakes, detection by the momentum observer") != std::string::npos);
  CHECK(r.out.find("detected: free:left_knee") != std::string::npos);
  CHECK(r.out.find("mode locked:left_knee (brake)") != std::string::npos);
  CHECK(r.out.find("classified correctly") != std::string::npos);
  // With the MJLS gains the walk's JSON reports each phase's coupled Riccati solve.
  const json m = run_json("walk --steps 2 --fault free:left_knee@0.5 --strategy mjls+brakes --json");
  REQUIRE(m["fault_tolerance"]["mjls"].size() == 2);
  for (const json& e : m["fault_tolerance"]["mjls"]) {
    CHECK(e["brakes"] == true);
    CHECK(e["modes"].size() == 9);
    CHECK(e["max_residual"].get<double>() <= 1e-9);
  }
}

TEST_CASE("faults --json: the documented keys, the same bytes with one and two threads") {
  const std::string args = "faults --scenarios 50 --seed 3 --steps 2 --json";
  const auto one = run(args + " --threads 1"), two = run(args + " --threads 2");
  REQUIRE(one.status == 0);
  REQUIRE(two.status == 0);
  CHECK(one.out == two.out);
  const json j = json::parse(one.out);
  CHECK(j["scenarios"] == 50);
  CHECK(j["seed"] == 3);
  REQUIRE(j["strategies"].size() == 5);
  const char* names[] = {"none", "switch", "mjls", "switch+brakes", "mjls+brakes"};
  for (std::size_t s = 0; s < 5; ++s) {
    const json& e = j["strategies"][s];
    CHECK(e["name"] == names[s]);
    cli_test::has_keys(e, {"walks_completed", "steps_completed", "mean_pi_position", "worst_pi_position",
                           "mean_detection_latency_s", "by_fault", "false_alarms", "peak_torque_nm"});
    CHECK(e["by_fault"].size() == 8);  // four joints, two types
  }
  REQUIRE(j["mjls"].size() == 4);  // both phases, with and without brakes
  for (const json& m : j["mjls"]) CHECK(m["max_residual"].get<double>() <= 1e-9);
  CHECK(j["scenario_list"].size() == 50);
}

TEST_CASE("faults --json: a figure no walk has is null, not zero") {
  // RK4 at its default step is unstable on the γ = 1e-7 loop: every walk ends before Δ, with no PI.
  const json j = run_json("faults --scenarios 3 --steps 1 --strategies none --integrator rk4 --json");
  const json& s = j["strategies"][0];
  CHECK(s["walks_completed"] == 0);
  CHECK(s["mean_pi_position"].is_null());
  CHECK(s["worst_pi_position"].is_null());
  for (const json& b : s["by_fault"])
    if (b["walks"] == 0) CHECK(b["peak_torque_nm"].is_null());
}

TEST_CASE("faults --svg: a heat map per strategy, only after the study ran") {
  const fs::path dir = fs::path(WORK_DIR) / "heat";
  fs::remove_all(dir);
  const auto r = run("faults --scenarios 6 --seed 1 --steps 1 --strategies none,mjls --svg " + dir.string());
  REQUIRE(r.status == 0);
  CHECK(fs::exists(dir / "success_none.svg"));
  CHECK(fs::exists(dir / "success_mjls.svg"));
  CHECK(!fs::exists(dir / "success_switch.svg"));
  CHECK(r.out.find("scenarios/s") != std::string::npos);
}

TEST_CASE("faults --gait: a gait file, and a gait of two steps whose [next] is walked") {
  // The thesis' Table 4 with its [next] step: the mirror (the walk a file without [next] makes), and
  // a step whose right hip lands at 0.60 rad instead of 0.6632.
  auto next_step = [](const std::string& right_hip_qf) {
    std::string t = "\n[next]\nphase = \"left_ssp\"\n";
    const char* joints[][3] = {{"right_knee", "-0.6632", "-0.6632"},
                               {"left_knee", "0.6632", "0.6632"},
                               {"left_hip", "-0.6632", "0.0"},
                               {"right_hip", "0.0", ""},
                               {"left_ankle", "0.0", "-0.6632"}};
    for (const auto& j : joints) {
      const std::string name = j[0], qf = *j[2] ? j[2] : right_hip_qf;
      const std::string rate = name == "right_knee" || name == "left_ankle" ? "-0.03" : "0.03";
      t += "\n[[next.joint]]\nname = \"" + name + "\"\nq0_rad = " + j[1] + "\nqf_rad = " + qf +
           "\nqd0_rad_s = " + rate + "\nqdf_rad_s = " + rate + "\n";
    }
    return t;
  };
  const std::string table4 = std::string(GAIT_DATA_DIR) + "/table4.toml";
  std::ifstream in(table4);
  const std::string base((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string mirror = cli_test::write_temp("mirror.toml", base + next_step("0.6632"));
  const std::string limp = cli_test::write_temp("limp.toml", base + next_step("0.60"));
  const std::string args = "faults --scenarios 4 --steps 2 --strategies none,switch --json";
  const auto plain = run(args), with_file = run(args + " --gait " + table4),
             with_mirror = run(args + " --gait " + mirror), with_limp = run(args + " --gait " + limp);
  REQUIRE(plain.status == 0);
  CHECK(with_file.out == plain.out);
  CHECK(with_mirror.out == plain.out);
  REQUIRE(with_limp.status == 0);
  CHECK(with_limp.out != plain.out);
  const auto missing = run_all("faults --scenarios 4 --gait " + std::string(WORK_DIR) + "/no-such-gait.toml");
  CHECK(missing.status == 2);
  CHECK(missing.out.find("--gait") != std::string::npos);
}

TEST_CASE("walk and faults --controller tvlqr|mpc: the nominal controller until the detection, named in the JSON") {
  // A fault walk with the TV-LQR: the detection switches to the per-mode controller, and says so.
  const std::string walk = "walk --steps 2 --controller tvlqr --period 0.01 --feedforward --fault free:left_knee@0.3";
  const json w = run_json(walk + " --strategy switch --json");
  CHECK(w["controller"] == "tvlqr");
  CHECK(w["control_period_s"].get<double>() == doctest::Approx(0.01));
  const json& f = w["fault_tolerance"];
  REQUIRE(f["modes"].size() >= 1);
  CHECK(f["modes"][0]["cause"] == "detected free:left_knee");
  CHECK(f["modes"][0]["controller"] == "free:left_knee LQR");
  CHECK(f["detected_correctly"] == true);
  const auto text = run(walk + " --strategy switch");
  REQUIRE(text.status == 0);
  CHECK(text.out.find("nominal controller tvlqr") != std::string::npos);
  CHECK(text.out.find("mode free:left_knee (detected free:left_knee): free:left_knee LQR") != std::string::npos);
  // Without a reaction the TV-LQR keeps acting after the detection.
  const json none = run_json(walk + " --strategy none --json");
  REQUIRE(none["fault_tolerance"]["modes"].size() >= 1);
  CHECK(none["fault_tolerance"]["modes"][0]["controller"] == "nominal tvlqr");
  // The study: the nominal controller in its JSON, the same bytes with one and two threads.
  const std::string study =
      "faults --controller tvlqr --period 0.01 --feedforward --scenarios 6 --seed 2 --steps 2 "
      "--strategies none,switch,mjls --json";
  const auto one = run(study + " --threads 1"), two = run(study + " --threads 2");
  REQUIRE(one.status == 0);
  REQUIRE(two.status == 0);
  CHECK(one.out == two.out);
  const json j = json::parse(one.out);
  CHECK(j["controller"] == "tvlqr");
  CHECK(j["control_period_s"].get<double>() == doctest::Approx(0.01));
  // The MPC's options are the walk's.
  const json mpc = run_json(
      "faults --controller mpc --period 0.01 --horizon 0.1 --resolve-period 0.02 --torque-limit 300 --scenarios 2 "
      "--steps 1 --strategies none,switch --json");
  CHECK(mpc["controller"] == "mpc");
  CHECK(mpc["mpc_horizon_s"].get<double>() == doctest::Approx(0.1));
  CHECK(mpc["mpc_resolve_period_s"].get<double>() == doctest::Approx(0.02));
  CHECK(mpc["scenario_list"].size() == 2);
}

TEST_CASE("walk --controller mpc: a step that begins under the per-mode controller is handed back after a repair") {
  // Step 2 starts in the fault's mode (the MPC never made a plan for it); the repair hands the run
  // back to the MPC between its re-solve times: it solves at once (it used to read an empty plan).
  const json w = run_json(
      "walk --fault free:left_knee@0.5 --fault repair:left_knee@step:2:0.01 --detect delay:0.005 --strategy switch "
      "--controller mpc --steps 2 --period 0.01 --resolve-period 0.1 --json");
  const json& modes = w["fault_tolerance"]["modes"];
  REQUIRE(modes.size() >= 2);
  CHECK(modes.back()["controller"] == "nominal mpc");
  REQUIRE(w.contains("mpc"));
  CHECK(w["mpc"]["solves"].get<long>() > 0);
}

TEST_CASE("fault walks and studies: bad input exits 2 with the reason") {
  const std::pair<const char*, const char*> cases[] = {
      {"walk --steps 2 --fault free:nose@0.3", "not a joint that can fail"},
      {"walk --steps 2 --fault free:right_ankle@0.3", "not a joint that can fail"},
      {"walk --steps 2 --fault free:left_knee@9", "lasts at most"},
      {"walk --steps 2 --fault free:left_knee@step:3:0.1", "2 steps"},
      {"walk --steps 2 --fault repair:left_knee@0.3", "has not failed"},
      {"walk --steps 2 --fault free:left_knee@0.3 --fault free:right_hip@0.6", "repair it first"},
      {"walk --steps 2 --fault free:left_knee@0.3 --strategy sometimes", "sometimes"},
      {"walk --steps 2 --fault free:left_knee@0.3 --detect delay:-1", "delay"},
      {"walk --steps 2 --fault free:left_knee@0.3 --dwell 0.0001", "dwell"},
      {"walk --steps 2 --fault free:left_knee@0.3 --strategy switch --poincare", "--poincare"},
      {"faults --scenarios 0", "--scenarios"},
      {"faults --scenarios -3", "--scenarios"},
      {"faults --scenarios 5 --strategies none,bogus", "bogus"},
      {"faults --scenarios 5 --strategies none,none", "twice"},
      {"faults --scenarios 5 --threads -1", "--threads"},
      {"faults --scenarios 5 --fault free:left_knee@0.3", "--fault"},
      {"faults --scenarios 5 --variant right_ssp_free_right_knee", "full model"},
      {"faults --scenarios 5 --controller reduced", "drop --controller"},
      {"walk --steps 2 --fault free:right_knee@0.5 --strategy switch --controller reduced", "drop --controller"},
      {"walk --steps 2 --controller reduced --fault free:right_knee@step:2:0.3", "--fault-step K"},
      {"walk --steps 2 --fault free:right_knee@step:1:0.3 --fault-step 2", "names its step"},
      {"walk --steps 2 --fault free:left_knee@0.3 --detect-period 1e-9", "sampling period"},
      {"walk --steps 2 --fault free:left_knee@0.3 --dwell 1e9", "at most 10 s"},
      {"faults --scenarios 2000000", "--scenarios"},
      {"walk --steps 2 --controller tvlqr --fault free:left_knee@0.3 --strategy switch --poincare", "--poincare"},
      {"walk --steps 2 --controller tvlqr --variant right_ssp_locked_left_knee --strategy switch", "full model"},
      {"faults --scenarios 2 --controller reduced", "drop --controller"},
      {"faults --scenarios 2 --controller tvlqr --period 0.007", "does not divide"},
      {"faults --scenarios 2 --controller tvlqr --schedule 0,0.3", "--schedule"},
      {"faults --scenarios 2 --horizon 0.1", "applies to --controller mpc"},
      {"faults --scenarios 2 --controller mpc --torque-limit 0", "--torque-limit"},
      {"faults --scenarios 2 --controller mpc --period 0.0015 --horizon 0.15", "whole multiple"},
      {"walk --steps 2 --controller mpc --period 0.0015 --horizon 0.15 --fault free:left_knee@0.3", "whole multiple"},
  };
  for (const auto& c : cases) {
    const std::string args = c.first;
    CAPTURE(args);
    const auto r = run_all(args);
    CHECK(r.status == 2);
    CHECK(r.out.find(c.second) != std::string::npos);
  }
}
