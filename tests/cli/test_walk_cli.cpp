// bipedlqr walk as a user runs it: its documented JSON, its files, and bad input (exit 2).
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

TEST_CASE("walk --json: the documented keys, one object per step, the Poincaré analysis") {
  const json j = run_json("walk --steps 4 --json --poincare");
  cli_test::has_keys(j, {"status", "steps_completed", "failure", "failure_kind", "steps", "fixed_point_found",
                         "floquet_multipliers", "poincare", "touchdown", "dsp", "designs"});
  CHECK(j["touchdown"] == "event");
  CHECK(j["dsp"] == "impact");
  const int done = j["steps_completed"];
  CHECK(j["steps"].size() == static_cast<std::size_t>(j["status"] == "completed" ? 4 : done + 1));
  CHECK((j["status"] == "completed") == j["failure"].is_null());
  for (const json& s : j["steps"])
    cli_test::has_keys(s, {"phase", "duration_s", "step_length_m", "touchdown_error_m", "impact_energy_loss_j",
                           "pi_position", "pi_velocity", "min_normal_force_n", "max_friction_ratio"});
  CHECK(j["steps"][0]["phase"] == "right_ssp");
  CHECK(j["steps"][1]["phase"] == "left_ssp");
  CHECK(j["designs"] == 2);
  for (const json& l : j["floquet_multipliers"]) {
    REQUIRE(l.size() == 2);
    CHECK(l[0].is_number());
  }
}

TEST_CASE("walk --ground compliant: said as such, echoed in the JSON") {
  const json j = run_json("walk --steps 2 --ground compliant --json");
  CHECK(j["ground"]["kind"] == "compliant");
  CHECK(j["ground"]["stiffness_n_m"].get<double>() == 1e5);
  CHECK(run_json("walk --steps 1 --json")["ground"]["kind"] == "rigid");
  const cli_test::Run text = run("walk --steps 1 --ground compliant");
  CHECK(text.status == 0);
  CHECK(text.out.find("compliant ground") != std::string::npos);
}

TEST_CASE("walk --dsp reset --touchdown time: the thesis' assumptions, said as such") {
  const json j = run_json("walk --steps 3 --dsp reset --touchdown time --json");
  CHECK(j["dsp"] == "reset");
  CHECK(j["touchdown"] == "time");
  REQUIRE(j["status"] == "completed");
  for (const json& s : j["steps"]) CHECK(s["duration_s"].get<double>() == doctest::Approx(0.9));
  const cli_test::Run text = run("walk --steps 2 --dsp reset");
  CHECK(text.status == 0);
  CHECK(text.out.find("dsp reset") != std::string::npos);
}

TEST_CASE("walk --csv and --svg write the trajectory and the figures") {
  const fs::path dir = fs::path(WORK_DIR) / "walk-out";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string csv = (dir / "walk.csv").string(), svg = (dir / "figures").string();
  const cli_test::Run r = run("walk --steps 2 --csv " + csv + " --svg " + svg);
  REQUIRE(r.status == 0);
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  CHECK(header.rfind("time_s,step,phase,stance_foot_x_m,q1:right_knee|left_knee", 0) == 0);
  std::string line, last;
  int lines = 0;
  while (std::getline(in, line)) ++lines, last = line;
  CHECK(lines > 20);
  CHECK(last.find(",2,left_ssp,") != std::string::npos);
  CHECK(fs::exists(fs::path(svg) / "step-01-errors.svg"));
  CHECK(fs::exists(fs::path(svg) / "step-02-errors.svg"));
  for (const char* name : {"walk_strip.svg", "walk_animation.svg"}) {
    std::ifstream f(fs::path(svg) / name);
    const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    CHECK_MESSAGE(text.find("</svg>") != std::string::npos, name);
  }
  std::ifstream anim(fs::path(svg) / "walk_animation.svg");
  const std::string a((std::istreambuf_iterator<char>(anim)), std::istreambuf_iterator<char>());
  CHECK(a.find("<animate") != std::string::npos);
}

TEST_CASE("walk --poincare after a first step that fails: the walk is reported, the analysis says why not") {
  const json j = run_json("walk --steps 2 --min-step-fraction 0.99 --max-overrun 0 --poincare --json");
  CHECK(j["status"] == "failed");
  CHECK(j["fixed_point_found"] == false);
  CHECK(j["poincare"]["message"].get<std::string>().find("not run") != std::string::npos);
  CHECK(j["poincare"]["stable"].is_null());
  CHECK(j["steps"][0]["step_length_m"].is_null());
}

TEST_CASE("walk and simulate: an output place that takes no files is refused before the work, naming the option") {
  // /proc takes no new files, whatever access() says to root.
  for (const char* args : {"walk --steps 2 --csv /proc/bipedlqr-walk.csv", "walk --steps 2 --svg /proc/bipedlqr-walk",
                           "simulate --csv /proc/bipedlqr-run.csv"}) {
    const cli_test::Run r = run_all(args);
    INFO(args, ": ", r.out);
    CHECK(r.status == 2);
    const std::string option = std::string(args).find("--csv") != std::string::npos ? "--csv" : "--svg";
    CHECK(r.out.find(option + ":") != std::string::npos);
    CHECK(r.out.find("walk of") == std::string::npos);  // nothing was run
  }
}

TEST_CASE("walk: bad input exits 2 naming the option") {
  for (const char* args : {"--steps 0",
                           "--steps -3",
                           "--steps 1.5",
                           "--friction 0",
                           "--friction -1",
                           "--min-step-fraction 0",
                           "--min-step-fraction 1",
                           "--min-step-fraction 1.2",
                           "--max-overrun -0.1",
                           "--max-overrun 11",
                           "--fault-step 2",
                           "--fault free:no_joint@0.3",
                           "--controller reduced --fault free:left_knee@0.3 --fault-step 2 --steps 3",
                           "--touchdown sometimes",
                           "--dsp bounce",
                           "--gait no-such-gait.toml",
                           "--fault free:right_ankle@0.3",
                           "--fault free:left_knee@0.3 --fault-step 5 --steps 2",
                           "--on-failure continue",
                           "--ground bouncy",
                           "--ground compliant --ground-stiffness -1",
                           "--ground-friction 0.8",
                           "--noise-q 0.01",
                           "--steps 1 --threshold 2",
                           "--steps 1 --detect oracle",
                           "--variant right_ssp_free_left_knee --fault free:left_knee@0.3 --brake-window 0.1",
                           "--min-hip-height -5"}) {
    const cli_test::Run r = run_all(std::string("walk ") + args);
    INFO(args, ": ", r.out);
    CHECK(r.status == 2);
    CHECK(r.out.find("Error") == std::string::npos);  // not a CLI11 or an uncaught exception's banner
  }
}

TEST_CASE("walk: an option of the fault tolerance on a walk without it is refused, not ignored") {
  const cli_test::Run r = run_all("walk --steps 1 --noise-q 0.01");
  CHECK(r.status == 2);
  CHECK(r.out.find("--noise-q: only a fault-tolerant walk reads it") != std::string::npos);
  // With a strategy the same option is read.
  CHECK(run_all("walk --steps 1 --noise-q 0.01 --strategy switch").status == 0);
}
