// bipedlqr gait | linearize | lqr: the sampled gait, the linearization and the LQR gain of a variant.
#include <cstdio>
#include <iostream>

#include "cli/cli_common.h"
#include "runtime/common/error.h"
#include "runtime/control/lqr_design.h"
#include "runtime/gait/gait_samples.h"
#include "runtime/preset/thesis.h"

namespace bipedlqr::cli {

namespace {
struct DesignArgs {
  std::string model = thesis::kModel, variant = "right_ssp", torque = "inverse-dynamics", method = "auto";
  std::string q_diag, r_diag;
  double at = 0, ssp = thesis::kSspDuration, step = thesis::kStep, gamma = thesis::kGamma;
  bool reduced = false, json_out = false, no_refine = false;
};

void add_model_options(CLI::App* c, DesignArgs& a) {
  c->add_option("--model", a.model, "model name (a link table in models/)")->capture_default_str();
  c->add_option("--variant", a.variant, "generated variant (see `bipedlqr variants`)")->capture_default_str();
  c->add_option("--ssp", a.ssp, "SSP duration t_f, s")->capture_default_str();
  c->add_option("--at", a.at, "gait time of the operating point, s")->capture_default_str();
  c->add_option("--step", a.step, "sampling step Δ of the gait, s (the thesis operating torque's samples)")
      ->capture_default_str();
  c->add_option("--operating-torque", a.torque, "inverse-dynamics | gravity | zero | thesis")->capture_default_str();
  c->add_flag("--json", a.json_out, "print JSON");
}

std::string phase_of(const Model& m, const std::string& variant) { return find_variant(m, variant).phase; }
}  // namespace

Command add_gait_command(CLI::App& root) {
  auto a = std::make_shared<DesignArgs>();
  auto phase = std::make_shared<std::string>("right");
  auto step = std::make_shared<double>(0.1);
  CLI::App* c =
      root.add_subcommand("gait", "the sampled gait (thesis Table 6): positions and backward-difference velocities");
  c->add_option("--model", a->model, "model name")->capture_default_str();
  c->add_option("--ssp", a->ssp, "SSP duration t_f, s")->capture_default_str();
  c->add_option("--step", *step, "sampling step Δ, s")->capture_default_str();
  c->add_option("--phase", *phase, "right | left")->capture_default_str();
  c->add_flag("--json", a->json_out, "print JSON");
  return {c, [a, phase, step] {
            if (*phase != "right" && *phase != "left")
              throw InvalidArgument("--phase: '" + *phase + "' is not right or left");
            const Model& m = find_model(a->model);
            gait::Gait g = thesis::gait(m, *phase + "_ssp", a->ssp);
            gait::GaitSamples s = gait::sample_gait(g, *step);
            if (a->json_out) {
              std::cout << json{{"phase", *phase + "_ssp"},
                                {"joint_names", s.joint_names},
                                {"times", to_json(s.times)},
                                {"position", to_json(s.position)},
                                {"velocity_backward", to_json(s.backward_velocity)},
                                {"velocity_analytic", to_json(s.analytic_velocity)}}
                               .dump(2)
                        << "\n";
              return;
            }
            std::printf(
                "%s gait, t_f = %g s, Δ = %g s. Positions (rad), then velocities (rad/s) as backward "
                "differences of the positions (zero at t = 0, as the thesis tabulates them).\n",
                phase->c_str(), a->ssp, *step);
            std::vector<std::string> cols = s.joint_names;
            for (const auto& j : s.joint_names) cols.push_back("d " + j);
            Eigen::MatrixXd T(s.times.size(), 2 * s.num_joints());
            T << s.position, s.backward_velocity;
            std::vector<std::string> rows;
            for (long k = 0; k < s.times.size(); ++k) rows.push_back("t=" + std::to_string(s.times[k]).substr(0, 4));
            print_matrix("", T, rows, cols, 4);
          }};
}

Command add_linearize_command(CLI::App& root) {
  auto a = std::make_shared<DesignArgs>();
  CLI::App* c = root.add_subcommand("linearize", "A = ∂f/∂x, B = ∂f/∂u of a variant about the gait at time --at");
  add_model_options(c, *a);
  c->add_flag("--reduced", a->reduced, "the reduced under-actuated model of a free variant");
  return {c, [a] {
            const Model& m = find_model(a->model);
            gait::Gait g = thesis::gait(m, phase_of(m, a->variant), a->ssp);
            LinearizationOptions lo;
            lo.torque = parse_operating_torque(a->torque, "--operating-torque");
            lo.step = a->step;
            const Variant& v = find_variant(m, a->variant);
            LinearModel lm = a->reduced ? linearize_reduced_at(v, find_variant(m, v.phase), g, a->at, lo)
                                        : linearize_at(v, g, a->at, lo);
            if (a->json_out) {
              std::cout << json{{"A", to_json(lm.A)},
                                {"B", to_json(lm.B)},
                                {"x_star", to_json(lm.x_star)},
                                {"u_star", to_json(lm.u_star)},
                                {"state_names", lm.state_names},
                                {"input_names", lm.input_names}}
                               .dump(2)
                        << "\n";
              return;
            }
            std::printf("%s of %s at t = %g s, operating torque %s\n", a->variant.c_str(), m.name, a->at,
                        a->torque.c_str());
            print_matrix("x*", lm.x_star.transpose(), {""}, lm.state_names);
            print_matrix("u*", lm.u_star.transpose(), {""}, lm.input_names);
            print_matrix("A", lm.A, lm.state_names, lm.state_names);
            print_matrix("B", lm.B, lm.state_names, lm.input_names);
          }};
}

Command add_lqr_command(CLI::App& root) {
  auto a = std::make_shared<DesignArgs>();
  CLI::App* c = root.add_subcommand("lqr", "the LQR gain K (u = K(r − x)) for Q = I, R = γI or given diagonals");
  add_model_options(c, *a);
  c->add_flag("--reduced", a->reduced, "design on the reduced under-actuated model of a free variant (K 4×8)");
  c->add_option("--gamma", a->gamma, "R = γ I")->capture_default_str();
  c->add_option("--q-diag", a->q_diag, "diagonal of Q, comma-separated (num_x values)");
  c->add_option("--r-diag", a->r_diag, "diagonal of R, comma-separated (num_u values)");
  c->add_option("--method", a->method, "auto | hamiltonian | pencil")->capture_default_str();
  return {c, [a] {
            const Model& m = find_model(a->model);
            gait::Gait g = thesis::gait(m, phase_of(m, a->variant), a->ssp);
            LqrDesignOptions o;
            o.gamma = a->gamma;
            o.at = a->at;
            o.reduced = a->reduced;
            o.linearization.torque = parse_operating_torque(a->torque, "--operating-torque");
            o.linearization.step = a->step;
            o.care.method = parse_care_method(a->method, "--method");
            if (!a->q_diag.empty()) {
              auto v = parse_list(a->q_diag, "--q-diag");
              o.q_diag = Eigen::Map<Eigen::VectorXd>(v.data(), v.size());
            }
            if (!a->r_diag.empty()) {
              auto v = parse_list(a->r_diag, "--r-diag");
              o.r_diag = Eigen::Map<Eigen::VectorXd>(v.data(), v.size());
            }
            LqrDesign d = design_lqr(m, a->variant, g, o);
            if (a->json_out) {
              std::cout << json{{"K", to_json(d.care.K)},
                                {"P", to_json(d.care.P)},
                                {"state_names", d.linear.state_names},
                                {"input_names", d.linear.input_names},
                                {"closed_loop_eigenvalues", to_json(d.care.closed_loop_eigenvalues)},
                                {"residual", d.care.nres},
                                {"method", to_string(d.care.method)},
                                {"status", to_string(d.care.status)}}
                               .dump(2)
                        << "\n";
              return;
            }
            std::printf("LQR for %s%s of %s at t = %g s (operating torque %s), gamma = %g: nres %.3g, method %s\n",
                        a->variant.c_str(), a->reduced ? " (reduced)" : "", m.name, a->at, a->torque.c_str(), a->gamma,
                        d.care.nres, to_string(d.care.method));
            print_matrix("K (rows: inputs, columns: states)", d.care.K, d.linear.input_names, d.linear.state_names);
            std::printf("closed-loop eigenvalues:");
            for (long i = 0; i < d.care.closed_loop_eigenvalues.size(); ++i)
              std::printf(" %.4g%+.4gi", d.care.closed_loop_eigenvalues[i].real(),
                          d.care.closed_loop_eigenvalues[i].imag());
            std::printf("\n");
          }};
}

}  // namespace bipedlqr::cli
