// bipedlqr faults: the fault study (runtime/fault/fault_study.h) — seeded random fault scenarios in
// a walk, each walked with every strategy, summarized per strategy and per (joint, type), with a
// heat map per strategy.
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/cli_common.h"
#include "cli/faults_args.h"
#include "runtime/common/format.h"
#include "runtime/fault/fault_study.h"
#include "runtime/report/output_set.h"

namespace bipedlqr::cli {

namespace {

std::string number_or_dash(const nlohmann::json& v, int digits) {
  return v.is_null() ? "–" : format_number(v.get<double>(), digits);
}

void print_study(const FaultStudyResult& r) {
  const nlohmann::json j = fault_study_json(r);
  std::printf(
      "fault study of %s: %d scenarios (seed %llu), %d steps each, faults on %zu joints, nominal controller %s, %s\n",
      r.options.walk.walk.step.model.c_str(), j["scenarios"].get<int>(),
      static_cast<unsigned long long>(r.options.seed), r.options.walk.walk.steps, r.joints.size(),
      to_string(r.options.walk.walk.step.controller_kind),
      r.threads == 1 ? "1 thread" : (std::to_string(r.threads) + " threads").c_str());
  std::printf("%-14s %8s %9s %11s %11s %10s %10s %9s %11s %6s\n", "strategy", "walks ok", "steps ok", "mean PI pos",
              "worst PI", "mean td(m)", "peak τ(N·m)", "detected", "latency(ms)", "false");
  for (const auto& s : j["strategies"])
    std::printf("%-14s %8d %9d %11s %11s %10s %10s %5d/%-3d %11s %6d\n", s["name"].get<std::string>().c_str(),
                s["walks_completed"].get<int>(), s["steps_completed"].get<int>(),
                number_or_dash(s["mean_pi_position"], 5).c_str(), number_or_dash(s["worst_pi_position"], 5).c_str(),
                number_or_dash(s["mean_touchdown_error_m"], 3).c_str(), number_or_dash(s["peak_torque_nm"], 4).c_str(),
                s["faults_detected"].get<int>(), s["faults_reached"].get<int>(),
                s["mean_detection_latency_s"].is_null()
                    ? "–"
                    : format_number(1e3 * s["mean_detection_latency_s"].get<double>(), 3).c_str(),
                s["false_alarms"].get<int>());
  std::printf("walks completed by fault (of scenarios with that fault):\n%-20s", "fault");
  for (const auto& s : j["strategies"]) std::printf(" %14s", s["name"].get<std::string>().c_str());
  std::printf("\n");
  const auto& first = j["strategies"][0]["by_fault"];
  for (std::size_t b = 0; b < first.size(); ++b) {
    std::printf("%-20s", (first[b]["joint"].get<std::string>() + " " + first[b]["kind"].get<std::string>()).c_str());
    for (const auto& s : j["strategies"])
      std::printf(" %14s", (std::to_string(s["by_fault"][b]["walks_completed"].get<int>()) + "/" +
                            std::to_string(s["by_fault"][b]["walks"].get<int>()))
                               .c_str());
    std::printf("\n");
  }
  for (const MjlsReport& m : r.mjls)
    std::printf("MJLS %s at t = %s s%s: %zu modes, %d sweeps, largest coupled residual %.2e\n", m.phase.c_str(),
                format_number(m.at).c_str(), m.brakes ? " (with brakes)" : "", m.modes.size(), m.iterations,
                m.max_residual);
  const double busy = r.design_s + r.simulate_s + r.detect_s;
  std::printf(
      "%.2f s (%.0f scenarios/s, %zu walks); of the walks' time: design %.1f %%, simulation %.1f %%, "
      "detection %.1f %%\n",
      r.wall_s, static_cast<double>(r.scenarios.size()) / r.wall_s, r.scenarios.size() * r.options.strategies.size(),
      busy > 0 ? 100 * r.design_s / busy : 0.0, busy > 0 ? 100 * r.simulate_s / busy : 0.0,
      busy > 0 ? 100 * r.detect_s / busy : 0.0);
}

}  // namespace

Command add_faults_command(CLI::App& root) {
  auto a = std::make_shared<FaultsArgs>();
  CLI::App* c = root.add_subcommand(
      "faults",
      "fault study: seeded random faults in a walk, each walked with every strategy (detection, switching, "
      "MJLS, brakes)");
  add_faults_options(c, *a);
  c->add_option("--svg", a->svg, "write a heat map per strategy (walks completed by joint × fault time) here");
  c->add_flag("--json", a->json_out, "print JSON (no timings: the same for every thread count)");
  return {c, [a] {
            if (!a->svg.empty()) check_output_directory(a->svg, "--svg");
            if (!a->gait_file.empty() && a->gait_file != "thesis") check_input_file(a->gait_file, "--gait");
            resolve_model_source(a->model, a->model_file, a->model_lib);
            const FaultStudyOptions o = make_fault_study_options(*a);
            const FaultStudyResult r = run_fault_study(o);
            if (!a->svg.empty()) {
              report::OutputSet svgs(a->svg);
              for (std::size_t s = 0; s < o.strategies.size(); ++s)
                svgs.write("success_" + file_stem(o.strategies[s]) + ".svg", fault_heat_map_svg(r, s));
              svgs.commit();
            }
            if (a->json_out)
              std::cout << fault_study_json(r).dump(2) << "\n";
            else
              print_study(r);
            return 0;
          }};
}

}  // namespace bipedlqr::cli
