// bipedlqr gait | linearize | lqr: the sampled gait, the linearization and the LQR gain of a variant.
#include <cstdio>
#include <iostream>

#include "cli/cli_common.h"
#include "cli/experiment.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/control/lqr_design.h"
#include "runtime/gait/gait_file.h"
#include "runtime/gait/gait_samples.h"
#include "runtime/preset/thesis.h"

namespace bipedlqr::cli {

namespace {

// The defaults are the thesis' t_f, Δ and γ with the physical operating torque, as for simulate.
struct DesignArgs {
  std::string model = thesis::kModel, variant = "right_ssp", torque = "inverse-dynamics", method = "auto";
  std::string q_diag, r_diag, at = "0";
  std::string ssp = default_text(thesis::kSspDuration), step = default_text(thesis::kStep),
              gamma = default_text(thesis::kGamma);
  std::string gait_file;  ///< --gait; empty: the thesis' Table 4
  std::string model_file, model_lib;
  bool reduced = false, json_out = false;
  bool ssp_given = false;  ///< --ssp on the command line (a designed gait fixes t_f)
};

// What linearize and lqr share, parsed and checked.
struct DesignInputs {
  const Model* model = nullptr;
  const Variant* variant = nullptr;
  double at = 0, ssp = 0, step = 0;
  gait::GaitConditions gait;  ///< the variant's phase's
  LinearizationOptions linearization;
};

void add_design_options(CLI::App* c, DesignArgs& a) {
  add_model_options(c, a.model, a.model_file, a.model_lib);
  c->add_option("--variant", a.variant, "generated variant (see `bipedlqr variants`)")->capture_default_str();
  add_number_option(c, "--ssp", a.ssp, "SSP duration t_f, s (0.01 … 10; a designed gait's own by default)")
      ->capture_default_str()
      ->each([&a](const std::string&) { a.ssp_given = true; });
  c->add_option("--gait", a.gait_file,
                "gait file (TOML; `bipedlqr gait --write-template`, `bipedlqr gait design`); default: the thesis' "
                "Table 4");
  add_number_option(c, "--at", a.at, "gait time of the operating point, s (0 … t_f)")->capture_default_str();
  add_number_option(c, "--step", a.step,
                    "sampling step Δ of the gait, s (the thesis operating torque's samples; ≥ 1e-4, divides t_f)")
      ->capture_default_str();
  c->add_option("--operating-torque", a.torque,
                "inverse-dynamics (physical) | gravity | zero | thesis (the thesis' sign-flipped torque its "
                "published gains use)")
      ->capture_default_str();
  c->add_flag("--reduced", a.reduced, "the reduced under-actuated model of a free variant (thesis eq. 23–25)");
  c->add_flag("--json", a.json_out, "print JSON");
}

DesignInputs resolve(const DesignArgs& a) {
  DesignInputs d;
  d.model = &find_model(a.model);
  d.variant = &find_variant(*d.model, a.variant);
  d.gait = gait_conditions_for(*d.model, d.variant->phase, a.gait_file);
  const gait::StepGrid grid = parse_ssp_and_step(ssp_for_gait(d.gait, a.ssp, a.ssp_given), a.step);
  d.ssp = grid.duration;
  d.step = parse_number(a.step, "--step");
  d.at = parse_gait_time(a.at, "--at", grid);
  d.linearization.torque = parse_operating_torque(a.torque, "--operating-torque");
  d.linearization.step = d.step;
  if (a.reduced && d.variant->kind != VariantKind::free)
    throw InvalidArgument("--reduced needs a free variant (e.g. right_ssp_free_left_knee), not " + a.variant);
  return d;
}

// The inputs every design result echoes.
json design_inputs_json(const DesignArgs& a, const DesignInputs& d) {
  return json{{"model", d.model->name},
              {"variant", d.variant->name},
              {"phase", d.variant->phase},
              {"reduced", a.reduced},
              {"at_s", d.at},
              {"ssp_s", d.ssp},
              {"step_s", d.step},
              {"operating_torque", to_string(d.linearization.torque)}};
}

// --q-diag / --r-diag: one weight per name, Q's in {0} ∪ [1e-20, 1e20] and R's in [1e-20, 1e20]
// (kWeight), checked here so that the message names the entry and the state or input it weighs.
std::optional<Eigen::VectorXd> diagonal(const std::string& text, const std::string& option,
                                        const std::vector<std::string>& names, bool is_r) {
  if (text.empty()) return std::nullopt;
  const std::vector<double> v = parse_list(text, option);
  if (v.size() != names.size()) {
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InvalidArgument(option + ": " + std::to_string(v.size()) + " values, but the design needs " +
                          std::to_string(names.size()) + " (" + list + ")");
  }
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string entry = option + ": entry " + std::to_string(i + 1) + " (" + names[i] + ") is " +
                              format_number(v[i]) + ", but " + (is_r ? "R" : "Q") + "'s diagonal ";
    if (is_r ? !(v[i] > 0) : v[i] < 0) throw InvalidArgument(entry + "must be " + (is_r ? "positive" : "non-negative"));
    if ((v[i] != 0 || is_r) && (v[i] < kWeight.min || v[i] > kWeight.max))
      throw InvalidArgument(entry + "must lie within [1e-20, 1e20]" + (is_r ? "" : " or is 0"));
  }
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

LinearModel linearize(const DesignArgs& a, const DesignInputs& d, const gait::Gait& g) {
  return a.reduced
             ? linearize_reduced_at(*d.variant, find_variant(*d.model, d.variant->phase), g, d.at, d.linearization)
             : linearize_at(*d.variant, g, d.at, d.linearization);
}

}  // namespace

json gait_json(const std::string& model, const std::string& phase, const gait::GaitSamples& s) {
  return json{{"model", model},
              {"phase", phase},
              {"ssp_s", s.grid.duration},
              {"step_s", s.grid.step},
              {"joint_names", s.joint_names},
              {"times_s", to_json(s.times)},
              {"position_rad", to_json(s.position)},
              {"velocity_backward_rad_s", to_json(s.backward_velocity)},
              {"velocity_analytic_rad_s", to_json(s.analytic_velocity)}};
}

Command add_gait_command(CLI::App& root) {
  auto a = std::make_shared<DesignArgs>();
  auto phase = std::make_shared<std::string>("right");
  CLI::App* c =
      root.add_subcommand("gait", "the sampled gait (thesis Table 6): positions and backward-difference velocities");
  add_model_options(c, a->model, a->model_file, a->model_lib);
  add_number_option(c, "--ssp", a->ssp, "SSP duration t_f, s (0.01 … 10; a designed gait's own by default)")
      ->capture_default_str()
      ->each([a](const std::string&) { a->ssp_given = true; });
  add_number_option(c, "--step", a->step, "sampling step Δ, s (≥ 1e-4, divides t_f into at most 10⁴ steps)")
      ->capture_default_str();
  c->add_option("--phase", *phase, "right | left")->capture_default_str();
  c->add_option("--gait", a->gait_file, "gait file (TOML); default: the thesis' Table 4");
  auto template_path = std::make_shared<std::string>();
  c->add_option("--write-template", *template_path,
                "write a gait file for the model's --phase, its joint names and every value 0, to edit, and stop");
  c->add_flag("--json", a->json_out, "print JSON");
  return {c, [a, phase, template_path] {
            if (*phase != "right" && *phase != "left")
              throw InvalidArgument("--phase: '" + *phase + "' is not one of right, left");
            if (!template_path->empty()) check_output_file(*template_path, "--write-template");
            if (!a->gait_file.empty()) check_input_file(a->gait_file, "--gait");  // before a model build
            resolve_model_source(a->model, a->model_file, a->model_lib);
            const Model& m = find_model(a->model);
            if (!template_path->empty()) {
              const Variant& v = find_variant(m, *phase + "_ssp");
              write_file(*template_path,
                         gait::gait_file_template(m.name, v.phase, {v.coordinate_names, v.coordinate_names + v.num_q}));
              return 0;
            }
            const gait::GaitConditions conditions = gait_conditions_for(m, *phase + "_ssp", a->gait_file);
            const gait::StepGrid grid = parse_ssp_and_step(ssp_for_gait(conditions, a->ssp, a->ssp_given), a->step);
            const gait::Gait g(conditions, grid.duration);
            const gait::GaitSamples s = gait::sample_gait(g, parse_number(a->step, "--step"));
            if (a->json_out) {
              std::cout << gait_json(m.name, *phase + "_ssp", s).dump(2) << "\n";
              return 0;
            }
            std::printf(
                "%s gait of %s, t_f = %s s, Δ = %s s. Positions (rad), then velocities (rad/s) as backward "
                "differences of the positions (zero at t = 0, as the thesis tabulates them).\n",
                phase->c_str(), m.name, format_number(s.grid.duration).c_str(), format_number(s.grid.step).c_str());
            std::vector<std::string> cols = s.joint_names;
            for (const auto& j : s.joint_names) cols.push_back("d " + j);
            Eigen::MatrixXd T(s.times.size(), 2 * s.num_joints());
            T << s.position, s.backward_velocity;
            std::vector<std::string> rows;
            for (long k = 0; k < s.times.size(); ++k) rows.push_back("t=" + format_number(s.times[k], 6));
            print_matrix("", T, rows, cols, 4);
            return 0;
          }};
}

Command add_linearize_command(CLI::App& root) {
  auto a = std::make_shared<DesignArgs>();
  CLI::App* c = root.add_subcommand("linearize", "A = ∂f/∂x, B = ∂f/∂u of a variant about the gait at time --at");
  add_design_options(c, *a);
  return {c, [a] {
            if (!a->gait_file.empty()) check_input_file(a->gait_file, "--gait");  // before a model build
            resolve_model_source(a->model, a->model_file, a->model_lib);
            const DesignInputs d = resolve(*a);
            const gait::Gait g(d.gait, d.ssp);
            const LinearModel lm = linearize(*a, d, g);
            if (a->json_out) {
              json j = design_inputs_json(*a, d);
              j["A"] = to_json(lm.A);
              j["B"] = to_json(lm.B);
              j["x_star"] = to_json(lm.x_star);
              j["u_star_nm"] = to_json(lm.u_star);
              j["state_names"] = lm.state_names;
              j["input_names"] = lm.input_names;
              std::cout << j.dump(2) << "\n";
              return 0;
            }
            std::printf("%s%s of %s at t = %s s, operating torque %s\n", d.variant->name,
                        a->reduced ? " (reduced)" : "", d.model->name, format_number(d.at).c_str(),
                        to_string(d.linearization.torque));
            print_matrix("x*", lm.x_star.transpose(), {""}, lm.state_names);
            print_matrix("u* (N·m)", lm.u_star.transpose(), {""}, lm.input_names);
            print_matrix("A", lm.A, lm.state_names, lm.state_names);
            print_matrix("B", lm.B, lm.state_names, lm.input_names);
            return 0;
          }};
}

Command add_lqr_command(CLI::App& root) {
  auto a = std::make_shared<DesignArgs>();
  CLI::App* c = root.add_subcommand("lqr", "the LQR gain K (u = K(r − x)) for Q = I, R = γI or given diagonals");
  add_design_options(c, *a);
  add_number_option(c, "--gamma", a->gamma, "R = γ I (1e-20 … 1e20)")->capture_default_str();
  add_list_option(c, "--q-diag", a->q_diag,
                  "diagonal of Q, comma-separated (num_x values: 0 or 1e-20 … 1e20; default: I)");
  add_list_option(c, "--r-diag", a->r_diag,
                  "diagonal of R, comma-separated (num_u values, 1e-20 … 1e20; default: γ I)");
  c->add_option("--method", a->method, "auto | hamiltonian | pencil")->capture_default_str();
  return {c, [a] {
            if (!a->gait_file.empty()) check_input_file(a->gait_file, "--gait");  // before a model build
            resolve_model_source(a->model, a->model_file, a->model_lib);
            const DesignInputs d = resolve(*a);
            const gait::Gait g(d.gait, d.ssp);
            LqrDesignOptions o;
            o.gamma = parse_number(a->gamma, "--gamma", kWeight);
            o.at = d.at;
            o.reduced = a->reduced;
            o.linearization = d.linearization;
            o.care.method = parse_care_method(a->method, "--method");
            if (!a->q_diag.empty() || !a->r_diag.empty()) {
              const LinearModel lm = linearize(*a, d, g);  // the names of the states and inputs weighed
              o.q_diag = diagonal(a->q_diag, "--q-diag", lm.state_names, false);
              o.r_diag = diagonal(a->r_diag, "--r-diag", lm.input_names, true);
            }
            const LqrDesign r = design_lqr(*d.model, d.variant->name, g, o);
            if (a->json_out) {
              json j = design_inputs_json(*a, d);
              j["gamma"] = o.gamma;
              j["q_diag"] = to_json(Eigen::VectorXd(r.Q.diagonal()));
              j["r_diag"] = to_json(Eigen::VectorXd(r.R.diagonal()));
              j["method_requested"] = to_string(o.care.method);
              j["method"] = to_string(r.care.method);
              j["status"] = r.care.accurate ? "success" : "inaccurate";  // as `care` says it
              j["nres"] = r.care.nres;
              j["nres_floor"] = r.care.nres_floor;
              j["K"] = to_json(r.care.K);
              j["P"] = to_json(r.care.P);
              j["state_names"] = r.linear.state_names;
              j["input_names"] = r.linear.input_names;
              j["closed_loop_eigenvalues"] = to_json(r.care.closed_loop_eigenvalues);
              std::cout << j.dump(2) << "\n";
              return 0;
            }
            std::printf(
                "LQR for %s%s of %s at t = %s s (operating torque %s), gamma = %s: nres %.3g (rounding floor %.2g)%s, "
                "method %s\n",
                d.variant->name, a->reduced ? " (reduced)" : "", d.model->name, format_number(d.at).c_str(),
                to_string(d.linearization.torque), format_number(o.gamma, 6).c_str(), r.care.nres, r.care.nres_floor,
                r.care.accurate ? "" : " INACCURATE", to_string(r.care.method));
            print_matrix("K (rows: inputs, columns: states)", r.care.K, r.linear.input_names, r.linear.state_names);
            std::printf("closed-loop eigenvalues:");
            for (long i = 0; i < r.care.closed_loop_eigenvalues.size(); ++i)
              std::printf(" %.4g%+.4gi", r.care.closed_loop_eigenvalues[i].real(),
                          r.care.closed_loop_eigenvalues[i].imag());
            std::printf("\n");
            return 0;
          }};
}

}  // namespace bipedlqr::cli
