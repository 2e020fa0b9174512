// bipedlqr dare --input FILE.json|-: the discrete-time Riccati solver on any system, as MATLAB's
// dare/dlqr are used. The input is that of `care` (cli/care_input.h). Input errors (options, file,
// JSON) exit 2 naming what and where; a refusal of the solver exits 3 with its reason; an inaccurate
// solution (nres above --nres-tolerance) is printed with status "inaccurate", exit 0 and a warning
// on stderr.
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "cli/care_input.h"
#include "cli/cli_common.h"
#include "runtime/common/error.h"
#include "runtime/riccati/dare.h"

namespace bipedlqr::cli {
namespace {

struct DareArgs {
  std::string input;
  bool no_refine = false;
  bool no_balance = false;
  bool json_out = false;
  double circle_tolerance = DareOptions().unit_circle_tolerance;
  double nres_tolerance = DareOptions().nres_tolerance;
};

std::vector<std::string> labels(const char* stem, Eigen::Index count) {
  std::vector<std::string> names;
  for (Eigen::Index i = 0; i < count; ++i) names.push_back(stem + std::to_string(i + 1));
  return names;
}

// Why a refusal happened is the library's; what to try next is the command's.
std::string hint(DareStatus status) {
  return status == DareStatus::unit_circle_eigenvalues
             ? " (a smaller --circle-tolerance accepts eigenvalues closer to the unit circle)"
             : "";
}

int run_dare(const DareArgs& a) {
  DareOptions o;
  o.refine = !a.no_refine;
  o.balance = !a.no_balance;
  o.unit_circle_tolerance = a.circle_tolerance;
  o.nres_tolerance = a.nres_tolerance;

  const bool from_stdin = a.input == "-";
  const std::string where = "--input " + (from_stdin ? std::string("- (standard input)") : a.input);
  const std::string text = read_input(a.input, "--input");  // "-": standard input
  const CareInput in = parse_care_input(text, where, "dare");
  const Eigen::MatrixXd &A = in.A, &B = in.B, &Q = in.Q, &R = in.R, &N = in.N;
  // The parser refuses empty matrices; the solver's own size message would name neither the input
  // nor the key.
  if (A.size() == 0 || B.size() == 0) {
    throw InvalidArgument(where + ": " + (A.size() == 0 ? "'A'" : "'B'") + " is empty");
  }

  DareSolver solver(A.rows(), B.cols(), o);
  try {
    if (in.has_n) {
      solver.compute(A, B, Q, R, N);
    } else {
      solver.compute(A, B, Q, R);
    }
  } catch (const InvalidArgument& e) {  // sizes, symmetry, non-finite entries
    throw InvalidArgument(where + ": " + e.what());
  }
  const DareResult& r = solver.result();
  if (r.status != DareStatus::success) throw NoSolution("dare: " + r.message + hint(r.status));
  const char* status = r.accurate ? "success" : "inaccurate";
  if (!r.accurate) {
    std::fprintf(stderr, "bipedlqr: warning: dare: nres %.3g exceeds --nres-tolerance %.3g\n", r.nres,
                 a.nres_tolerance);
  }

  if (a.json_out) {
    std::cout << json{{"status", status},
                      {"P", to_json(r.P)},
                      {"K", to_json(r.K)},
                      {"nres", r.nres},
                      {"nres_direct", r.nres_direct},
                      {"refinement_steps", r.refinement_steps},
                      {"closed_loop_eigenvalues", to_json(r.closed_loop_eigenvalues)},
                      {"rcond", r.rcond_u11},
                      {"rcond_r", r.rcond_r},
                      {"input", from_stdin ? std::string("-") : a.input},
                      {"n", A.rows()},
                      {"m", B.cols()},
                      {"cross_term", in.has_n},
                      {"refine", o.refine},
                      {"balance", o.balance},
                      {"circle_tolerance", o.unit_circle_tolerance},
                      {"nres_tolerance", o.nres_tolerance}}
                     .dump(2)
              << "\n";
    return 0;
  }
  std::printf("dare %s: %s, %d refinement step%s; n = %ld, m = %ld\n", from_stdin ? "-" : a.input.c_str(), status,
              r.refinement_steps, r.refinement_steps == 1 ? "" : "s", static_cast<long>(A.rows()),
              static_cast<long>(B.cols()));
  std::printf("nres %.3g (tolerance %.3g; direct %.3g), rcond(Z11) %.3g, rcond(R) %.3g\n", r.nres, a.nres_tolerance,
              r.nres_direct, r.rcond_u11, r.rcond_r);
  std::printf("closed-loop eigenvalues:");
  for (Eigen::Index i = 0; i < r.closed_loop_eigenvalues.size(); ++i) {
    std::printf(" %.6g%+.6gi", r.closed_loop_eigenvalues[i].real(), r.closed_loop_eigenvalues[i].imag());
  }
  std::printf("\n");
  const std::vector<std::string> states = labels("x", A.rows()), inputs = labels("u", B.cols());
  print_matrix("P", r.P, states, states, 6);
  print_matrix("K (rows: inputs, columns: states; u = -Kx)", r.K, inputs, states, 6);
  return 0;
}

}  // namespace

Command add_dare_command(CLI::App& root) {
  auto a = std::make_shared<DareArgs>();
  CLI::App* c = root.add_subcommand(
      "dare",
      "solve AᵀPA − P − (AᵀPB + N)(R + BᵀPB)⁻¹(BᵀPA + Nᵀ) + Q = 0 for the stabilizing P (JSON in; table or JSON out)");
  c->add_option("--input", a->input, "JSON object with A, B, Q, R and optional N (nested row-major lists); - for stdin")
      ->required();
  c->add_flag("--no-refine", a->no_refine, "skip the Newton (Hewer) refinement");
  c->add_flag("--no-balance", a->no_balance, "skip the state, cost and input scaling");
  c->add_flag("--json", a->json_out, "print JSON (default: a table)");
  add_number_option(c, "--circle-tolerance", a->circle_tolerance,
                    "refuse pencil eigenvalues μ with ||μ| − 1| ≤ TOL (≥ 0)", kNonNegative)
      ->capture_default_str();
  add_number_option(c, "--nres-tolerance", a->nres_tolerance,
                    "a solution with nres above this has status inaccurate (≥ 0)", kNonNegative)
      ->capture_default_str();
  return {c, [a] { return run_dare(*a); }};
}

}  // namespace bipedlqr::cli
