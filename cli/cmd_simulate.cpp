// bipedlqr simulate | sweep: one closed-loop run of a variant, or one row per γ.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli/cli_common.h"
#include "cli/experiment.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"

namespace bipedlqr::cli {

namespace {

struct SimArgs : ExperimentArgs {
  std::string csv, svg, gammas;
  bool json_out = false;
};

void add_options(CLI::App* c, SimArgs& a, bool sweep) {
  c->add_option("--model", a.model, "model name")->capture_default_str();
  c->add_option("--variant", a.variant,
                "plant variant: a phase (right_ssp), or <phase>_free_<joint> / <phase>_locked_<joint> "
                "for a joint that is passive from t = 0")
      ->capture_default_str();
  if (sweep)
    c->add_option("--gammas", a.gammas, "comma-separated γ values")->required();
  else
    c->add_option("--gamma", a.gamma, "R = γ I")->capture_default_str();
  c->add_option("--ssp", a.ssp, "SSP duration t_f, s")->capture_default_str();
  c->add_option("--step", a.step, "regulator step Δ, s")->capture_default_str();
  c->add_option("--reference", a.reference, "interpolated | held | polynomial")->capture_default_str();
  c->add_option("--operating-torque", a.torque, "inverse-dynamics | gravity | zero | thesis")->capture_default_str();
  c->add_option("--controller", a.controller, "full (designed on the full-order model) | reduced (free variants)")
      ->capture_default_str();
  c->add_option("--schedule", a.schedule, "comma-separated linearization times; each controller acts from its time")
      ->capture_default_str();
  c->add_option("--fault", a.fault, "free:<joint>@<t> or locked:<joint>@<t>: the joint's actuator fails at t");
  c->add_flag("--feedforward", a.feedforward, "add the operating torque u* to K(r − x)");
  c->add_option("--torque-limit", a.torque_limit, "actuator saturation |u| ≤ limit, N·m (0: none)");
  c->add_option("--integrator", a.integrator, "rodas | bdf | dopri5 | rk4")->capture_default_str();
  if (!sweep) {
    c->add_option("--csv", a.csv, "write the trajectory as CSV");
    c->add_option("--svg", a.svg, "write error plots, the stick figure and the final pose into this directory");
  }
  c->add_flag("--json", a.json_out, "print JSON");
}

void print_summary(const ExperimentResult& r) {
  std::printf("%s, gamma = %g, t_f = %g s: %s", r.spec.phase.c_str(), r.spec.gamma, r.spec.ssp,
              r.sim.completed ? "completed"
                              : ("FAILED at " + std::to_string(r.sim.failed_at) + " s: " + r.sim.failure).c_str());
  std::printf(" (%ld steps, %.2f ms)\n", r.sim.steps, r.sim.wall_time_s * 1e3);
  if (!r.score.metrics) return;
  const auto& m = *r.score.metrics;
  std::printf("PI position %.5g, velocity %.5g; over the actuated joints %.5g, %.5g\n", m.all.position, m.all.velocity,
              m.subset.position, m.subset.velocity);
  std::printf("%-14s %12s %12s %14s %14s %12s\n", "joint", "peak e (deg)", "end e (deg)", "peak ė (deg/s)",
              "end ė (deg/s)", "peak |u|");
  for (size_t i = 0; i < m.joint_names.size(); ++i)
    std::printf("%-14s %12.4f %12.4f %14.4f %14.4f %12.4g\n", m.joint_names[i].c_str(), m.peak_position_error_deg[i],
                m.end_position_error_deg[i], m.peak_velocity_error_deg_per_s[i], m.end_velocity_error_deg_per_s[i],
                m.peak_abs_torque[i]);
}

}  // namespace

Command add_simulate_command(CLI::App& root) {
  auto a = std::make_shared<SimArgs>();
  CLI::App* c = root.add_subcommand("simulate", "one closed-loop run of the nonlinear biped with an LQR controller");
  add_options(c, *a, false);
  return {c, [a] {
            ExperimentResult r = run_experiment(make_spec(*a));
            if (!a->csv.empty()) write_file(a->csv, trajectory_csv(r));
            if (!a->svg.empty()) {
              std::filesystem::create_directories(a->svg);
              write_file(a->svg + "/errors.svg",
                         error_plot_svg(r, a->variant + ", gamma " + format_number(a->gamma, 6)));
              auto [seq, pose] = stick_svgs(r, a->variant);
              write_file(a->svg + "/stick_sequence.svg", seq);
              write_file(a->svg + "/final_pose.svg", pose);
            }
            if (a->json_out)
              std::cout << summary_json(r).dump(2) << "\n";
            else
              print_summary(r);
          }};
}

Command add_sweep_command(CLI::App& root) {
  auto a = std::make_shared<SimArgs>();
  CLI::App* c = root.add_subcommand("sweep", "one closed-loop run per γ (the thesis' Fig. 19, 27, 33)");
  add_options(c, *a, true);
  return {c, [a] {
            std::vector<double> gammas = parse_list(a->gammas, "--gammas");
            for (double g : gammas)
              if (!(g > 0)) throw InvalidArgument("--gammas: γ must be positive (got " + format_number(g, 6) + ")");
            json rows = json::array();
            if (!a->json_out)
              std::printf("%-10s %-22s %12s %12s %12s %12s\n", "gamma", "outcome", "PI pos", "PI vel", "PI pos act",
                          "PI vel act");
            for (double g : gammas) {
              SimArgs b = *a;
              b.gamma = g;
              ExperimentResult r = run_experiment(make_spec(b));
              json s = summary_json(r);
              s["gamma"] = g;
              rows.push_back(s);
              if (a->json_out) continue;
              std::string outc =
                  r.sim.completed ? "completed" : "failed at " + std::to_string(r.sim.failed_at).substr(0, 5) + " s";
              if (r.score.metrics)
                std::printf("%-10.3g %-22s %12.5g %12.5g %12.5g %12.5g\n", g, outc.c_str(),
                            r.score.metrics->all.position, r.score.metrics->all.velocity,
                            r.score.metrics->subset.position, r.score.metrics->subset.velocity);
              else
                std::printf("%-10.3g %-22s\n", g, outc.c_str());
            }
            if (a->json_out) std::cout << json{{"rows", rows}}.dump(2) << "\n";
          }};
}

}  // namespace bipedlqr::cli
