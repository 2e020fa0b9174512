// bipedlqr simulate | sweep: one closed-loop run of a variant, or one run per γ with the same options.
#include <cstdio>
#include <iostream>
#include <optional>

#include "cli/cli_common.h"
#include "cli/experiment.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/report/output_set.h"

namespace bipedlqr::cli {

namespace {

struct SimArgs : ExperimentArgs {
  std::string csv, svg, gammas;
  bool json_out = false;
};

std::string outcome(const ExperimentResult& r) {
  if (r.sim.completed) return "completed";
  return "failed at " + format_number(r.sim.failed_at, 4) + " s (" + to_string(r.sim.failure_kind) + ")";
}

void print_summary(const ExperimentResult& r) {
  std::printf("%s of %s, gamma = %s, t_f = %s s, operating torque %s%s: %s", r.spec.phase.c_str(), r.spec.model.c_str(),
              format_number(r.spec.gamma, 6).c_str(), format_number(r.spec.ssp).c_str(), to_string(r.spec.torque),
              r.spec.ground ? ", compliant ground" : "", outcome(r).c_str());
  std::printf(" (%ld steps, %.2f ms)\n", r.sim.steps, r.sim.wall_time_s * 1e3);
  std::printf("controller: %s\n", controller_text(r).c_str());
  if (r.mpc)
    std::printf(
        "MPC: %ld solves (%ld with the TV-LQR's inputs inside the limit, %ld settled by the active set), %.1f "
        "QP iterations each (at most %d; %ld not converged), KKT residual ≤ %s, complementarity ≤ %s, |u| ≤ %s N·m; "
        "CPU per "
        "control step %s s\n",
        r.mpc->solves, r.mpc->unconstrained_solves, r.mpc->active_set_solves, r.mpc->iterations_per_constrained_solve(),
        r.mpc->max_iterations, r.mpc->unconverged, format_number(r.mpc->max_stationarity, 2).c_str(),
        format_number(r.mpc->max_complementarity, 2).c_str(), format_number(r.mpc->max_abs_command, 6).c_str(),
        format_number(*r.cpu_per_control_step_s, 3).c_str());
  if (!r.sim.completed) std::printf("failure: %s\n", r.sim.failure.c_str());
  if (!r.score.metrics) return;
  const auto& m = *r.score.metrics;
  std::printf("PI position %.5g, velocity %.5g; over the actuated joints %.5g, %.5g", m.all.position, m.all.velocity,
              m.subset.position, m.subset.velocity);
  std::printf(" (scored until %s s)\n", format_number(r.score.scored_duration).c_str());
  std::printf("%-14s %12s %12s %14s %14s %14s\n", "joint", "peak e (deg)", "end e (deg)", "peak ė (deg/s)",
              "end ė (deg/s)", "peak |u| (N·m)");
  for (size_t i = 0; i < m.joint_names.size(); ++i) {
    const bool end = r.score.reached_end;
    std::printf("%-14s %12.4f %12s %14.4f %14s %14.4g\n", m.joint_names[i].c_str(), m.peak_position_error_deg[i],
                end ? format_number(m.end_position_error_deg[i], 5).c_str() : "–", m.peak_velocity_error_deg_per_s[i],
                end ? format_number(m.end_velocity_error_deg_per_s[i], 5).c_str() : "–", m.peak_abs_torque[i]);
  }
}

// "1e-07" for γ = 1e-7: the name of a sweep row's files.
std::string gamma_stem(double gamma) {
  char b[32];
  std::snprintf(b, sizeof b, "gamma-%.6g", gamma);
  return b;
}

}  // namespace

Command add_simulate_command(CLI::App& root) {
  auto a = std::make_shared<SimArgs>();
  CLI::App* c = root.add_subcommand("simulate", "one closed-loop run of the nonlinear biped with an LQR controller");
  add_experiment_options(c, *a);
  c->add_option("--csv", a->csv, "write the trajectory as CSV to this file");
  c->add_option("--svg", a->svg, "write the error plots, the stick figure and the final pose into this directory");
  c->add_flag("--json", a->json_out, "print JSON");
  return {c, [a] {
            if (!a->csv.empty()) check_output_file(a->csv, "--csv");
            if (!a->svg.empty()) check_output_directory(a->svg, "--svg");
            if (!a->gait_file.empty()) check_input_file(a->gait_file, "--gait");  // before a model build
            resolve_model_source(a->model, a->model_file, a->model_lib);
            const ExperimentSpec spec = make_spec(*a);
            const ExperimentResult r = run_experiment(spec);
            if (!a->csv.empty()) write_file(a->csv, trajectory_csv(r));
            if (!a->svg.empty()) {
              report::OutputSet svgs(a->svg);
              write_run_svgs(r, svgs, "", a->variant);  // the subtitle names γ, the fault and the controller
              svgs.commit();
            }
            if (a->json_out)
              std::cout << summary_json(r).dump(2) << "\n";
            else
              print_summary(r);
            return 0;
          }};
}

Command add_sweep_command(CLI::App& root) {
  auto a = std::make_shared<SimArgs>();
  CLI::App* c =
      root.add_subcommand("sweep", "one closed-loop run per γ, with every option of simulate (thesis Fig. 19, 27)");
  add_list_option(c, "--gammas", a->gammas, "comma-separated γ values (R = γ I), each 1e-20 … 1e20")->required();
  add_experiment_options(c, *a, false);
  c->add_option("--csv", a->csv, "write each run's trajectory into this directory, as gamma-<γ>.csv");
  c->add_option("--svg", a->svg, "write each run's figures into this directory, under gamma-<γ>/");
  c->add_flag("--json", a->json_out, "print JSON");
  return {c, [a] {
            const std::vector<double> gammas = parse_list(a->gammas, "--gammas", kWeight);
            if (!a->csv.empty()) check_output_directory(a->csv, "--csv");
            if (!a->svg.empty()) check_output_directory(a->svg, "--svg");
            if (!a->gait_file.empty()) check_input_file(a->gait_file, "--gait");  // before a model build
            resolve_model_source(a->model, a->model_file, a->model_lib);
            std::vector<ExperimentSpec> specs;
            for (double g : gammas) {
              SimArgs b = *a;
              b.gamma = format_number(g, 17);
              specs.push_back(make_spec(b));
            }
            // Each directory is one set, put in place once every run has written its files into it.
            std::optional<report::OutputSet> csvs, svgs;
            if (!a->csv.empty()) csvs.emplace(a->csv);
            if (!a->svg.empty()) svgs.emplace(a->svg);
            json rows = json::array();
            if (!a->json_out)
              std::printf("%-10s %-32s %12s %12s %12s %12s\n", "gamma", "outcome", "PI pos", "PI vel", "PI pos act",
                          "PI vel act");
            for (const ExperimentSpec& spec : specs) {
              const ExperimentResult r = run_experiment(spec);
              const std::string stem = gamma_stem(spec.gamma);
              if (csvs) csvs->write(stem + ".csv", trajectory_csv(r));
              if (svgs) write_run_svgs(r, *svgs, stem + "/", a->variant);
              rows.push_back(summary_json(r));
              if (a->json_out) continue;
              if (r.score.metrics)
                std::printf("%-10.3g %-32s %12.5g %12.5g %12.5g %12.5g\n", spec.gamma, outcome(r).c_str(),
                            r.score.metrics->all.position, r.score.metrics->all.velocity,
                            r.score.metrics->subset.position, r.score.metrics->subset.velocity);
              else
                std::printf("%-10.3g %-32s\n", spec.gamma, outcome(r).c_str());
            }
            if (csvs) csvs->commit();
            if (svgs) svgs->commit();
            if (a->json_out) std::cout << json{{"rows", rows}}.dump(2) << "\n";
            return 0;
          }};
}

}  // namespace bipedlqr::cli
