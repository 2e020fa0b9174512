// bipedlqr gait | linearize | lqr: the sampled gait, the linearization and the LQR gain of a variant.
#include <cstdio>
#include <iostream>

#include "cli/cli_common.h"
#include "cli/design_args.h"
#include "cli/experiment.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/control/lqr_design.h"
#include "runtime/gait/gait_file.h"
#include "runtime/gait/gait_samples.h"
#include "runtime/preset/thesis.h"

namespace bipedlqr::cli {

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
  add_gait_options(c, *a, *phase);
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
            const gait::GaitSamples s = sample_design_gait(*a, *phase);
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
  c->add_flag("--json", a->json_out, "print JSON");
  return {c, [a] {
            if (!a->gait_file.empty()) check_input_file(a->gait_file, "--gait");  // before a model build
            resolve_model_source(a->model, a->model_file, a->model_lib);
            const DesignInputs d = resolve_design(*a);
            const gait::Gait g(d.gait, d.ssp);
            const LinearModel lm = linearize_design(*a, d, g);
            if (a->json_out) {
              std::cout << linearize_json(*a, d, lm).dump(2) << "\n";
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
  add_lqr_options(c, *a);
  c->add_flag("--json", a->json_out, "print JSON");
  return {c, [a] {
            if (!a->gait_file.empty()) check_input_file(a->gait_file, "--gait");  // before a model build
            resolve_model_source(a->model, a->model_file, a->model_lib);
            const DesignInputs d = resolve_design(*a);
            const gait::Gait g(d.gait, d.ssp);
            const LqrRun run = design_lqr(*a, d, g);
            const LqrDesignOptions& o = run.options;
            const LqrDesign& r = run.design;
            if (a->json_out) {
              std::cout << lqr_json(*a, d, run).dump(2) << "\n";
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
