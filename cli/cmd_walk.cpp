// bipedlqr walk: many steps, right and left single support phases with the touchdown between them
// (runtime/walk/walk.h), and with --poincare the fixed point and the Floquet multipliers of the
// step-to-step map (runtime/walk/poincare.h).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/cli_common.h"
#include "cli/walk_args.h"
#include "runtime/common/format.h"
#include "runtime/report/output_set.h"
#include "runtime/report/run_plots.h"
#include "runtime/walk/walk_figures.h"

namespace bipedlqr::cli {

namespace {

// "1 step", "3 steps".
std::string count(int n, const std::string& noun) { return std::to_string(n) + " " + noun + (n == 1 ? "" : "s"); }

void print_walk(const WalkResult& w, const std::optional<PoincareResult>& p) {
  const WalkSpec& s = w.spec;
  std::printf("walk of %s from %s, %d steps, gamma = %s, t_f = %s s, touchdown %s, dsp %s%s: ", s.step.model.c_str(),
              s.step.phase.c_str(), s.steps, format_number(s.step.gamma, 6).c_str(), format_number(s.step.ssp).c_str(),
              to_string(s.touchdown), to_string(s.dsp), s.step.ground ? ", compliant ground" : "");
  if (w.completed)
    std::printf("completed");
  else
    std::printf("failed after %s", count(w.steps_completed, "step").c_str());
  std::printf(" (%s, %.2f ms)\n", count(w.designs, "design").c_str(), w.wall_time_s * 1e3);
  if (!w.completed) std::printf("failure: %s\n", w.failure.c_str());
  std::printf("%4s %-10s %9s %9s %9s %9s %11s %11s %9s %8s %8s %12s\n", "step", "phase", "T (s)", "len (m)",
              "td err(m)", "ΔE (J)", "PI pos", "PI vel", "min Fn(N)", "max μ", "hip (m)", "below (mm)");
  for (std::size_t k = 0; k < w.steps.size(); ++k) {
    const WalkStep& st = w.steps[k];
    const bool tr = static_cast<int>(k) < w.steps_completed;
    std::printf("%4zu %-10s %9.4f %9s %9s %9s %11s %11s %9.2f %8.3f %8.4f %12s\n", k + 1, st.phase.c_str(), st.duration,
                st.touched_down ? format_number(st.step_length, 4).c_str() : "–",
                st.touched_down ? format_number(st.touchdown_error, 3).c_str() : "–",
                tr ? format_number(st.kinetic_energy_before - st.kinetic_energy_after, 4).c_str() : "–",
                st.pi ? format_number(st.pi->position, 5).c_str() : "–",
                st.pi ? format_number(st.pi->velocity, 5).c_str() : "–", st.min_normal_force, st.max_friction_ratio,
                st.hip_progress,
                st.deepest_penetration ? format_number(st.deepest_penetration->depth * 1e3, 3).c_str() : "–");
  }
  for (std::size_t k = 0; k < w.steps.size(); ++k)
    if (const auto& d = w.steps[k].deepest_penetration)
      std::printf("step %zu: %s %.2f mm below the ground at %.4f s of the step\n", k + 1, d->point.c_str(),
                  d->depth * 1e3, w.steps[k].deepest_penetration_time);
  if (!p) return;
  std::printf("Poincaré map over %d step%s: ", p->map_steps, p->map_steps == 1 ? "" : "s");
  if (p->fixed_point_found)
    std::printf("fixed point found in %s (‖P(x) − x‖∞ = %.2e, %s, %.2f s)\n",
                count(p->iterations, "Newton iteration").c_str(), p->residual,
                count(p->map_evaluations, "map evaluation").c_str(), p->wall_time_s);
  else
    std::printf("no fixed point: %s (%.2f s)\n", p->message.c_str(), p->wall_time_s);
  if (!p->message.empty() && p->fixed_point_found) std::printf("note: %s\n", p->message.c_str());
  if (p->multipliers.empty()) return;
  std::printf("Floquet multipliers (|λ|):");
  for (const auto& l : p->multipliers)
    std::printf(" %s%s%s%si (%.4g)", l.real() < 0 ? "−" : "", format_number(std::abs(l.real()), 4).c_str(),
                l.imag() < 0 ? "−" : "+", format_number(std::abs(l.imag()), 4).c_str(), std::abs(l));
  std::printf("\nspectral radius %.4g: %s\n", p->spectral_radius,
              p->stable ? "the periodic walk is locally exponentially stable"
                        : (p->fixed_point_found ? "the periodic walk is not stable" : "no periodic walk"));
}

void print_fault_walk(const FaultWalkSpec& s, const FaultWalkResult& r) {
  std::printf("fault tolerance: strategy %s, detection %s", to_string(s.strategy),
              s.detection.kind == DetectionKind::delay ? ("delay " + format_number(s.detection.delay) + " s").c_str()
                                                       : "by the momentum observer");
  if (s.detection.noise_q > 0 || s.detection.noise_qd > 0)
    std::printf(", sensor noise %s rad, %s rad/s", format_number(s.detection.noise_q, 3).c_str(),
                format_number(s.detection.noise_qd, 3).c_str());
  std::printf(", nominal controller %s\n", to_string(s.walk.step.controller_kind));
  for (const PlantEvent& e : r.plant_events) std::printf("  %9.4f s  plant: %s\n", e.time, e.what.c_str());
  for (const DetectedFault& d : r.detections)
    std::printf("  %9.4f s  detected: %s:%s\n", d.time, to_string(d.kind), d.joint.c_str());
  for (const ModeChange& m : r.modes)
    std::printf("  %9.4f s  mode %s (%s): %s\n", m.time, m.mode.c_str(), m.cause.c_str(), m.controller.c_str());
  if (r.detection_latency)
    std::printf("detection latency %.1f ms, %s; ", *r.detection_latency * 1e3,
                r.detected_correctly ? "classified correctly" : "misclassified");
  else if (r.fault_time)
    std::printf("the fault was not detected; ");
  std::printf("false alarms %d\n", r.false_alarms);
  for (const std::string& f : r.faults_not_reached) std::printf("not reached: %s\n", f.c_str());
  if (const auto& m = r.walk.mpc)
    std::printf("MPC: %ld solves while in control, %ld unconverged, largest |u| %s N·m\n", m->solves, m->unconverged,
                format_number(m->max_abs_command, 4).c_str());
}

}  // namespace

Command add_walk_command(CLI::App& root) {
  auto a = std::make_shared<WalkArgs>();
  CLI::App* c = root.add_subcommand(
      "walk", "many steps: right and left SSPs with the touchdown between them; --poincare: is the walk stable?");
  add_walk_command_options(c, *a);
  c->add_option("--csv", a->csv, "write the walk's trajectory as CSV to this file");
  c->add_option("--svg", a->svg,
                "write the stick-figure strip, the animated walk and per-step error plots into this directory");
  c->add_flag("--json", a->json_out, "print JSON");
  return {c, [a] {
            if (!a->csv.empty()) check_output_file(a->csv, "--csv");
            if (!a->svg.empty()) check_output_directory(a->svg, "--svg");
            if (!a->gait_file.empty() && a->gait_file != "thesis") check_input_file(a->gait_file, "--gait");
            resolve_model_source(a->model, a->model_file, a->model_lib);
            const WalkRun run = run_walk(*a);
            const WalkResult& w = run.walk();
            const Model& model = find_model(w.spec.step.model);
            if (!a->csv.empty()) write_file(a->csv, walk_csv(model, w));
            if (!a->svg.empty()) {
              report::OutputSet svgs(a->svg);
              write_walk_figures(model, w, svgs);
              svgs.commit();
            }
            if (a->json_out)
              std::cout << walk_run_json(run).dump(2) << "\n";
            else if (run.fault)
              print_walk(w, std::nullopt), print_fault_walk(*run.fault_spec, *run.fault);
            else
              print_walk(w, run.poincare);
            return 0;
          }};
}

}  // namespace bipedlqr::cli
