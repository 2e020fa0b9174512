// The bipedlqr command line, run as a user runs it: documented JSON keys, exit statuses, files.
#include <sys/wait.h>
#include <unistd.h>

#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/preset/thesis.h"
#include "runtime/preset/thesis_study.h"
#include "tests/cli/cli_run.h"

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

using cli_test::has_keys;
using cli_test::Run;
using cli_test::run;
using cli_test::run_all;
using cli_test::run_json;
using cli_test::run_shell;
using cli_test::write_temp;

const char* const kDoubleIntegrator = R"({"A": [[0,1],[0,0]], "B": [[0],[1]], "Q": [[4,0],[0,2]], "R": [[0.5]]})";

// The A, B, Q, R of a CAREX case (tests/data/carex) as a care input file.
std::string carex_input(const std::string& name) {
  const json c = json::parse(std::ifstream(std::string(BIPEDLQR_CAREX_DIR) + "/" + name + ".json"));
  return write_temp(name + ".json", json{{"A", c["A"]}, {"B", c["B"]}, {"Q", c["Q"]}, {"R", c["R"]}}.dump());
}

}  // namespace

TEST_CASE("variants, gait and linearize print their documented JSON") {
  json v = run_json("variants --json");
  REQUIRE(v["variants"].size() == 22);
  has_keys(v["variants"][0], {"name", "phase", "kind", "num_q", "num_u", "coordinate_names", "input_names", "passive"});
  json g = run_json("gait --json");
  has_keys(g, {"model", "phase", "ssp_s", "step_s", "joint_names", "times_s", "position_rad", "velocity_backward_rad_s",
               "velocity_analytic_rad_s"});
  CHECK(g["position_rad"].size() == 10);
  CHECK(g["position_rad"][0][0].get<double>() == doctest::Approx(0.6632));
  // The step instants are the decimals they are: 6 · 0.1 prints as 0.6, not 0.6000000000000001.
  for (int k = 0; k < 10; ++k) CHECK(g["times_s"][k].dump() == json(k / 10.0).dump());
  json l = run_json("linearize --json --at 0.3");
  has_keys(l, {"A", "B", "x_star", "u_star_nm", "state_names", "input_names"});
  CHECK(l["A"].size() == 10);
  CHECK(l["B"][0].size() == 5);
  CHECK(l["state_names"][0] == "q:right_knee");
}

TEST_CASE("lqr --json: position gains near 1/sqrt(gamma), Hurwitz closed loop; --reduced gives 4x8") {
  json k = run_json("lqr --json --gamma 1e-7 --operating-torque thesis");
  has_keys(k, {"K", "P", "state_names", "input_names", "closed_loop_eigenvalues", "nres", "method", "status"});
  REQUIRE(k["K"].size() == 5);
  REQUIRE(k["K"][0].size() == 10);
  for (int i = 0; i < 5; ++i) {
    const double kii = k["K"][i][i].get<double>();
    CHECK(kii > 0.5 / std::sqrt(1e-7));
    CHECK(kii < 2.0 / std::sqrt(1e-7));
  }
  for (const auto& e : k["closed_loop_eigenvalues"]) CHECK(e[0].get<double>() < 0);
  CHECK(k["nres"].get<double>() < 1e-10);
  CHECK(k["status"] == "success");
  CHECK(k["method"] == "hamiltonian");
  json r = run_json("lqr --json --reduced --variant right_ssp_free_left_knee --operating-torque thesis");
  CHECK(r["K"].size() == 4);
  CHECK(r["K"][0].size() == 8);
}

TEST_CASE("care --json: the double integrator's closed form; an unstabilizable pair exits 3") {
  // A = [0 1; 0 0], B = [0; 1], Q = diag(q1, q2), R = r: P12 = √(q1 r), P11 = √(q1 (q2 + 2√(q1 r))), k = [√(q1/r),
  // √((q2 + 2√(q1 r))/r)].
  const double q1 = 4, q2 = 2, r = 0.5;
  std::string f = write_temp("di.json", kDoubleIntegrator);
  json c = run_json("care --json --input " + f);
  // The result, then the inputs that made it.
  has_keys(c, {"status", "method", "P", "K", "nres", "nres_floor", "nres_direct", "refinement_steps"});
  has_keys(c, {"closed_loop_eigenvalues", "rcond", "rcond_r"});
  has_keys(c, {"input", "n", "m", "cross_term", "method_requested", "refine", "allow_indefinite_q"});
  has_keys(c, {"axis_tolerance", "nres_tolerance"});
  CHECK(c["status"] == "success");
  CHECK(c["method"] == "hamiltonian");
  CHECK(c["method_requested"] == "auto");
  CHECK(c["input"] == f);
  CHECK(c["n"] == 2);
  CHECK(c["m"] == 1);
  CHECK(c["cross_term"] == false);
  CHECK(c["refine"] == true);
  CHECK(c["allow_indefinite_q"] == false);
  CHECK(c["nres_tolerance"].get<double>() == 1e-8);
  CHECK(c["nres"].get<double>() < 1e-15);
  CHECK(c["nres_floor"].get<double>() > 0);
  CHECK(c["nres_floor"].get<double>() < 1e-15);
  CHECK(c["closed_loop_eigenvalues"][0].size() == 2);
  CHECK(c["K"][0][0].get<double>() == doctest::Approx(std::sqrt(q1 / r)).epsilon(1e-12));
  CHECK(c["K"][0][1].get<double>() == doctest::Approx(std::sqrt((q2 + 2 * std::sqrt(q1 * r)) / r)).epsilon(1e-12));
  CHECK(c["P"][0][1].get<double>() == doctest::Approx(std::sqrt(q1 * r)).epsilon(1e-12));
  std::string u = write_temp("unstab.json", R"({"A": [[1,0],[0,-1]], "B": [[0],[1]], "Q": [[1,0],[0,1]], "R": [[1]]})");
  CHECK(run("care --input " + u).status == 3);
  std::string bad = write_temp("bad.json", R"({"A": [[0,1],[0,0]], "B": [[0],[1]]})");
  CHECK(run("care --input " + bad).status == 2);
  CHECK(run("care --input /nonexistent.json").status == 2);
}

TEST_CASE("care without --json prints a summary and labelled P and K; --input - reads standard input") {
  const std::string f = write_temp("di_table.json", kDoubleIntegrator);
  const Run table = run("care --input " + f);
  REQUIRE(table.status == 0);
  CHECK_THROWS(json::parse(table.out));
  for (const char* part :
       {"success", "method hamiltonian", "nres", "rounding floor", "rcond", "closed-loop eigenvalues", "\nP\n",
        "K (rows: inputs, columns: states)", "x1", "x2", "u1", "2.82843"}) {
    CHECK_MESSAGE(table.out.find(part) != std::string::npos, "missing '" << part << "' in:\n" << table.out);
  }
  const Run piped = run_shell("cat " + f + " | " + BIPEDLQR_EXE + " care --json --input - 2>/dev/null");
  REQUIRE(piped.status == 0);
  const json j = json::parse(piped.out);
  CHECK(j["input"] == "-");
  CHECK(j["K"][0][0].get<double>() == doctest::Approx(std::sqrt(8.0)).epsilon(1e-12));
  CHECK(json::parse(run("care --json --input " + f).out)["P"] == j["P"]);
}

TEST_CASE("care: bad input exits 2 with one line naming the key, the option or the place") {
  const std::string base = R"("A": [[0,1],[0,0]], "B": [[0],[1]], "Q": [[4,0],[0,2]], "R": [[0.5]])";
  struct Bad {
    const char* name;
    std::string content;
    const char* says;
  };
  const Bad cases[] = {
      {"unknown.json", "{" + base + R"(, "S": [[1]]})", "unknown key 'S' (accepted: A, B, Q, R, N)"},
      {"descriptor.json", "{" + base + R"(, "E": [[1,0],[0,1]]})", "'E' (a descriptor system"},
      {"duplicate.json", "{" + base + R"(, "Q": [[1,0],[0,1]]})", "duplicate key 'Q'"},
      {"overflow.json", R"({"A": [[0,1],[0,0]], "B": [[0],[1e400]], "Q": [[4,0],[0,2]], "R": [[0.5]]})",
       "'B': number overflow parsing '1e400'"},
      {"syntax.json", "{" + base, "not JSON: parse error at line 1"},
      {"array.json", "[1, 2]", "expected a JSON object"},
      {"sizes.json", R"({"A": [[0,1],[0,0]], "B": [[0],[1],[2]], "Q": [[4,0],[0,2]], "R": [[0.5]]})",
       "B is 3x1, expected 2x1"},
  };
  for (const Bad& b : cases) {
    CAPTURE(b.name);
    const std::string f = write_temp(b.name, b.content);
    const Run r = run_shell(std::string(BIPEDLQR_EXE) + " care --input " + f + " 2>&1 >/dev/null");
    CHECK(r.status == 2);
    CHECK_MESSAGE(r.out.find(b.says) != std::string::npos, r.out);
    CHECK_MESSAGE(r.out.find(f) != std::string::npos, r.out);  // names the input
    CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 1);
  }
  const std::string f = write_temp("di_options.json", kDoubleIntegrator);
  for (const char* args : {"--axis-tolerance -1", "--axis-tolerance nan", "--nres-tolerance -1e-8",
                           "--nres-tolerance inf", "--method qz"}) {
    CAPTURE(args);
    const Run r = run_shell(std::string(BIPEDLQR_EXE) + " care --input " + f + " " + args + " 2>&1 >/dev/null");
    CHECK(r.status == 2);
  }
}

TEST_CASE("care --allow-indefinite-q: CAREX 1.3 (indefinite Q) is refused without it and solved with it") {
  const std::string f = carex_input("carex-1-3");
  const Run refused = run_shell(std::string(BIPEDLQR_EXE) + " care --json --input " + f + " 2>&1");
  CHECK(refused.status == 3);
  CHECK(refused.out.find("Q is not positive semidefinite") != std::string::npos);
  CHECK(refused.out.find("--allow-indefinite-q") != std::string::npos);
  const json j = run_json("care --json --allow-indefinite-q --input " + f);
  CHECK(j["status"] == "success");
  CHECK(j["allow_indefinite_q"] == true);
  CHECK(j["nres"].get<double>() <= 1e-12);  // SB02OD: 1.1e-15
}

TEST_CASE("care --axis-tolerance: CAREX 2.8 with eps = 1e-8 is solved only with a smaller tolerance") {
  // The closed loop's weakly damped pair sits at -eps^2/2 ± i = -5e-17 ± i: within the default 100 eps·‖H‖_F of the
  // axis. The pencil's deflating subspace yields a stabilizing P once the tolerance admits it (SB02OD, also a pencil
  // method: nres 2.1e-15); the Hamiltonian's rounding puts that pair at +2.7e-17 ± i and refuses at any tolerance.
  const std::string f = carex_input("carex-2-8-eps1e-08");
  const Run refused = run_shell(std::string(BIPEDLQR_EXE) + " care --json --method pencil --input " + f + " 2>&1");
  CHECK(refused.status == 3);
  CHECK(refused.out.find("of the imaginary axis") != std::string::npos);
  CHECK(refused.out.find("--axis-tolerance") != std::string::npos);
  const json j = run_json("care --json --method pencil --axis-tolerance 1e-17 --input " + f);
  CHECK(j["status"] == "success");
  CHECK(j["axis_tolerance"].get<double>() == 1e-17);
  CHECK(j["nres"].get<double>() <= 1e-14);
  for (const auto& e : j["closed_loop_eigenvalues"]) CHECK(e[0].get<double>() < 0);
  CHECK(run("care --json --method hamiltonian --axis-tolerance 1e-17 --input " + f).status == 3);
  // auto: the Hamiltonian refuses, the pencil it falls back on solves.
  const json a = run_json("care --json --axis-tolerance 1e-17 --input " + f);
  CHECK(a["status"] == "success");
  CHECK(a["method"] == "pencil");
  CHECK(a["nres"].get<double>() <= 1e-14);
}

TEST_CASE("care: CAREX 4.4 is returned as inaccurate, with its rounding floor and a warning") {
  const std::string f = carex_input("carex-4-4");
  const Run r = run_shell(std::string(BIPEDLQR_EXE) + " care --json --input " + f + " 2>" + f + ".err");
  REQUIRE(r.status == 0);
  const json j = json::parse(r.out);
  CHECK(j["status"] == "inaccurate");
  const double nres = j["nres"].get<double>(), floor = j["nres_floor"].get<double>();
  CAPTURE(nres);
  CAPTURE(floor);
  CHECK(nres > 1e-8);
  CHECK(floor > 1e-6);       // rounding P to double alone costs ~1.6e-5 ...
  CHECK(nres <= 2 * floor);  // ... and that is what the solution reached
  std::ifstream err(f + ".err");
  const std::string warning((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  CHECK(warning.find("warning: care: nres") != std::string::npos);
  CHECK(warning.find("rounding floor") != std::string::npos);
  // A looser tolerance makes the same solution a success.
  CHECK(json::parse(run("care --json --nres-tolerance 1e-4 --input " + f).out)["status"] == "success");
}

TEST_CASE("care: data too badly scaled for double precision exit 3 naming the scales, never NaN or a crash") {
  // Each a double integrator (or a variant) with one quantity at an extreme of double's range.
  const std::pair<const char*, const char*> cases[] = {
      {"r1e-300", R"({"A": [[0,1],[0,0]], "B": [[0],[1]], "Q": [[1,0],[0,1]], "R": [[1e-300]]})"},
      {"r1e-300b", R"({"A": [[1,2],[3,-4]], "B": [[1],[1]], "Q": [[1,0],[0,1]], "R": [[1e-300]]})"},
      {"r1e-200", R"({"A": [[0,1],[0,0]], "B": [[0],[1]], "Q": [[1,0],[0,1]], "R": [[1e-200]]})"},
      {"r1e200", R"({"A": [[0,1],[0,0]], "B": [[0],[1]], "Q": [[1,0],[0,1]], "R": [[1e200]]})"},
      {"q1e300", R"({"A": [[0,1],[0,0]], "B": [[0],[1]], "Q": [[1e300,0],[0,1e300]], "R": [[1]]})"},
      {"a1e300", R"({"A": [[1e300,1e300],[0,1e300]], "B": [[0],[1]], "Q": [[1,0],[0,1]], "R": [[1]]})"},
  };
  for (const auto& c : cases) {
    const std::string name = c.first, text = c.second;  // CAPTURE cannot name a structured binding
    for (const char* method : {"auto", "hamiltonian", "pencil"}) {
      const std::string f = write_temp("care-scaled-" + name + ".json", text);
      const Run r = run_all(std::string("care --json --method ") + method + " --input " + f);
      CAPTURE(name);
      CAPTURE(method);
      CAPTURE(r.out);
      CHECK(r.status == 3);
      CHECK(r.out.find("too badly scaled for double precision") != std::string::npos);
      CHECK(r.out.find("nan") == std::string::npos);
      CHECK(r.out.find("inf") == std::string::npos);
    }
  }
  // An R that is singular to working precision (not merely small) is named as such.
  const std::string f =
      write_temp("care-r-singular.json",
                 R"({"A": [[0,1],[0,0]], "B": [[0,1],[1,0]], "Q": [[1,0],[0,1]], "R": [[1,0],[0,1e-300]]})");
  const Run r = run_all("care --input " + f);
  CHECK(r.status == 3);
  CHECK(r.out.find("R is singular to working precision (rcond = 1e-300)") != std::string::npos);
}

TEST_CASE("simulate --json has the documented keys; a failed run is a result, not an error") {
  json s = run_json("simulate --json --gamma 1e-7");
  has_keys(s, {"status", "failed_at_s", "pi_position", "pi_velocity", "pi_position_actuated", "pi_velocity_actuated",
               "peak_position_error_deg", "end_position_error_deg", "peak_velocity_error_deg_s",
               "end_velocity_error_deg_s", "peak_torque_nm", "wall_time_s"});
  CHECK(s["status"] == "completed");
  CHECK(s["peak_position_error_deg"].contains("right_knee"));
  json f = run_json("simulate --json --gamma 1e-5 --ssp 1.8 --operating-torque thesis");
  CHECK(f["status"] == "failed");
  CHECK(f["failed_at_s"].get<double>() > 0);
  json sw = run_json("sweep --json --gammas 1e-6,1e-7");
  CHECK(sw["rows"].size() == 2);
}

TEST_CASE("bad arguments exit with status 2") {
  for (const char* args : {"",
                           "frobnicate",
                           "lqr --bogus",
                           "lqr --variant right_ssp_free_nose",
                           "lqr --gamma 0",
                           "lqr --gamma -1",
                           "simulate --fault free:nose@0",
                           "simulate --schedule 0,x",
                           "lqr --q-diag 1,2",
                           "sweep --gammas 1e-7,,",
                           "gait --phase middle",
                           "lqr --model nope",
                           "simulate --schedule 0.6,0.3",
                           "lqr --reduced",
                           "simulate --integrator rodas --dt 1e-4",
                           "simulate --on-failure maybe",
                           "simulate --ssp nan",
                           "simulate --fault free:left_knee@0.3,0.5",
                           "lqr --at 1e308",
                           "simulate --operating-torque Thesis"}) {
    CAPTURE(args);
    CHECK(run(args).status == 2);
  }
}

TEST_CASE("every numeric option of every command refuses '' and nan at once, naming the option") {
  // Regression: '' read as 0 (CLI11's typed options) or as "no limit" (--torque-limit), and
  // --min-damping nan was accepted and ignored. Every numeric option is NUMBER, INTEGER or LIST in
  // --help (cli_common.h's add_number_option / add_list_option, which check it); CLI11's own INT,
  // UINT and FLOAT would skip the check.
  const std::regex option_type(R"(\s(--[a-z][a-z-]*) (NUMBER|INTEGER|LIST|INT|UINT|FLOAT|TEXT)\b)");
  int checked = 0;
  for (const std::string command : {"gait", "linearize", "lqr", "care", "dare", "simulate", "sweep", "tune",
                                    "reproduce", "variants", "summary", "walk", "faults", "tvlqr"}) {
    const Run help = run(command + " --help");
    REQUIRE(help.status == 0);
    for (auto m = std::sregex_iterator(help.out.begin(), help.out.end(), option_type); m != std::sregex_iterator();
         ++m) {
      const std::string option = (*m)[1], type = (*m)[2];
      CAPTURE(command);
      CAPTURE(option);
      CHECK_MESSAGE((type != "INT" && type != "UINT" && type != "FLOAT"), "an unchecked numeric option");
      // An empty value is refused for every option that takes one.
      const std::string required = command == "sweep" && option != "--gammas" ? " --gammas 1e-7" : "";
      const Run empty = run_all(command + required + " " + option + " ''");
      CHECK(empty.status == 2);
      CHECK(empty.out.find(option + ": ") != std::string::npos);
      if (type == "TEXT") continue;
      for (const char* bad : {"nan", "inf", "1x", "0x"}) {
        const Run r = run_all(command + required + " " + option + " " + bad);
        CAPTURE(bad);
        CHECK(r.status == 2);
        CHECK(r.out.find("bipedlqr: " + option + ": ") == 0);
        CHECK(r.out.find('\n') == r.out.size() - 1);  // one line
      }
      ++checked;
    }
  }
  CHECK(checked >= 30);  // gait 2, linearize 3, lqr 6, simulate 8, sweep 8, tune 11
}

TEST_CASE("nonsense values are refused with one line naming the option and the value") {
  struct Case {
    const char* args;
    const char* message;
  };
  for (const Case& c : std::vector<Case>{
           {"simulate --step 1e-9", "--step: Δ = 1e-9 s is below 0.0001 s"},
           {"gait --step 1e-7", "--step: Δ = 1e-7 s is below 0.0001 s"},
           {"simulate --ssp 10 --step 1e-4", "--step: t_f/Δ = 10 s / 0.0001 s = 100000 steps, more than the 10000"},
           {"simulate --ssp 1e-100 --step 1e-100", "--ssp: t_f = 1e-100 s lies outside [0.01, 10] s"},
           {"simulate --ssp 1e-300", "--ssp: t_f = 1e-300 s lies outside [0.01, 10] s"},
           {"gait --ssp 11", "--ssp: t_f = 11 s lies outside"},
           {"linearize --step 0.2", "--step: step = 0.2 s does not divide duration t_f = 0.9 s"},
           {"lqr --q-diag -1,1,1,1,1,1,1,1,1,1", "--q-diag: entry 1 (q:right_knee) is -1, but Q's diagonal must be"},
           {"lqr --q-diag 1,2", "--q-diag: 2 values, but the design needs 10 (q:right_knee,"},
           {"lqr --r-diag 1,1,1,1,0", "--r-diag: entry 5 (left_knee) is 0, but R's diagonal must be positive"},
           {"lqr --at 1e308", "--at: 1e308 s lies outside the SSP [0, 0.9] s"},
           {"simulate --fault free:left_knee@0.3,0.5", "--fault (time): '0.3,0.5' is not a finite number"},
           {"simulate --fault free:left_knee@5", "--fault (time): 5 s lies outside the SSP [0, 0.9] s"},
           {"simulate --schedule 0,5", "--schedule: 5 s lies outside the SSP"},
           {"simulate --schedule 0.3", "--schedule: the first time must be 0"},
           {"simulate --torque-limit nan", "--torque-limit: 'nan' is not a finite number"},
           {"simulate --torque-limit ''", "--torque-limit: '' is not a finite number"},
           {"simulate --torque-limit 0", "--torque-limit: must be positive (got 0)"},
           {"simulate --integrator rk4 --dt 1e-7", "--dt: 1e-7 s needs about 9e+06 rk4 steps over t_f = 0.9 s, more"},
           {"sweep --gammas 1e-7,nan", "--gammas: 'nan' is not a finite number in the list '1e-7,nan'"},
           {"tune --min-damping nan", "--min-damping: 'nan' is not a finite number"},
           {"tune --min-damping 2", "--min-damping: must be at most 1 (got 2)"},
           {"tune --seed -1", "--seed: must be at least 0 (got -1)"},
           {"tune --max-evals 1.5", "--max-evals: must be an integer"},
           {"tune --torque-limit ''", "--torque-limit: the value is empty"},
           {"tune --torque-limit nan", "--torque-limit: 'nan' is not a finite number"},
           {"tune --torque-limit right_knee=", "--torque-limit right_knee: '' is not a finite number"},
           {"tune --torque-limit nose=5", "--torque-limit: 'nose' is not an actuated joint"},
           {"tune --bounds gamma=-1e308:1e308", "--bounds gamma=-1e308:1e308: tune: parameter gamma: bounds"},
           {"tune --bounds gamma=nan:0", "--bounds gamma=nan:0: 'nan' is not a finite number"},
           {"tune --start gamma=", "--start gamma=: '' is not a finite number"},
           {"tune --scenario saturation=", "--scenario 1 ('saturation='): the key 'saturation' has no value"},
           {"tune --scenario ssp=nan", "--scenario 1 ('ssp=nan'): --ssp: 'nan' is not a finite number"},
           {"tune --scenario dt=1e-3", "--scenario 1 ('dt=1e-3'): --dt: the fixed step applies to --integrator rk4"},
           {"tune --scenario weight=0", "--scenario 1 ('weight=0'): weight: must be positive (got 0)"},
           {"simulate --fault ''", "--fault: the value is empty"},
           {"simulate --ground bouncy", "--ground: 'bouncy' is not one of rigid, compliant"},
           {"simulate --ground compliant --ground-stiffness 0", "--ground-stiffness: must be positive (got 0)"},
           {"simulate --ground compliant --ground-damping -1", "--ground-damping: must be positive (got -1)"},
           {"sweep --gammas 1e-7 --ground compliant --ground-friction 0", "--ground-friction: must be positive"},
           {"simulate --ground-stiffness 1e6", "--ground-stiffness: applies to --ground compliant (the ground is"},
           {"lqr --gamma 1e308", "--gamma: must be at most 1e+20 (got 1e308)"},
           {"simulate --gamma 1e-30", "--gamma: must be at least 1e-20 (got 1e-30)"},
           {"sweep --gammas 1e-7,1e-300", "--gammas: must be at least 1e-20 (got 1e-300) in the list"},
           {"lqr --gamma 1e-320", "--gamma: '1e-320' is too small for a double"},
           {"lqr --gamma 1e999", "--gamma: '1e999' is beyond double's range"},
           {"lqr --r-diag 1,1,1,1,1e30", "--r-diag: entry 5 (left_knee) is 1e+30, but R's diagonal must lie within"},
           {"lqr --q-diag 1e-30,1,1,1,1,1,1,1,1,1",
            "--q-diag: entry 1 (q:right_knee) is 1e-30, but Q's diagonal must"}}) {
    CAPTURE(c.args);
    const Run r = run_all(c.args);
    CHECK(r.status == 2);
    CHECK_MESSAGE(r.out.find(c.message) != std::string::npos, r.out);
    CHECK(r.out.rfind("bipedlqr: ", 0) == 0);
    CHECK(r.out.find('\n') == r.out.size() - 1);
  }
  // A number the check accepts is read as parse_number reads it: 1e1 evaluations are 10.
  CHECK(run_json("tune --tune gamma --max-evals 1e1 --quiet --json")["inputs"]["max_evals"] == 10);
}

TEST_CASE("reproduce --quick writes every file it promises; SVGs parse") {
  const fs::path out = fs::path(WORK_DIR) / "reproduce";
  fs::remove_all(out);
  Run r = run("reproduce --quick --out " + out.string());
  REQUIRE(r.status == 0);
  CHECK(r.out.find("# bipedlqr reproduce") != std::string::npos);
  for (const char* f :
       {"report.md", "reproduce.json", "errors_full_gamma1e-07.svg", "errors_full_gamma1e-07.csv",
        "errors_free_left_knee_gamma1e-07.svg", "stick_full_gamma1e-07_sequence.svg",
        "stick_full_gamma1e-07_final_pose.svg", "pose_gamma1e-07_final_pose.svg", "walk_gait_thesis_strip.svg",
        "walk_gait_designed_strip.svg", "faults_none.svg", "faults_mjls-brakes.svg"})
    CHECK_MESSAGE(fs::exists(out / f), "missing " << f);
  json j = json::parse(std::ifstream(out / "reproduce.json"));
  has_keys(j, {"model", "quick", "gait", "gains", "gamma_sweep_full", "second_controller", "under_actuated",
               "locked_left_knee", "physical", "single_joint_faults", "left_sweep", "walking", "designed_gait",
               "fault_tolerance", "controllers", "wall_time_s"});
  // Section 13: the controllers under one torque limit; the MPC never exceeds it, the unlimited
  // LQR does, and the TV-LQR with feed-forward tracks closer than the t = 0 LQR.
  const json& cs = j["controllers"];
  REQUIRE(cs["runs"].size() == 7);
  CHECK(cs["runs"][6]["label"] == "MPC");
  CHECK(cs["runs"][6]["time_above_limit_s"].get<double>() == 0);
  CHECK(cs["runs"][0]["time_above_limit_s"].get<double>() > 0);
  CHECK(cs["runs"][6]["cpu_per_control_step_s"].get<double>() > 0);
  CHECK(cs["runs"][2]["pi_position"].get<double>() < cs["runs"][0]["pi_position"].get<double>());
  // The same controllers walked, in the same order, on the designed gait under its own limit and
  // on the thesis' gait: a row for every controller whatever its walk did, a failure named.
  CHECK(r.out.find("On the designed gait, |u| ≤ 12 N·m:") != std::string::npos);
  REQUIRE(cs["walks"].size() == 2);
  CHECK(cs["walks"][0]["gait"] == "designed gait");
  CHECK(cs["walks"][1]["gait"] == "thesis gait");
  CHECK(cs["walks"][0]["torque_limit_nm"].get<double>() == bipedlqr::thesis::kWalkTorqueLimit);
  CHECK(cs["walks"][1]["torque_limit_nm"].get<double>() == cs["torque_limit_nm"].get<double>());
  for (const json& w : cs["walks"]) {
    CAPTURE(w["gait"]);
    CHECK(w["steps_requested"] == bipedlqr::thesis::kQuickControllerWalkSteps);
    REQUIRE(w["runs"].size() == cs["runs"].size());
    for (std::size_t i = 0; i < w["runs"].size(); ++i) {
      const json& row = w["runs"][i];
      CHECK(row["label"] == cs["runs"][i]["label"]);
      has_keys(row, {"status", "steps_completed", "failure", "pi_position_mean", "pi_position_total",
                     "peak_abs_torque_nm", "time_above_limit_s", "time_at_limit_s", "cpu_per_control_step_s", "walk"});
      CHECK(row["steps_completed"].get<int>() <= w["steps_requested"].get<int>());
      CHECK((row["status"] == "completed") == row["failure"].is_null());
    }
    // The MPC holds the limit through every step; the saturated LQR clips at it.
    const double limit = w["torque_limit_nm"].get<double>();
    const json& mpc = w["runs"][6];
    CHECK(mpc["label"] == "MPC");
    CHECK(mpc["peak_abs_torque_nm"].get<double>() <= limit * (1 + 1e-9));
    CHECK(mpc["walk"]["mpc"]["max_abs_command_nm"].get<double>() <= limit * (1 + 1e-9));
    CHECK(mpc["time_above_limit_s"].get<double>() == 0);
    CHECK(mpc["cpu_per_control_step_s"].get<double>() > 0);
    CHECK(w["runs"][4]["peak_abs_torque_nm"].get<double>() <= limit * (1 + 1e-9));
    CHECK(w["runs"][0]["cpu_per_control_step_s"].is_null());
  }
  // On the designed gait the limit binds (the unsaturated t = 0 LQR exceeds it), the MPC walks under
  // it, and the periodic TV-LQR tracks closer than the t = 0 LQR.
  const json& dw = cs["walks"][0]["runs"];
  CHECK(dw[0]["peak_abs_torque_nm"].get<double>() > bipedlqr::thesis::kWalkTorqueLimit);
  CHECK(dw[0]["time_above_limit_s"].get<double>() > 0);
  CHECK(dw[6]["status"] == "completed");
  CHECK(dw[2]["status"] == "completed");
  CHECK(dw[2]["pi_position_mean"].get<double>() < dw[0]["pi_position_mean"].get<double>());
  // Section 12: the fault study's strategies, as `faults --json` has them.
  const json& ft = j["fault_tolerance"]["thesis_gait"];
  REQUIRE(ft["strategies"].size() == 5);
  CHECK(ft["strategies"][4]["name"] == "mjls+brakes");
  CHECK(ft["scenarios"] == 10);
  // Section 11: the designed gait beside the thesis', measured the same way; it costs less and walks on.
  const json& dg = j["designed_gait"];
  REQUIRE(dg["feasible"] == true);
  REQUIRE(dg["gaits"].size() == 2);
  CHECK(dg["gaits"][0]["label"] == "thesis gait");
  CHECK(dg["gaits"][1]["cost"].get<double>() < dg["gaits"][0]["cost"].get<double>());
  CHECK(dg["gaits"][0]["min_swing_height_m"].get<double>() < 0);
  CHECK(dg["gaits"][1]["min_swing_height_m"].get<double>() > 0);
  CHECK(dg["gaits"][1]["walk"]["status"] == "completed");
  // The gait is `gait --json`'s document; each run is `simulate --json`'s with its inputs.
  CHECK(j["gait"] == run_json("gait --json"));
  const json& run0 = j["gamma_sweep_full"][0];
  has_keys(run0, {"status", "failure_kind", "inputs", "continued"});
  CHECK(run0["inputs"]["operating_torque"] == "thesis");
  CHECK(run0["inputs"]["gamma"].get<double>() == 1e-6);
  int svgs = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    if (e.path().extension() != ".svg") continue;
    ++svgs;
    std::string cmd =
        std::string(RSVG_CONVERT) + " " + e.path().string() + " -o " + (out / "check.png").string() + " 2>/dev/null";
    CHECK_MESSAGE(std::system(cmd.c_str()) == 0, e.path() << " does not render");
  }
  CHECK(svgs >= 8);
}

TEST_CASE("tune: documented JSON, the three output files, bad arguments exit 2") {
  json t = run_json("tune --tune gamma --max-evals 10 --quiet --json");
  has_keys(t, {"objective_start", "objective_best", "evaluations", "result", "weights", "K", "scenarios", "algorithm"});
  has_keys(t["weights"], {"gamma", "q_diag", "r_diag"});
  has_keys(t["scenarios"][0], {"pi_position", "pi_velocity", "peak_torque_nm", "status"});
  CHECK(t["algorithm"] == "LN_BOBYQA");
  CHECK(t["objective_best"].get<double>() <= t["objective_start"].get<double>());

  const fs::path out = fs::path(WORK_DIR) / "tune_out";
  fs::remove_all(out);
  json c = run_json("tune --tune gamma --max-evals 10 --torque-limit 300 --quiet --json --out " + out.string());
  CHECK(c["algorithm"] == "LN_COBYLA");  // auto under a constraint
  has_keys(c["constraints"], {"torque:right_ankle"});
  for (const char* f : {"tune.json", "history.csv", "convergence.svg"}) CHECK_MESSAGE(fs::exists(out / f), f);
  std::ifstream h(out / "history.csv");
  std::string header;
  std::getline(h, header);
  CHECK(header.rfind("start,evaluation,log10_gamma,objective,torque:left_hip,", 0) == 0);

  // The link table's limits are the default constraints (five-link-walker.toml gives them).
  json w = run_json("tune --scenario model=five-link-walker --tune gamma --max-evals 5 --quiet --json");
  CHECK(w["algorithm"] == "LN_COBYLA");
  has_keys(w["constraints"], {"torque:right_knee", "torque:right_ankle"});

  CHECK(run("tune --algorithm LN_NOSUCH").status == 2);
  CHECK(run("tune --bounds gamma=1:0").status == 2);
  CHECK(run("tune --start gamma=5").status == 2);
  // Bounds that exclude the default start take a --start inside them; without one, the reason.
  json far = run_json("tune --tune gamma --bounds gamma=-20:-13 --start gamma=-15 --max-evals 3 --quiet --json");
  CHECK(far["inputs"]["parameters_log10"]["gamma"] == json{{"lower", -20}, {"upper", -13}, {"start", -15}});
  const auto no_start = run_all("tune --bounds gamma=-6:0");
  CHECK(no_start.status == 2);
  CHECK(no_start.out.find("its start -7 lies outside the bounds: give --start gamma=<value>") != std::string::npos);
  // DE's options belong to DE.
  const auto stray = run_all("tune --population 8 --max-evals 3");
  CHECK(stray.status == 2);
  CHECK(stray.out.find("--population: an option of --algorithm DE") != std::string::npos);
  CHECK(run("tune --scenario variant=no_such_variant").status == 2);
  CHECK(run("tune --scenario bogus=1").status == 2);
  CHECK(run("tune --torque-limit -5").status == 2);
  CHECK(run("tune --tune nothing").status == 2);
  CHECK(run("tune --starts 0").status == 2);
  const fs::path not_written = fs::path(WORK_DIR) / "tune_not_written";
  fs::remove_all(not_written);
  CHECK(run("tune --algorithm LD_LBFGS --out " + not_written.string()).status == 2);
  CHECK_FALSE(fs::exists(not_written));
}

TEST_CASE("tune: Ctrl-C stops cleanly and reports the best point so far") {
  // SIGINT after 2 s into a run that cannot end by itself within minutes: CRS2 with the tolerances
  // off stops only at its budget (a local method would stop on roundoff): a forced stop.
  // --foreground: one SIGINT, as a terminal's Ctrl-C sends (without it timeout signals the child and
  // then its process group again, and the second SIGINT ends the process by design). Exit 130, the
  // convention for an interrupted program, with the results written.
  Run r = run_shell("timeout --foreground --preserve-status -s INT 2 " + std::string(BIPEDLQR_EXE) +
                    " tune --algorithm GN_CRS2_LM --max-evals 1000000 --xtol-rel 0 --ftol-rel 0 --quiet --json "
                    "2>/dev/null");
  REQUIRE(r.status == 130);  // interrupted, after the results were written
  json j = json::parse(r.out);
  CHECK(j["result"] == "FORCED_STOP");
  CHECK(j["stopped"] == true);
  CHECK(j["objective_best"].get<double>() <= j["objective_start"].get<double>());
}

TEST_CASE("--version names the program and its version") {
  const Run r = run("--version");
  CHECK(r.status == 0);
  CHECK(r.out.rfind("bipedlqr 0.", 0) == 0);
}

TEST_CASE("every result echoes the inputs that made it, in one vocabulary") {
  json l = run_json("linearize --json --at 0.3 --variant right_ssp_free_left_knee --reduced");
  CHECK(l["model"] == "leines2010");
  CHECK(l["variant"] == "right_ssp_free_left_knee");
  CHECK(l["reduced"] == true);
  CHECK(l["at_s"].get<double>() == 0.3);
  CHECK(l["operating_torque"] == "inverse-dynamics");
  json k = run_json("lqr --json --gamma 1e-6 --method pencil");
  CHECK(k["gamma"].get<double>() == 1e-6);
  CHECK(k["method_requested"] == "pencil");
  CHECK(k["method"] == "pencil");
  CHECK(k["r_diag"][0].get<double>() == 1e-6);
  CHECK(k["q_diag"].size() == 10);
  json s = run_json("simulate --json --gamma 1e-6 --fault free:left_knee@0.3 --ssp 0.9");
  const json& in = s["inputs"];
  CHECK(in["model"] == "leines2010");
  CHECK(in["gamma"].get<double>() == 1e-6);
  CHECK(in["ssp_s"].get<double>() == 0.9);
  CHECK(in["operating_torque"] == "inverse-dynamics");
  CHECK(in["faults"][0]["kind"] == "free");
  CHECK(in["faults"][0]["joint"] == "left_knee");
  CHECK(in["faults"][0]["time_s"].get<double>() == 0.3);
  CHECK(in["integrator"]["kind"] == "rodas");
  CHECK(in["ground"] == json{{"kind", "rigid"}});
  // The compliant ground, echoed with its parameters; the free shank rests on it.
  json c = run_json("simulate --json --variant right_ssp_free_left_knee --ground compliant --ground-stiffness 2e5");
  CHECK(c["status"] == "completed");
  CHECK(c["inputs"]["ground"]["kind"] == "compliant");
  CHECK(c["inputs"]["ground"]["stiffness_n_m"].get<double>() == 2e5);
  CHECK(c["inputs"]["ground"]["damping_n_s_m"].get<double>() == 1e3);
  CHECK(c["inputs"]["ground"]["friction"].get<double>() == 0.6);
  CHECK(c["inputs"]["ground"]["slip_velocity_m_s"].get<double>() == 0.01);
}

TEST_CASE("the defaults of t_f, Δ and γ are the preset's, and --help prints them as the thesis writes them") {
  using namespace bipedlqr;
  for (const char* command : {"simulate", "sweep", "gait", "linearize", "lqr"}) {
    CAPTURE(command);
    const std::string help = run(std::string(command) + " --help").out;
    CHECK(help.find("--ssp NUMBER=0.9 ") != std::string::npos);
    CHECK(help.find("--step NUMBER=0.1 ") != std::string::npos);
    if (std::string(command) == "simulate" || std::string(command) == "lqr")
      CHECK(help.find("--gamma NUMBER=1e-7 ") != std::string::npos);
  }
  const json k = run_json("lqr --json");
  CHECK(k["gamma"].get<double>() == thesis::kGamma);
  CHECK(k["ssp_s"].get<double>() == thesis::kSspDuration);
  CHECK(k["step_s"].get<double>() == thesis::kStep);
  const json s = run_json("simulate --json")["inputs"];
  CHECK(s["model"] == thesis::kModel);
  CHECK(s["gamma"].get<double>() == thesis::kGamma);
  CHECK(s["ssp_s"].get<double>() == thesis::kSspDuration);
  CHECK(s["step_s"].get<double>() == thesis::kStep);
  const json t = run_json("tune --tune gamma --max-evals 1 --quiet --json")["inputs"];
  CHECK(t["scenarios"][0]["spec"]["ssp_s"].get<double>() == thesis::kSspDuration);
  CHECK(t["scenarios"][0]["spec"]["step_s"].get<double>() == thesis::kStep);
}

TEST_CASE("one operating-torque default: lqr prints the gain simulate uses") {
  json a = run_json("lqr --json");
  json b = run_json("lqr --json --operating-torque inverse-dynamics");
  CHECK(a["operating_torque"] == "inverse-dynamics");
  CHECK(a["K"] == b["K"]);
  CHECK(run_json("simulate --json")["inputs"]["operating_torque"] == "inverse-dynamics");
  CHECK(run_json(
            "tune --tune gamma --max-evals 3 --quiet --json")["inputs"]["scenarios"][0]["spec"]["operating_torque"] ==
        "inverse-dynamics");
}

TEST_CASE("an output path that cannot be written exits 2 before any work, and writes nothing") {
  const fs::path dir = fs::path(WORK_DIR) / "unwritable";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string file = write_temp("unwritable/a_file", "x");
  const std::string under_file = file + "/sub";
  for (const std::string& args :
       {"simulate --svg " + under_file, "simulate --csv " + under_file + "/run.csv", "simulate --csv " + dir.string(),
        "sweep --gammas 1e-7 --svg " + under_file, "tune --max-evals 3 --quiet --out " + under_file,
        "tune --max-evals 3 --quiet --history " + dir.string(), "reproduce --out " + under_file,
        "reproduce --out " + file}) {
    CAPTURE(args);
    const Run r = run_all(args);
    CHECK(r.status == 2);
    CHECK(r.out.find("reproduce: 1.") == std::string::npos);  // refused before the first section
    CHECK(r.out.find("tune: ") == std::string::npos);
  }
  size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.path().filename() != "a_file";
  CHECK(entries == 0);
}

namespace {
// Every entry under `d`, relative ("csv/gamma-1e-07.csv").
std::set<std::string> tree(const fs::path& d) {
  std::set<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(d)) names.insert(fs::relative(e.path(), d).string());
  return names;
}
}  // namespace

TEST_CASE("output directories are sets: a failed or killed run leaves the previous set and no debris") {
  const fs::path dir = fs::path(WORK_DIR) / "output_sets";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string csv = (dir / "csv").string(), svg = (dir / "svg").string();
  REQUIRE(run("sweep --gammas 1e-7 --csv " + csv + " --svg " + svg).status == 0);
  const std::set<std::string> before = tree(dir);
  CHECK(before.count("csv/gamma-1e-07.csv") == 1);
  CHECK(before.count("svg/gamma-1e-07/errors.svg") == 1);
  // Regression: the first run's files were written in place before the second run failed (γ = 1e20:
  // no stabilizing solution, exit 3), a mixture of two sweeps.
  const Run failed = run_all("sweep --gammas 1e-6,1e20 --csv " + csv + " --svg " + svg);
  CHECK(failed.status == 3);
  CHECK(tree(dir) == before);

  // Regression: killed runs left <file>.tmp.<pid>.<n> behind, and they piled up. Those of a dead
  // process are removed by the next run that writes the same output.
  const pid_t dead = ::fork();
  REQUIRE(dead >= 0);
  if (dead == 0) ::_exit(0);
  REQUIRE(::waitpid(dead, nullptr, 0) == dead);
  const std::string tag = ".tmp." + std::to_string(dead) + ".0";
  fs::create_directories(dir / ("tune" + tag));
  std::ofstream(dir / ("tune" + tag) / "tune.json") << "{";
  std::ofstream(dir / ("history.csv" + tag)) << "start,";
  std::ofstream(dir / ("run.csv" + tag)) << "t,";
  REQUIRE(run("tune --tune gamma --max-evals 3 --quiet --out " + (dir / "tune").string() + " --history " +
              (dir / "history.csv").string())
              .status == 0);
  REQUIRE(run("simulate --csv " + (dir / "run.csv").string()).status == 0);
  std::set<std::string> expected = before;
  for (const char* f : {"tune", "tune/.bipedlqr-output", "tune/tune.json", "tune/history.csv", "tune/convergence.svg",
                        "history.csv", "run.csv"})
    expected.insert(f);
  CHECK(tree(dir) == expected);

  // A directory of other files is not replaced: refused before the work, untouched.
  fs::create_directories(dir / "mine");
  std::ofstream(dir / "mine" / "notes.txt") << "keep";
  const Run mine = run_all("simulate --svg " + (dir / "mine").string());
  CHECK(mine.status == 2);
  CHECK(mine.out.find("--svg: '" + (dir / "mine").string() + "' holds files that bipedlqr did not write") !=
        std::string::npos);
  CHECK(tree(dir / "mine") == std::set<std::string>{"notes.txt"});
  // A file path naming a directory is refused, and leaves no DIR.tmp beside it.
  CHECK(run("simulate --csv " + (dir / "mine").string()).status == 2);
  fs::remove_all(dir / "mine");
  CHECK(tree(dir) == expected);
}

TEST_CASE("sweep takes simulate's options, with a CSV and the figures per run") {
  const fs::path out = fs::path(WORK_DIR) / "sweep_out";
  fs::remove_all(out);
  json sw = run_json("sweep --json --gammas 1e-6,1e-7 --fault free:left_knee@0.3 --controller reduced --csv " +
                     (out / "csv").string() + " --svg " + (out / "svg").string());
  REQUIRE(sw["rows"].size() == 2);
  CHECK(sw["rows"][1]["inputs"]["gamma"].get<double>() == 1e-7);
  CHECK(sw["rows"][1]["inputs"]["controller"] == "reduced");
  for (const char* f : {"csv/gamma-1e-06.csv", "csv/gamma-1e-07.csv", "svg/gamma-1e-07/errors.svg",
                        "svg/gamma-1e-07/stick_sequence.svg", "svg/gamma-1e-06/final_pose.svg"})
    CHECK_MESSAGE(fs::exists(out / f), "missing " << f);
}

TEST_CASE("an unstable fixed step is the integrator's failure, and --dt fixes it") {
  json blown = run_json("simulate --json --integrator rk4");
  CHECK(blown["status"] == "failed");
  CHECK(blown["failure_kind"] == "integrator");
  CHECK(blown["failure"].get<std::string>().find("needs dt below") != std::string::npos);
  json fine = run_json("simulate --json --integrator rk4 --dt 2e-5");
  CHECK(fine["status"] == "completed");
  CHECK(fine["inputs"]["integrator"]["dt_s"].get<double>() == 2e-5);
}

TEST_CASE("--on-failure continue: a run that falls is scored over the whole SSP") {
  const std::string args = "simulate --json --gamma 1e-5 --ssp 1.8 --operating-torque thesis";
  json stopped = run_json(args);
  json continued = run_json(args + " --on-failure continue");
  REQUIRE(stopped["status"] == "failed");
  CHECK(stopped["failure_kind"] == "fall");
  CHECK(continued["status"] == "failed");
  CHECK(continued["failed_at_s"] == stopped["failed_at_s"]);
  CHECK(continued["failure"] == stopped["failure"]);
  CHECK(stopped["scored_until_s"].get<double>() < 1.8);
  CHECK(continued["scored_until_s"].get<double>() == 1.8);
  CHECK(continued["pi_position"].get<double>() > stopped["pi_position"].get<double>());
  CHECK(continued["inputs"]["on_failure"] == "continue");
}

TEST_CASE("--gait FILE: Table 4 as a file gives the thesis gait's results; the file's joints must be the model's") {
  const std::string table4 = GAIT_DATA_DIR "/table4.toml";
  for (const std::string variant : {"right_ssp", "left_ssp_free_left_knee"}) {
    CAPTURE(variant);
    const std::string args = "simulate --model five-link-walker --variant " + variant + " --json";
    json preset = run_json(args), file = run_json(args + " --gait " + table4);
    preset.erase("wall_time_s"), file.erase("wall_time_s");  // the one figure that is not a result
    CHECK(file == preset);
  }
  CHECK(run_json("lqr --json --gait " + table4)["K"] == run_json("lqr --json")["K"]);
  CHECK(run_json("gait --json --phase left --gait " + table4) == run_json("gait --json --phase left"));

  std::string text;
  {
    std::ifstream in(table4);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string misspelled =
      write_temp("misspelled-gait.toml", std::regex_replace(text, std::regex("\"right_knee\""), "\"right_kne\""));
  Run r = run_all("simulate --gait " + misspelled);
  CHECK(r.status == 2);
  CHECK(r.out.find("--gait: " + misspelled +
                   ": the gait's joints do not match right_ssp's coordinates; missing: right_knee; not coordinates of "
                   "right_ssp: right_kne") != std::string::npos);
  r = run_all("linearize --gait " + write_temp("bad-gait.toml", "phase = \"right_ssp\"\n[[joint]]\nname = 3\n"));
  CHECK(r.status == 2);
  CHECK(r.out.find("bad-gait.toml:3: joint[0].name: a non-empty string") != std::string::npos);
  r = run_all("tune --scenario gait=/nonexistent/gait.toml --max-evals 1");
  CHECK(r.status == 2);
  CHECK(r.out.find("/nonexistent/gait.toml") != std::string::npos);
}

TEST_CASE("gait --write-template writes a gait file with the model's joint names that --gait reads") {
  const fs::path out = fs::path(WORK_DIR) / "template-gait.toml";
  fs::remove(out);
  Run r = run_all("gait --model five-link-walker --phase left --write-template " + out.string());
  REQUIRE_MESSAGE(r.status == 0, r.out);
  std::string text;
  {
    std::ifstream in(out);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  CHECK(text.find("phase = \"left_ssp\"") != std::string::npos);
  for (const char* joint : {"left_knee", "left_hip", "right_hip", "left_ankle", "right_knee"})
    CHECK_MESSAGE(text.find(std::string("name = \"") + joint + "\"") != std::string::npos, joint);
  // A gait that stands still at the home pose is a gait: the right SSP walks its mirror.
  const json g = run_json("gait --json --model five-link-walker --gait " + out.string());
  CHECK(g["position_rad"][0][0] == 0.0);
  r = run_all("gait --write-template /nonexistent/dir/g.toml");
  CHECK(r.status == 2);
}
