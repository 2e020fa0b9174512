// bipedlqr care --input FILE.json: the Riccati solver on any system, as MATLAB's care/lqr are used.
#include <iostream>

#include "cli/cli_common.h"
#include "runtime/common/error.h"
#include "runtime/riccati/care.h"

namespace bipedlqr::cli {

Command add_care_command(CLI::App& root) {
  auto input = std::make_shared<std::string>();
  auto method = std::make_shared<std::string>("auto");
  auto no_refine = std::make_shared<bool>(false);
  CLI::App* c = root.add_subcommand(
      "care", "solve AᵀP + PA − (PB + N)R⁻¹(BᵀP + Nᵀ) + Q = 0 for the stabilizing P (JSON in and out)");
  c->add_option("--input", *input, "JSON with A, B, Q, R and optional N (nested row-major lists)")->required();
  c->add_option("--method", *method, "auto | hamiltonian | pencil")->capture_default_str();
  c->add_flag("--no-refine", *no_refine, "skip the Newton–Kleinman refinement");
  return {c, [input, method, no_refine] {
            json j;
            try {
              j = json::parse(read_input(*input, "--input"));
            } catch (const json::parse_error& e) {
              throw InvalidArgument("--input " + *input + ": not JSON: " + e.what());
            }
            Eigen::MatrixXd A, B, Q, R, N;
            try {
              A = matrix_from_json(j, "A"), B = matrix_from_json(j, "B"), Q = matrix_from_json(j, "Q"),
              R = matrix_from_json(j, "R");
              N = j.contains("N") ? matrix_from_json(j, "N") : Eigen::MatrixXd::Zero(A.rows(), B.cols());
            } catch (const InvalidArgument& e) {
              throw InvalidArgument("--input " + *input + ": " + e.what());
            }
            CareOptions o;
            o.method = parse_care_method(*method, "--method");
            o.refine = !*no_refine;
            const CareResult r = solve_care(A, B, Q, R, N, o);
            if (r.status != CareStatus::success) throw NoSolution("care: " + r.message);
            std::cout << json{{"P", to_json(r.P)},
                              {"K", to_json(r.K)},
                              {"nres", r.nres},
                              {"closed_loop_eigenvalues", to_json(r.closed_loop_eigenvalues)},
                              {"method", to_string(r.method)},
                              {"status", to_string(r.status)},
                              {"rcond", r.rcond_u11}}
                             .dump(2)
                      << "\n";
            return 0;
          }};
}

}  // namespace bipedlqr::cli
