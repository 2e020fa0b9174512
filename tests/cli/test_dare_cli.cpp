// bipedlqr dare, run as a user runs it: the JSON it prints against the library's solve_dare on the
// same input, the table, standard input, and the exit statuses of a refusal (3) and of bad input (2).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "runtime/riccati/dare.h"
#include "tests/cli/cli_run.h"

using nlohmann::json;

namespace {

using cli_test::has_keys;
using cli_test::Run;
using cli_test::run;
using cli_test::run_all;
using cli_test::run_json;
using cli_test::run_shell;
using cli_test::write_temp;

// The double integrator sampled at h = 0.1 (zero-order hold), with a cross term.
const char* const kSampledIntegrator =
    R"({"A": [[1, 0.1], [0, 1]], "B": [[0.005], [0.1]], "Q": [[1, 0.2], [0.2, 0.5]], "R": [[0.2]]})";
const char* const kWithCrossTerm =
    R"({"A": [[1, 0.1], [0, 1]], "B": [[0.005], [0.1]], "Q": [[1, 0.2], [0.2, 0.5]], "R": [[0.2]],
        "N": [[0.1], [-0.05]]})";

Eigen::MatrixXd matrix(const json& j) {
  Eigen::MatrixXd M(j.size(), j.at(0).size());
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    for (Eigen::Index k = 0; k < M.cols(); ++k) M(i, k) = j.at(i).at(k).get<double>();
  }
  return M;
}

}  // namespace

TEST_CASE("dare --json: P and K are those of solve_dare on the same input, with and without N") {
  for (const char* text : {kSampledIntegrator, kWithCrossTerm}) {
    const json in = json::parse(text);
    const bool has_n = in.contains("N");
    CAPTURE(has_n);
    const std::string f = write_temp(has_n ? "dare-n.json" : "dare.json", text);
    const json j = run_json("dare --json --input " + f);
    has_keys(j,
             {"status", "P", "K", "nres", "nres_direct", "refinement_steps", "closed_loop_eigenvalues", "rcond",
              "rcond_r", "input", "n", "m", "cross_term", "refine", "balance", "circle_tolerance", "nres_tolerance"});
    CHECK(j["status"] == "success");
    CHECK(j["input"] == f);
    CHECK(j["n"] == 2);
    CHECK(j["m"] == 1);
    CHECK(j["cross_term"] == has_n);
    CHECK(j["refine"] == true);
    CHECK(j["nres_tolerance"].get<double>() == 1e-8);
    const Eigen::MatrixXd A = matrix(in["A"]), B = matrix(in["B"]), Q = matrix(in["Q"]), R = matrix(in["R"]);
    const bipedlqr::DareResult ref =
        has_n ? bipedlqr::solve_dare(A, B, Q, R, matrix(in["N"])) : bipedlqr::solve_dare(A, B, Q, R);
    const Eigen::MatrixXd P = matrix(j["P"]), K = matrix(j["K"]);
    CHECK((P - ref.P).norm() <= 1e-12 * ref.P.norm());
    CHECK((K - ref.K).norm() <= 1e-12 * ref.K.norm());
    CHECK(j["nres"].get<double>() <= 1e-14);
    REQUIRE(j["closed_loop_eigenvalues"].size() == 2);
    for (const json& e : j["closed_loop_eigenvalues"]) {
      CHECK(std::hypot(e[0].get<double>(), e[1].get<double>()) < 1);
    }
  }
}

TEST_CASE("dare without --json prints a summary and labelled P and K; --input - reads standard input") {
  const std::string f = write_temp("dare-table.json", kSampledIntegrator);
  const Run table = run("dare --input " + f);
  REQUIRE(table.status == 0);
  CHECK_THROWS(json::parse(table.out));
  for (const char* part : {"success", "refinement step", "nres", "rcond(Z11)", "closed-loop eigenvalues", "\nP\n",
                           "K (rows: inputs, columns: states; u = -Kx)", "x1", "x2", "u1"}) {
    CHECK_MESSAGE(table.out.find(part) != std::string::npos, "missing '" << part << "' in:\n" << table.out);
  }
  const Run piped = run_shell("cat " + f + " | " + BIPEDLQR_EXE + " dare --json --input - 2>/dev/null");
  REQUIRE(piped.status == 0);
  const json j = json::parse(piped.out);
  CHECK(j["input"] == "-");
  CHECK(json::parse(run("dare --json --input " + f).out)["P"] == j["P"]);
  const json direct = run_json("dare --json --no-refine --no-balance --input " + f);
  CHECK(direct["refinement_steps"] == 0);
  CHECK(direct["refine"] == false);
  CHECK(direct["balance"] == false);
  CHECK(matrix(direct["P"]).isApprox(matrix(j["P"]), 1e-10));
}

TEST_CASE("dare: a refusal exits 3 with the reason") {
  // x₁ = 2 is unstable and uncontrollable.
  const std::string u =
      write_temp("dare-unstab.json", R"({"A": [[2,0],[0,0.5]], "B": [[0],[1]], "Q": [[1,0],[0,1]], "R": [[1]]})");
  const Run r = run_all("dare --input " + u);
  CHECK(r.status == 3);
  CHECK_MESSAGE(r.out.find("dare: (A, B) is not stabilizable: the mode 2+0i of A") != std::string::npos, r.out);
  // The closed loop of the sampled integrator is within 0.9 of the unit circle: refused, with a hint.
  const std::string f = write_temp("dare-circle.json", kSampledIntegrator);
  const Run c = run_all("dare --circle-tolerance 0.9 --input " + f);
  CHECK(c.status == 3);
  CHECK_MESSAGE(c.out.find("within 0.9 of the unit circle") != std::string::npos, c.out);
  CHECK_MESSAGE(c.out.find("a smaller --circle-tolerance") != std::string::npos, c.out);
  const std::string s =
      write_temp("dare-r.json", R"({"A": [[1,0.1],[0,1]], "B": [[0],[1]], "Q": [[1,0],[0,1]], "R": [[0]]})");
  CHECK(run("dare --input " + s).status == 3);
  // A rotation that B = 0 cannot reach: its closed loop has modulus 1.
  const std::string rot =
      write_temp("dare-rotation.json", R"({"A": [[0,1],[-1,0]], "B": [[0],[0]], "Q": [[1,0],[0,1]], "R": [[1]]})");
  for (const char* flags : {"", "--no-refine "}) {
    const Run t = run_all(std::string("dare ") + flags + "--input " + rot);
    CHECK(t.status == 3);
    CHECK_MESSAGE(t.out.find("not stabilizable: the mode 0+1i of A (modulus 1)") != std::string::npos, t.out);
  }
  // A = 1e16 against B = Q = R = 1: beyond double, said so (it was called not stabilizable).
  const std::string big = write_temp("dare-big.json", R"({"A": [[1e16]], "B": [[1]], "Q": [[1]], "R": [[1]]})");
  const Run b = run_all("dare --input " + big);
  CHECK(b.status == 3);
  CHECK_MESSAGE(b.out.find("too badly scaled for double precision: ||A||_1 = 1e+16") != std::string::npos, b.out);
  CHECK(b.out.find("not stabilizable") == std::string::npos);
  // A = 1e15: the closed form (a² + √(a⁴ + 4))/2 to 1e-10 (it was 6% off at nres 5e-20).
  const json j = run_json("dare --json --input " +
                          write_temp("dare-1e15.json", R"({"A": [[1e15]], "B": [[1]], "Q": [[1]], "R": [[1]]})"));
  CHECK(j["status"] == "success");
  CHECK(std::abs(j["P"][0][0].get<double>() / (0.5 * (1e30 + std::sqrt(1e60 + 4))) - 1) <= 1e-10);
}

TEST_CASE("dare: bad input exits 2 naming the key, the option or the place") {
  struct Bad {
    const char* name;
    std::string content;
    const char* says;
  };
  const Bad cases[] = {
      {"dare-missing.json", R"({"A": [[1,0.1],[0,1]], "B": [[0],[1]]})", "missing key 'Q'"},
      {"dare-syntax.json", R"({"A": [[1,0.1],[0,1]], "B": )", "not JSON"},
      {"dare-sizes.json", R"({"A": [[1,0.1],[0,1]], "B": [[0],[1],[2]], "Q": [[1,0],[0,1]], "R": [[1]]})",
       "B is 3x1, expected 2x1"},
      {"dare-asym.json", R"({"A": [[1,0.1],[0,1]], "B": [[0],[1]], "Q": [[1,0.5],[0,1]], "R": [[1]]})",
       "Q is not symmetric"},
      {"dare-vector.json", R"({"A": [[1]], "B": [[1]], "Q": [[1]], "R": [1]})",
       "'R' must be a list of rows (lists of numbers): row 0 is not a list"},
      {"dare-empty.json", R"({"A": [[]], "B": [[1]], "Q": [[1]], "R": [[1]]})", "'A' is empty"},
      {"dare-ragged.json", R"({"A": [[1,0],[0]], "B": [[0],[1]], "Q": [[1,0],[0,1]], "R": [[1]]})",
       "'A' row 1 has 1 number, row 0 has 2"},
      {"dare-e.json", R"({"A": [[1]], "B": [[1]], "Q": [[1]], "R": [[1]], "E": [[1]]})",
       "'E' (a descriptor system) is not supported: dare solves the standard equation (E = I)"},
  };
  for (const Bad& b : cases) {
    CAPTURE(b.name);
    const std::string f = write_temp(b.name, b.content);
    const Run r = run_shell(std::string(BIPEDLQR_EXE) + " dare --input " + f + " 2>&1 >/dev/null");
    CHECK(r.status == 2);
    CHECK_MESSAGE(r.out.find(b.says) != std::string::npos, r.out);
    CHECK_MESSAGE(r.out.find(f) != std::string::npos, r.out);  // names the input
    CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 1);
  }
  CHECK(run("dare --input /nonexistent.json").status == 2);
  CHECK(run("dare").status == 2);  // --input is required
  const std::string f = write_temp("dare-options.json", kSampledIntegrator);
  for (const char* args :
       {"--circle-tolerance -1", "--circle-tolerance nan", "--nres-tolerance -1e-8", "--nres-tolerance ''"}) {
    CAPTURE(args);
    CHECK(run("dare --input " + f + " " + args).status == 2);
  }
}
