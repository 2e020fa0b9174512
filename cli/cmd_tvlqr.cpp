// bipedlqr tvlqr: the time-varying LQR along a variant's SSP — the discrete model at every control
// period, the gains' summary, the predicted cost, and the same problem solved as one sparse KKT
// system beside the Riccati recursion (their agreement and their cost).
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/cli_common.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/preset/thesis.h"
#include "runtime/report/json_values.h"
#include "runtime/tvlqr/kkt_solver.h"
#include "runtime/tvlqr/tvlqr_design.h"

namespace bipedlqr::cli {
namespace {

// The defaults are simulate's: the thesis' t_f, Δ and γ, the physical operating torque.
struct TvlqrArgs {
  std::string model = thesis::kModel, variant = "right_ssp", torque = "inverse-dynamics", reference = "interpolated";
  std::string ssp = default_text(thesis::kSspDuration), step = default_text(thesis::kStep),
              gamma = default_text(thesis::kGamma);
  std::string period = "0.001", horizon, terminal = "dare";
  std::string gait_file, model_file, model_lib;
  bool json_out = false, ssp_given = false, reference_given = false;
};

// The two solutions disagree beyond 1e-8: a problem at the edge of double precision (a γ of 1e-20,
// no terminal weight). Both are printed; this says which to distrust.
void warn_disagreement(const tvlqr::KktCheck& c) {
  std::fprintf(stderr,
               "bipedlqr: warning: the KKT system and the recursion differ by more than 1e-8 (first gain %s, "
               "feed-forward %s, trajectory %s): the problem is at the edge of double precision; the recursion's "
               "gains are the ones used\n",
               format_number(c.first_gain, 2).c_str(), format_number(c.feedforward, 2).c_str(),
               format_number(c.trajectory, 2).c_str());
}

int run(const TvlqrArgs& a) {
  const Model& m = find_model(a.model);
  const Variant& v = find_variant(m, a.variant);
  const gait::GaitConditions conditions = gait_conditions_for(m, v.phase, a.gait_file);
  const gait::StepGrid grid = parse_ssp_and_step(ssp_for_gait(conditions, a.ssp, a.ssp_given), a.step);
  gait::ReferenceMode reference = gait::parse_reference_mode(a.reference, "--reference");
  if (conditions.is_bezier() && !a.reference_given) reference = gait::ReferenceMode::polynomial;
  tvlqr::TvlqrOptions o;
  o.period = parse_number(a.period, "--period", kPositive);
  if (!a.horizon.empty()) {
    o.horizon = parse_gait_time(a.horizon, "--horizon", grid);
    if (!(*o.horizon > 0)) throw InvalidArgument("--horizon: must be positive (got " + a.horizon + " s)");
  }
  tvlqr::periods_in(o.horizon.value_or(grid.duration), o.period, "--period");
  o.terminal = tvlqr::parse_terminal_weight(a.terminal, "--terminal");
  o.weights.gamma = parse_number(a.gamma, "--gamma", kWeight);
  o.weights.linearization.torque = parse_operating_torque(a.torque, "--operating-torque");
  if (o.weights.linearization.torque == OperatingTorque::thesis)
    throw InvalidArgument(
        "--operating-torque thesis: exists only at the step instants kΔ; a TV-LQR needs the torque "
        "at every --period (use inverse-dynamics, gravity or zero)");
  if (v.kind == VariantKind::free)
    throw InvalidArgument("--variant " + a.variant +
                          ": a TV-LQR designs on the full-order model, and a free variant's passive joint is not "
                          "actuated (use its phase, or a locked variant)");
  const gait::Gait g(conditions, grid.duration);
  const gait::Reference ref(g, grid.step, reference);
  const tvlqr::TvlqrDesign d = tvlqr::design_tvlqr(m, a.variant, ref, o);
  const tvlqr::KktCheck check = tvlqr::check_against_recursion(d.problem, d.policy);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(d.problem.num_states());
  const double cost = d.policy.predicted_cost(zero);
  double peak_gain = 0, peak_ff = 0, worst_defect = 0;
  for (const Eigen::MatrixXd& K : d.policy.K) peak_gain = std::max(peak_gain, K.cwiseAbs().maxCoeff());
  for (const Eigen::VectorXd& k : d.policy.feedforward) peak_ff = std::max(peak_ff, k.cwiseAbs().maxCoeff());
  for (double c : d.defect) worst_defect = std::max(worst_defect, c);
  const auto N = static_cast<long>(d.policy.K.size());
  // The summary rows: every step instant Δ of the gait within the horizon (and the last knot).
  std::vector<long> rows;
  const long every = std::max(1L, std::lround(grid.step / (d.times[1] - d.times[0])));
  for (long k = 0; k < N; k += every) rows.push_back(k);
  if (rows.back() != N - 1) rows.push_back(N - 1);

  if (a.json_out) {
    json j{{"model", m.name},
           {"variant", v.name},
           {"phase", v.phase},
           {"period_s", report::json_number(d.times[1] - d.times[0])},
           {"horizon_s", report::json_number(d.times.back())},
           {"knots", N},
           {"gamma", report::json_number(o.weights.gamma)},
           {"operating_torque", to_string(o.weights.linearization.torque)},
           {"reference", gait::to_string(reference)},
           {"terminal_weight", tvlqr::to_string(o.terminal)},
           {"terminal_nres", d.terminal ? report::json_number(d.terminal->nres) : json(nullptr)},
           {"predicted_cost", report::json_number(cost)},
           {"max_abs_gain", report::json_number(peak_gain)},
           {"max_abs_feedforward_nm", report::json_number(peak_ff)},
           {"max_defect", report::json_number(worst_defect)},
           {"design_time_s", report::json_number(d.design_time_s)},
           {"state_names", d.state_names},
           {"input_names", d.input_names},
           {"ssp_s", report::json_number(grid.duration)},
           {"step_s", report::json_number(grid.step)},
           {"gait_file", a.gait_file.empty() ? json(nullptr) : json(a.gait_file)},
           {"gait_kind", conditions.is_bezier() ? "bezier" : "cubic"}};
    json summary = json::array();
    for (long k : rows) {
      const auto ku = static_cast<size_t>(k);
      summary.push_back(json{{"t_s", report::json_number(d.times[ku])},
                             {"gain_norm", report::json_number(d.policy.K[ku].norm())},
                             {"feedforward_nm", to_json(d.policy.feedforward[ku])},
                             {"u_star_nm", to_json(d.u_star[ku])},
                             {"K", to_json(d.policy.K[ku])}});
    }
    j["gains"] = summary;
    j["kkt_vs_recursion"] = json{{"agree", check.agree},
                                 {"first_gain_rel_diff", report::json_number(check.first_gain)},
                                 {"feedforward_rel_diff", report::json_number(check.feedforward)},
                                 {"trajectory_rel_diff", report::json_number(check.trajectory)},
                                 {"kkt_relative_residual", report::json_number(check.kkt_residual)},
                                 {"kkt_unknowns", check.kkt_unknowns},
                                 {"kkt_factor_nonzeros", check.kkt_factor_nonzeros},
                                 {"recursion_s", report::json_number(check.recursion_s)},
                                 {"kkt_factorize_s", report::json_number(check.kkt_factorize_s)},
                                 {"kkt_solve_s", report::json_number(check.kkt_solve_s)}};
    std::cout << j.dump(2) << "\n";
    if (!check.agree) warn_disagreement(check);
    return 0;
  }
  std::printf(
      "TV-LQR of %s/%s along its SSP: %ld knots every %s s over %s s, γ = %s, %s operating torque, %s "
      "reference, terminal weight %s",
      m.name, v.name, N, format_number(d.times[1] - d.times[0]).c_str(), format_number(d.times.back()).c_str(),
      format_number(o.weights.gamma).c_str(), to_string(o.weights.linearization.torque), gait::to_string(reference),
      tvlqr::to_string(o.terminal));
  if (d.terminal) std::printf(" (DARE nres %s)", format_number(d.terminal->nres, 2).c_str());
  std::printf(
      ".\nDesigned in %.2f ms. Predicted cost from the reference's start: %s; the reference's largest "
      "one-period defect ‖c_k‖∞ = %s.\n",
      d.design_time_s * 1e3, format_number(cost, 6).c_str(), format_number(worst_defect, 3).c_str());
  Eigen::MatrixXd T(static_cast<Eigen::Index>(rows.size()), 2 + d.problem.num_inputs());
  std::vector<std::string> row_names, cols{"‖K‖_F", "max|K|"};
  for (const std::string& name : d.input_names) cols.push_back("k:" + name);
  for (size_t r = 0; r < rows.size(); ++r) {
    const auto ku = static_cast<size_t>(rows[r]);
    const auto ri = static_cast<Eigen::Index>(r);
    T(ri, 0) = d.policy.K[ku].norm();
    T(ri, 1) = d.policy.K[ku].cwiseAbs().maxCoeff();
    T.row(ri).tail(d.problem.num_inputs()) = d.policy.feedforward[ku].transpose();
    row_names.push_back("t=" + format_number(d.times[ku], 6));
  }
  print_matrix("Gains and feed-forward k (N·m; u = u* − k + K(r − x))", T, row_names, cols, 4);
  std::printf(
      "The same problem as one sparse KKT system (%ld unknowns, %ld entries in L): first gain %s, "
      "feed-forward %s, trajectory %s relative to the recursion; residual %s. Recursion %.3f ms, KKT "
      "factorization %.3f ms + solve %.3f ms.\n",
      check.kkt_unknowns, check.kkt_factor_nonzeros, format_number(check.first_gain, 2).c_str(),
      format_number(check.feedforward, 2).c_str(), format_number(check.trajectory, 2).c_str(),
      format_number(check.kkt_residual, 2).c_str(), check.recursion_s * 1e3, check.kkt_factorize_s * 1e3,
      check.kkt_solve_s * 1e3);
  if (!check.agree) warn_disagreement(check);
  return 0;
}

}  // namespace

Command add_tvlqr_command(CLI::App& root) {
  auto a = std::make_shared<TvlqrArgs>();
  CLI::App* c = root.add_subcommand(
      "tvlqr", "the time-varying LQR along a variant's SSP: gains, feed-forward, predicted cost, KKT vs recursion");
  add_model_options(c, a->model, a->model_file, a->model_lib);
  c->add_option("--variant", a->variant, "generated variant (full or locked; see `bipedlqr variants`)")
      ->capture_default_str();
  c->add_option("--gait", a->gait_file,
                "gait file (TOML; `bipedlqr gait --write-template`, `bipedlqr gait design`); default: the thesis' "
                "Table 4");
  add_number_option(c, "--ssp", a->ssp, "SSP duration t_f, s (0.01 … 10; a designed gait's own by default)")
      ->capture_default_str()
      ->each([a](const std::string&) { a->ssp_given = true; });
  add_number_option(c, "--step", a->step, "regulator step Δ of the reference, s (≥ 1e-4, divides t_f)")
      ->capture_default_str();
  c->add_option("--reference", a->reference, "interpolated | held | polynomial (a designed gait's default)")
      ->capture_default_str()
      ->each([a](const std::string&) { a->reference_given = true; });
  c->add_option("--operating-torque", a->torque, "inverse-dynamics (physical) | gravity | zero")->capture_default_str();
  add_number_option(c, "--gamma", a->gamma, "R = γ I (Q = I; 1e-20 … 1e20)")->capture_default_str();
  add_number_option(c, "--period", a->period, "the control period h, s (dividing the horizon)")->capture_default_str();
  add_number_option(c, "--horizon", a->horizon, "the horizon, s (0 < horizon ≤ t_f; default t_f)");
  c->add_option("--terminal", a->terminal, "dare (the last knot's DARE solution) | zero")->capture_default_str();
  c->add_flag("--json", a->json_out, "print JSON");
  return {c, [a] {
            if (!a->gait_file.empty()) check_input_file(a->gait_file, "--gait");  // before a model build
            resolve_model_source(a->model, a->model_file, a->model_lib);
            return run(*a);
          }};
}

}  // namespace bipedlqr::cli
