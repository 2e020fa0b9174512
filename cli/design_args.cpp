#include "cli/design_args.h"

#include <optional>
#include <vector>

#include "runtime/common/error.h"
#include "runtime/common/format.h"

namespace bipedlqr::cli {

namespace {

// design_inputs_json: the inputs every design result echoes.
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

}  // namespace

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
}

DesignInputs resolve_design(const DesignArgs& a) {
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

LinearModel linearize_design(const DesignArgs& a, const DesignInputs& d, const gait::Gait& g) {
  return a.reduced
             ? linearize_reduced_at(*d.variant, find_variant(*d.model, d.variant->phase), g, d.at, d.linearization)
             : linearize_at(*d.variant, g, d.at, d.linearization);
}

void add_lqr_options(CLI::App* c, DesignArgs& a) {
  add_number_option(c, "--gamma", a.gamma, "R = γ I (1e-20 … 1e20)")->capture_default_str();
  add_list_option(c, "--q-diag", a.q_diag,
                  "diagonal of Q, comma-separated (num_x values: 0 or 1e-20 … 1e20; default: I)");
  add_list_option(c, "--r-diag", a.r_diag, "diagonal of R, comma-separated (num_u values, 1e-20 … 1e20; default: γ I)");
  c->add_option("--method", a.method, "auto | hamiltonian | pencil")->capture_default_str();
}

LqrRun design_lqr(const DesignArgs& a, const DesignInputs& d, const gait::Gait& g) {
  LqrDesignOptions o;
  o.gamma = parse_number(a.gamma, "--gamma", kWeight);
  o.at = d.at;
  o.reduced = a.reduced;
  o.linearization = d.linearization;
  o.care.method = parse_care_method(a.method, "--method");
  if (!a.q_diag.empty() || !a.r_diag.empty()) {
    const LinearModel lm = linearize_design(a, d, g);  // the names of the states and inputs weighed
    o.q_diag = diagonal(a.q_diag, "--q-diag", lm.state_names, false);
    o.r_diag = diagonal(a.r_diag, "--r-diag", lm.input_names, true);
  }
  return {o, bipedlqr::design_lqr(*d.model, d.variant->name, g, o)};
}

json linearize_json(const DesignArgs& a, const DesignInputs& d, const LinearModel& lm) {
  json j = design_inputs_json(a, d);
  j["A"] = to_json(lm.A);
  j["B"] = to_json(lm.B);
  j["x_star"] = to_json(lm.x_star);
  j["u_star_nm"] = to_json(lm.u_star);
  j["state_names"] = lm.state_names;
  j["input_names"] = lm.input_names;
  return j;
}

json lqr_json(const DesignArgs& a, const DesignInputs& d, const LqrRun& run) {
  const LqrDesignOptions& o = run.options;
  const LqrDesign& r = run.design;
  json j = design_inputs_json(a, d);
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
  return j;
}

void add_gait_options(CLI::App* c, DesignArgs& a, std::string& phase) {
  add_model_options(c, a.model, a.model_file, a.model_lib);
  add_number_option(c, "--ssp", a.ssp, "SSP duration t_f, s (0.01 … 10; a designed gait's own by default)")
      ->capture_default_str()
      ->each([&a](const std::string&) { a.ssp_given = true; });
  add_number_option(c, "--step", a.step, "sampling step Δ, s (≥ 1e-4, divides t_f into at most 10⁴ steps)")
      ->capture_default_str();
  c->add_option("--phase", phase, "right | left")->capture_default_str();
  c->add_option("--gait", a.gait_file, "gait file (TOML); default: the thesis' Table 4");
}

gait::GaitSamples sample_design_gait(const DesignArgs& a, const std::string& phase) {
  if (phase != "right" && phase != "left") throw InvalidArgument("--phase: '" + phase + "' is not one of right, left");
  const Model& m = find_model(a.model);
  const gait::GaitConditions conditions = gait_conditions_for(m, phase + "_ssp", a.gait_file);
  const gait::StepGrid grid = parse_ssp_and_step(ssp_for_gait(conditions, a.ssp, a.ssp_given), a.step);
  const gait::Gait g(conditions, grid.duration);
  return gait::sample_gait(g, parse_number(a.step, "--step"));
}

}  // namespace bipedlqr::cli
