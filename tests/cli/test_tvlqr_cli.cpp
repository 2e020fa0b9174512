// Time-varying LQR from the command line: `bipedlqr tvlqr`, `simulate --controller tvlqr`, their
// JSON, a gait file, and bad input (exit 2).
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/cli/cli_run.h"

using cli_test::run;
using cli_test::run_all;
using cli_test::run_json;
using nlohmann::json;

TEST_CASE("tvlqr --json: the knots, the gains' summary, the predicted cost; the KKT system agrees with the recursion") {
  const json j = run_json("tvlqr --gamma 1e-7 --json");
  cli_test::has_keys(j, {"model", "variant", "period_s", "horizon_s", "knots", "terminal_weight", "terminal_nres",
                         "predicted_cost", "max_abs_gain", "max_abs_feedforward_nm", "max_defect", "gains",
                         "kkt_vs_recursion", "state_names", "input_names"});
  CHECK(j["knots"] == 900);
  CHECK(j["period_s"].get<double>() == doctest::Approx(1e-3));
  CHECK(j["terminal_weight"] == "dare");
  CHECK(j["terminal_nres"].get<double>() < 1e-10);
  CHECK(j["predicted_cost"].get<double>() >= 0);
  REQUIRE(j["gains"].size() == 10);  // every Δ = 0.1 s of the 0.9 s SSP, and the last knot
  CHECK(j["gains"][0]["K"].size() == 5);
  CHECK(j["gains"][0]["K"][0].size() == 10);
  const json& c = j["kkt_vs_recursion"];
  CHECK(c["first_gain_rel_diff"].get<double>() < 1e-8);
  CHECK(c["feedforward_rel_diff"].get<double>() < 1e-8);
  CHECK(c["trajectory_rel_diff"].get<double>() < 1e-8);
  CHECK(c["kkt_relative_residual"].get<double>() < 1e-12);
  CHECK(c["agree"] == true);
  cli_test::has_keys(j, {"ssp_s", "step_s", "gait_file", "gait_kind"});
  // A shorter horizon and a coarser period: fewer knots, and without the terminal weight another cost.
  const json short_zero = run_json("tvlqr --gamma 1e-7 --period 0.01 --horizon 0.5 --terminal zero --json");
  CHECK(short_zero["knots"] == 50);
  CHECK(short_zero["terminal_nres"].is_null());
  // The text report names the check.
  const auto text = run("tvlqr --period 0.01");
  REQUIRE(text.status == 0);
  CHECK(text.out.find("as one sparse KKT system") != std::string::npos);
}

TEST_CASE(
    "simulate --controller tvlqr --json: the run's keys plus cpu_per_control_step_s; with feed-forward it tracks "
    "better than the t = 0 LQR") {
  const json lqr = run_json("simulate --gamma 1e-7 --feedforward --reference polynomial --json");
  const json tv = run_json("simulate --gamma 1e-7 --feedforward --reference polynomial --controller tvlqr --json");
  for (const auto& item : lqr.items()) CHECK_MESSAGE(tv.contains(item.key()), "missing key " << item.key());
  REQUIRE(tv.contains("cpu_per_control_step_s"));
  CHECK(tv["cpu_per_control_step_s"].get<double>() > 0);
  CHECK_FALSE(lqr.contains("cpu_per_control_step_s"));
  CHECK(tv["inputs"]["controller"] == "tvlqr");
  CHECK(tv["inputs"]["control_period_s"].get<double>() == doctest::Approx(1e-3));
  CHECK(tv["tvlqr"]["knots"] == 900);
  REQUIRE(tv["status"] == "completed");
  CHECK(tv["pi_position"].get<double>() < lqr["pi_position"].get<double>());
  // The thesis' Table 4 as a gait file gives the same design.
  const json from_file =
      run_json("simulate --gamma 1e-7 --feedforward --reference polynomial --controller tvlqr --gait " +
               std::string(GAIT_DATA_DIR) + "/table4.toml --json");
  CHECK(from_file["pi_position"] == tv["pi_position"]);
}

TEST_CASE("TV-LQR: bad input exits 2 with the reason") {
  const std::pair<const char*, const char*> cases[] = {
      {"tvlqr --period 0.007", "does not divide"},
      {"tvlqr --period 0", "--period"},
      {"tvlqr --period -0.001", "--period"},
      {"tvlqr --horizon 2", "--horizon"},
      {"tvlqr --operating-torque thesis", "step instants"},
      {"tvlqr --terminal forever", "--terminal"},
      {"tvlqr --variant right_ssp_free_left_knee", "full-order"},
      {"simulate --controller tvlqr --period 0.007", "does not divide"},
      {"simulate --controller tvlqr --schedule 0,0.3", "--schedule"},
      {"simulate --period 0.01", "applies to --controller tvlqr"},
      {"simulate --controller tvlqr --operating-torque thesis", "step instants"},
      {"simulate --controller mystery", "--controller"},
      {"tvlqr --period 1e-9", "more than 100000"},
      {"tvlqr --horizon 0", "--horizon"},
      {"simulate --controller mpc --period 0.01 --horizon 0.015 --torque-limit 300", "horizon"},
      {"simulate --controller mpc --period 0.01 --horizon 0.1 --resolve-period 0.2", "longer than the horizon"},
      {"simulate --controller mpc --torque-limit 0", "--torque-limit"},
      {"simulate --horizon 0.1", "applies to --controller mpc"},
      {"simulate --controller mpc --variant right_ssp_free_left_knee", "full state"},
      {"walk --controller tvlqr --steps 2 --variant right_ssp_locked_left_knee", "passive from the first step"},
      {"tune --scenario controller=tvlqr --max-evals 1", "not tuned"},
  };
  for (const auto& item : cases) {
    const std::string args = item.first, reason = item.second;
    const auto r = run_all(args);
    CAPTURE(args);
    CHECK(r.status == 2);
    CHECK(r.out.find(reason) != std::string::npos);
  }
}

TEST_CASE("simulate --controller mpc: within the torque limit, every solve converged, its figures in the JSON") {
  const std::string common = "simulate --gamma 1e-7 --reference polynomial --period 0.01 --torque-limit 300 --json";
  const json lqr = run_json("simulate --gamma 1e-7 --reference polynomial --feedforward --json");
  const json mpc = run_json(common + " --controller mpc --horizon 0.1");
  for (const auto& item : lqr.items()) CHECK_MESSAGE(mpc.contains(item.key()), "missing key " << item.key());
  REQUIRE(mpc.contains("mpc"));
  cli_test::has_keys(mpc["mpc"], {"solves", "iterations_mean", "iterations_max", "unconverged", "max_stationarity",
                                  "max_complementarity", "max_abs_command_nm", "solve_time_s", "control_steps"});
  CHECK(mpc["mpc"]["solves"] == 90);
  CHECK(mpc["mpc"]["unconverged"] == 0);
  CHECK(mpc["inputs"]["controller"] == "mpc");
  CHECK(mpc["inputs"]["mpc_horizon_s"].get<double>() == doctest::Approx(0.1));
  CHECK(mpc["cpu_per_control_step_s"].get<double>() > 0);
  double lqr_peak = 0, mpc_peak = 0;
  for (const auto& item : lqr["peak_torque_nm"].items()) lqr_peak = std::max(lqr_peak, item.value().get<double>());
  for (const auto& item : mpc["peak_torque_nm"].items()) mpc_peak = std::max(mpc_peak, item.value().get<double>());
  CHECK(lqr_peak > 300);
  CHECK(mpc_peak <= 300 * (1 + 1e-12));
  // Re-solving every second period: half the solves.
  const json every_other = run_json(common + " --controller mpc --horizon 0.1 --resolve-period 0.02");
  CHECK(every_other["mpc"]["solves"] == 45);
  // The text report names the controller and the MPC's figures.
  const auto text =
      run("simulate --gamma 1e-7 --reference polynomial --period 0.01 --torque-limit 300 --controller mpc "
          "--horizon 0.1");
  REQUIRE(text.status == 0);
  CHECK(text.out.find("controller: mpc (right_ssp)") != std::string::npos);
  CHECK(text.out.find("MPC: 90 solves") != std::string::npos);
}

TEST_CASE("tvlqr: a disagreement between the KKT system and the recursion is flagged, not hidden") {
  const auto r = run_all("tvlqr --gamma 1e-20 --terminal zero --json");
  REQUIRE(r.status == 0);
  const std::string json_text = r.out.substr(r.out.find('{'));
  CHECK(json_text.find("\"agree\": false") != std::string::npos);
  CHECK(r.out.find("warning: the KKT system and the recursion differ") != std::string::npos);
}

TEST_CASE("walk --controller tvlqr|mpc: the two phases' designs joined through the impact walk a designed gait") {
  const std::string gait = std::string(WORK_DIR) + "/designed.toml";
  std::filesystem::create_directories(WORK_DIR);
  REQUIRE(run("gait design --starts 1 --verify-steps 2 --out " + gait).status == 0);
  const std::string common = "walk --steps 6 --gamma 1e-7 --gait " + gait + " --json";
  const json lqr = run_json(common + " --feedforward");
  const json tv = run_json(common + " --feedforward --controller tvlqr --period 0.01");
  REQUIRE(lqr["status"] == "completed");
  REQUIRE(tv["status"] == "completed");
  CHECK(tv["cycle_sweeps"].get<int>() >= 2);
  CHECK(tv["designs"] == 2);
  // The periodic TV-LQR tracks every step closer than the LQR (a design every 0.1 s of each step).
  for (std::size_t k = 1; k < 6; ++k)
    CHECK(tv["steps"][k]["pi_position"].get<double>() < lqr["steps"][k]["pi_position"].get<double>());
  // The MPC under a limit below the gait's own peak torque walks it and never exceeds the limit.
  const json mpc = run_json("walk --steps 3 --gamma 1e-7 --gait " + gait +
                            " --json --controller mpc --period 0.01 --horizon 0.1 --torque-limit 12");
  REQUIRE(mpc["status"] == "completed");
  REQUIRE(mpc.contains("mpc"));
  CHECK(mpc["mpc"]["solves"].get<int>() >= 3 * 70);
  CHECK(mpc["mpc"]["max_abs_command_nm"].get<double>() <= 12 * (1 + 1e-12));
  for (const auto& step : mpc["steps"])
    for (const auto& item : step["peak_torque_nm"].items()) CHECK(item.value().get<double>() <= 12 * (1 + 1e-12));
  // A joint passive from the first step is not the TV-LQR's (a fault walk's --fault is:
  // tests/cli/test_faults_cli.cpp).
  const auto refused = run_all("walk --steps 2 --controller tvlqr --variant right_ssp_locked_left_knee");
  CHECK(refused.status == 2);
}
