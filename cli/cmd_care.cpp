// bipedlqr care --input FILE.json|-: the Riccati solver on any system, as MATLAB's care/lqr are used.
// Input errors (options, file, JSON) exit 2 naming what and where; a refusal of the solver exits 3
// with its reason; an inaccurate solution (nres above --nres-tolerance) is printed with status
// "inaccurate", exit 0 and a warning on stderr.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "cli/care_input.h"
#include "cli/cli_common.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/riccati/care.h"

namespace bipedlqr::cli {
namespace {

struct CareArgs {
  std::string input;
  std::string method = "auto";
  bool no_refine = false;
  bool json_out = false;
  bool allow_indefinite_q = false;
  double axis_tolerance = CareOptions().imaginary_axis_tolerance;
  double nres_tolerance = CareOptions().nres_tolerance;
};

std::vector<std::string> labels(const char* stem, Eigen::Index count) {
  std::vector<std::string> names;
  for (Eigen::Index i = 0; i < count; ++i) names.push_back(stem + std::to_string(i + 1));
  return names;
}

// Why a refusal happened is the library's; what to try next is the command's.
std::string hint(CareStatus status) {
  switch (status) {
    case CareStatus::q_not_positive_semidefinite:
      return " (--allow-indefinite-q solves it anyway)";
    case CareStatus::imaginary_axis_eigenvalues:
      return " (a smaller --axis-tolerance accepts eigenvalues closer to the axis)";
    default:
      return "";
  }
}

int run_care(const CareArgs& a) {
  CareOptions o;
  o.method = parse_care_method(a.method, "--method");
  o.refine = !a.no_refine;
  o.allow_indefinite_q = a.allow_indefinite_q;
  o.imaginary_axis_tolerance = a.axis_tolerance;
  o.nres_tolerance = a.nres_tolerance;

  const bool from_stdin = a.input == "-";
  const std::string where = "--input " + (from_stdin ? std::string("- (standard input)") : a.input);
  const std::string text = read_input(a.input, "--input");  // "-": standard input
  const CareInput in = parse_care_input(text, where);
  const bool has_n = in.has_n;
  const Eigen::MatrixXd &A = in.A, &B = in.B, &Q = in.Q, &R = in.R, &N = in.N;

  CareSolver solver(A.rows(), B.cols(), o);
  try {
    if (has_n) {
      solver.compute(A, B, Q, R, N);
    } else {
      solver.compute(A, B, Q, R);
    }
  } catch (const InvalidArgument& e) {  // sizes, symmetry, non-finite entries
    throw InvalidArgument(where + ": " + e.what());
  }
  const CareResult& r = solver.result();
  if (r.status != CareStatus::success) throw NoSolution("care: " + r.message + hint(r.status));
  const char* status = r.accurate ? "success" : "inaccurate";
  if (!r.accurate) {
    std::fprintf(stderr,
                 "bipedlqr: warning: care: nres %.3g exceeds --nres-tolerance %.3g; its rounding floor is %.3g "
                 "(the nres of the exact solution rounded to double)\n",
                 r.nres, a.nres_tolerance, r.nres_floor);
  }

  if (a.json_out) {
    std::cout << json{{"status", status},
                      {"method", to_string(r.method)},
                      {"P", to_json(r.P)},
                      {"K", to_json(r.K)},
                      {"nres", r.nres},
                      {"nres_floor", r.nres_floor},
                      {"nres_direct", r.nres_direct},
                      {"refinement_steps", r.refinement_steps},
                      {"closed_loop_eigenvalues", to_json(r.closed_loop_eigenvalues)},
                      {"rcond", r.rcond_u11},
                      {"rcond_r", r.rcond_r},
                      {"input", from_stdin ? std::string("-") : a.input},
                      {"n", A.rows()},
                      {"m", B.cols()},
                      {"cross_term", has_n},
                      {"method_requested", to_string(o.method)},
                      {"refine", o.refine},
                      {"allow_indefinite_q", o.allow_indefinite_q},
                      {"axis_tolerance", o.imaginary_axis_tolerance},
                      {"nres_tolerance", o.nres_tolerance}}
                     .dump(2)
              << "\n";
    return 0;
  }
  std::printf("care %s: %s, method %s (requested %s), %d refinement step%s; n = %ld, m = %ld\n",
              from_stdin ? "-" : a.input.c_str(), status, to_string(r.method), to_string(o.method), r.refinement_steps,
              r.refinement_steps == 1 ? "" : "s", static_cast<long>(A.rows()), static_cast<long>(B.cols()));
  std::printf("nres %.3g (rounding floor %.3g, tolerance %.3g; direct %.3g), rcond(U11) %.3g, rcond(R) %.3g\n", r.nres,
              r.nres_floor, a.nres_tolerance, r.nres_direct, r.rcond_u11, r.rcond_r);
  std::printf("closed-loop eigenvalues:");
  for (Eigen::Index i = 0; i < r.closed_loop_eigenvalues.size(); ++i) {
    std::printf(" %.6g%+.6gi", r.closed_loop_eigenvalues[i].real(), r.closed_loop_eigenvalues[i].imag());
  }
  std::printf("\n");
  const std::vector<std::string> states = labels("x", A.rows()), inputs = labels("u", B.cols());
  print_matrix("P", r.P, states, states, 6);
  print_matrix("K (rows: inputs, columns: states)", r.K, inputs, states, 6);
  return 0;
}

}  // namespace

Command add_care_command(CLI::App& root) {
  auto a = std::make_shared<CareArgs>();
  CLI::App* c = root.add_subcommand(
      "care", "solve AᵀP + PA − (PB + N)R⁻¹(BᵀP + Nᵀ) + Q = 0 for the stabilizing P (JSON in; table or JSON out)");
  c->add_option("--input", a->input, "JSON object with A, B, Q, R and optional N (nested row-major lists); - for stdin")
      ->required();
  c->add_option("--method", a->method, "auto | hamiltonian | pencil")->capture_default_str();
  c->add_flag("--no-refine", a->no_refine, "skip the Newton–Kleinman refinement");
  c->add_flag("--json", a->json_out, "print JSON (default: a table)");
  c->add_flag("--allow-indefinite-q", a->allow_indefinite_q,
              "skip the test that Q (Q − NR⁻¹Nᵀ) is positive semidefinite (H∞-type equations)");
  add_number_option(c, "--axis-tolerance", a->axis_tolerance,
                    "refuse Hamiltonian eigenvalues within TOL·‖H‖_F of the imaginary axis (≥ 0)", kNonNegative)
      ->capture_default_str();
  add_number_option(c, "--nres-tolerance", a->nres_tolerance,
                    "a solution with nres above this has status inaccurate (≥ 0)", kNonNegative)
      ->capture_default_str();
  return {c, [a] { return run_care(*a); }};
}

}  // namespace bipedlqr::cli
