// bipedlqr gait design as a user runs it: the documented JSON, the gait file every command then
// reads with --gait FILE, infeasible requests (exit 3) and bad input (exit 2).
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

namespace {

std::string work(const std::string& name) {
  fs::create_directories(WORK_DIR);
  return (fs::path(WORK_DIR) / name).string();
}

}  // namespace

TEST_CASE("gait design --json --out: the documented keys, a gait file the other commands walk") {
  const std::string out = work("designed.toml");
  fs::remove(out);
  const json j = run_json("gait design --starts 2 --verify-steps 3 --json --out " + out);
  cli_test::has_keys(j, {"feasible",
                         "cost",
                         "objective",
                         "min_clearance_m",
                         "min_normal_force_n",
                         "max_friction_ratio",
                         "max_torque_ratio",
                         "periodicity_error",
                         "out",
                         "thesis_gait_cost",
                         "open_loop",
                         "walk",
                         "poincare",
                         "floquet_multipliers",
                         "bezier_rad",
                         "starts_run",
                         "constraints_hold",
                         "infeasible_reason",
                         "closed_loop_ok",
                         "torque_limit_nm",
                         "samples",
                         "seed",
                         "gamma"});
  REQUIRE(j["feasible"] == true);
  CHECK(j["objective"] == "torque");
  CHECK(j["out"] == out);
  CHECK(j["cost"].get<double>() < j["thesis_gait_cost"].get<double>());
  CHECK(j["periodicity_error"].get<double>() < 1e-8);
  CHECK(j["open_loop"]["completed"] == true);
  REQUIRE(fs::exists(out));
  // The file: Bézier coefficients, the design's record; every command takes it.
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(text.find("bezier_rad = [") != std::string::npos);
  CHECK(text.find("[design]") != std::string::npos);
  const json sim = run_json("simulate --json --gait " + out);
  CHECK(sim["inputs"]["ssp_s"].get<double>() == doctest::Approx(0.8));
  CHECK(sim["inputs"]["reference"] == "polynomial");
  CHECK(sim["inputs"]["gait"]["kind"] == "bezier");
  const json walk = run_json("walk --steps 2 --json --gait " + out);
  CHECK(walk["steps"].size() >= 1);
  CHECK(run_json("gait --json --gait " + out)["ssp_s"].get<double>() == doctest::Approx(0.8));
  CHECK(run_json("lqr --json --gait " + out).contains("K"));
  CHECK(run_json("tune --scenario gait=" + out + ",feedforward=true --tune gamma --max-evals 3 --quiet --json")
            .contains("objective_best"));
  CHECK(run("tune --scenario gait=" + out + ",ssp=0.9 --tune gamma --max-evals 3 --quiet").status == 2);
  // The file says which model it was designed for: another model's commands refuse it.
  const cli_test::Run other = run_all("simulate --model leines2010-anatomical --gait " + out);
  CHECK(other.status == 2);
  CHECK(other.out.find("designed for model leines2010") != std::string::npos);
  // A designed gait fixes t_f: another --ssp is refused, naming it.
  const cli_test::Run bad = run_all("simulate --gait " + out + " --ssp 0.9");
  CHECK(bad.status == 2);
  CHECK(bad.out.find("--ssp") != std::string::npos);
  CHECK(bad.out.find("0.8") != std::string::npos);
}

TEST_CASE("gait design: an infeasible request is reported with its violation, exit 3, no file") {
  const std::string out = work("infeasible.toml");
  fs::remove(out);
  const cli_test::Run r = run("gait design --step-length 3 --starts 1 --max-evaluations 60 --json --out " + out);
  CHECK(r.status == 3);
  const json j = json::parse(r.out);
  CHECK(j["feasible"] == false);
  CHECK(j["max_violation"].get<double>() > 1);
  CHECK(j["out"].is_null());
  CHECK_FALSE(fs::exists(out));
  const cli_test::Run weak = run_all("gait design --torque-limit 1 --starts 1 --max-evaluations 60");
  CHECK(weak.status == 3);
  CHECK(weak.out.find("INFEASIBLE") != std::string::npos);
}

TEST_CASE("gait design --free: a limping gait of two steps, its file walked with the joint free") {
  const std::string out = work("limping.toml");
  fs::remove(out);
  const json j = run_json(
      "gait design --free left_knee --torque-limit 60 --samples 20 --starts 1 --verify-steps 2 "
      "--json --out " +
      out);
  REQUIRE(j["feasible"] == true);
  CHECK(j["free_joint"] == "left_knee");
  CHECK(j["next_joint_names"][0] == "left_knee");
  CHECK(j["passive_fit_error_rad"].get<double>() < 1e-3);
  CHECK(j["thesis_gait_cost"].is_null());  // two steps: not the thesis' one
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(text.find("[next]") != std::string::npos);
  CHECK(text.find("free_joint = \"left_knee\"") != std::string::npos);
  // Walked with the joint free, each step its own gait (the left SSP's is the file's [next]).
  const json w =
      run_json("walk --steps 2 --json --variant right_ssp_free_left_knee --controller reduced --gait " + out);
  REQUIRE(w["steps"].size() >= 1);
  const json sim = run_json("simulate --json --gait " + out);
  CHECK(sim["inputs"]["next_gait"]["kind"] == "bezier");
  CHECK(sim["inputs"]["next_gait"]["joint_names"][0] == "left_knee");
}

TEST_CASE("gait design: a grid too coarse for the gait is caught by the re-simulation: infeasible, exit 3") {
  // At 5 instants the optimizer holds a 20 N·m limit; between them the re-simulated torques break it.
  const cli_test::Run r = run_all("gait design --samples 4 --torque-limit 20 --starts 1 --verify-steps 0 --json");
  CHECK(r.status == 3);
  CHECK(r.out.find("re-simulation breaks them") != std::string::npos);
}

TEST_CASE("--gait: a device or a missing file is refused, never read forever") {
  for (const char* path : {"/dev/zero", "/nonexistent/gait.toml"}) {
    CAPTURE(path);
    const cli_test::Run r = run_all(std::string("simulate --gait ") + path);
    CHECK(r.status == 2);
    CHECK(r.out.find(path) != std::string::npos);
  }
}

TEST_CASE("gait design: bad input is refused naming the option (exit 2)") {
  for (const char* args : {"--step-length -1", "--step-length 0", "--duration 0.5 --speed 1", "--degree 2",
                           "--degree 3.5", "--objective speed", "--friction 0", "--samples 7", "--starts 0",
                           "--phase middle", "--torque-limit -3", "--model nobody", "--out /proc/x.toml"}) {
    CAPTURE(args);
    const cli_test::Run r = run_all(std::string("gait design --verify-steps 0 ") + args);
    CHECK(r.status == 2);
    const std::string first = std::string(args).substr(0, std::string(args).find(' '));
    CHECK(r.out.find(first == "--model" ? "nobody" : first) != std::string::npos);
  }
}
