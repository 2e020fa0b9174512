// bipedlqr walk: many steps, right and left single support phases with the touchdown between them
// (runtime/walk/walk.h), and with --poincare the fixed point and the Floquet multipliers of the
// step-to-step map (runtime/walk/poincare.h).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/cli_common.h"
#include "cli/experiment.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/report/output_set.h"
#include "runtime/report/run_plots.h"
#include "runtime/walk/walk_figures.h"
#include "runtime/walk/walk_json.h"

namespace bipedlqr::cli {

namespace {

struct WalkArgs : ExperimentArgs {
  int steps = 10;
  int fault_step = 1;
  std::string touchdown = "event", dsp = "impact", friction, min_step_fraction = "0.5", max_overrun = "0.5";
  std::string csv, svg;
  bool json_out = false, poincare = false;
};

WalkSpec make_walk_spec(WalkArgs a) {
  if (a.gait_file == "thesis") a.gait_file.clear();
  if (a.on_failure != "stop")
    throw InvalidArgument("--on-failure: a walk ends at its first failure (only 'stop' applies)");
  WalkSpec w;
  w.step = make_spec(a);
  if (find_variant(find_model(w.step.model), a.variant).kind != VariantKind::full && a.fault_step != 1)
    throw InvalidArgument("--fault-step: a passive variant is passive from the first step; use --fault");
  w.steps = a.steps;
  w.fault_step = a.fault_step - 1;
  if (a.fault_step != 1 && a.fault.empty())
    throw InvalidArgument("--fault-step: there is no --fault to place in step " + std::to_string(a.fault_step));
  if (a.fault_step != 1 && w.step.reduced)
    throw InvalidArgument(
        "--fault-step: --controller reduced leaves the joint's motor idle from the first step (its "
        "design has no input there), so the fault cannot wait for step " +
        std::to_string(a.fault_step) + "; switching controllers at the fault is not built yet");
  if (a.fault_step > a.steps)
    throw InvalidArgument("--fault-step: step " + std::to_string(a.fault_step) + " is beyond the walk's " +
                          std::to_string(a.steps) + " steps");
  w.touchdown = parse_touchdown_mode(a.touchdown, "--touchdown");
  w.dsp = parse_double_support_mode(a.dsp, "--dsp");
  if (!a.friction.empty()) w.friction = parse_number(a.friction, "--friction", kPositive);
  w.min_step_fraction = parse_number(a.min_step_fraction, "--min-step-fraction", {0, 1, true});
  if (!(w.min_step_fraction < 1))
    throw InvalidArgument("--min-step-fraction: must be below 1 (got " + a.min_step_fraction + ")");
  w.max_overrun = parse_number(a.max_overrun, "--max-overrun", {0, kMaxTouchdownOverrun});
  return w;
}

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

}  // namespace

Command add_walk_command(CLI::App& root) {
  auto a = std::make_shared<WalkArgs>();
  CLI::App* c = root.add_subcommand(
      "walk", "many steps: right and left SSPs with the touchdown between them; --poincare: is the walk stable?");
  add_experiment_options(c, *a);
  add_number_option(c, "--steps", a->steps, "steps to walk (1 … 1000)", {1, 1000})->capture_default_str();
  c->add_option("--touchdown", a->touchdown,
                "event (the swing foot's height crosses zero downwards) | time (the thesis' switch at t_f)")
      ->capture_default_str();
  c->add_option("--dsp", a->dsp,
                "impact (the rigid plastic impact map) | reset (the thesis: each step starts on its reference)")
      ->capture_default_str();
  add_number_option(c, "--friction", a->friction,
                    "friction coefficient μ of the stance foot: a step whose |F_t|/F_n exceeds it slips (default: no "
                    "slip check; the ratio is reported)");
  add_number_option(c, "--min-step-fraction", a->min_step_fraction,
                    "touchdown counts from this fraction of t_f on, in (0, 1) (scuffing before it is ignored)")
      ->capture_default_str();
  add_number_option(c, "--max-overrun", a->max_overrun,
                    "a step may last up to t_f·(1 + this) waiting for touchdown (event), 0 … 10")
      ->capture_default_str();
  add_number_option(c, "--fault-step", a->fault_step,
                    "the step (from 1) in which --fault happens; later steps keep the failed joint", {1, 1000})
      ->capture_default_str();
  c->add_flag("--poincare", a->poincare,
              "find the fixed point of the step-to-step map (Newton) and print its Floquet multipliers");
  c->add_option("--csv", a->csv, "write the walk's trajectory as CSV to this file");
  c->add_option("--svg", a->svg,
                "write the stick-figure strip, the animated walk and per-step error plots into this directory");
  c->add_flag("--json", a->json_out, "print JSON");
  return {
      c, [a] {
        if (!a->csv.empty()) check_output_file(a->csv, "--csv");
        if (!a->svg.empty()) check_output_directory(a->svg, "--svg");
        if (!a->gait_file.empty() && a->gait_file != "thesis") check_input_file(a->gait_file, "--gait");
        resolve_model_source(a->model, a->model_file, a->model_lib);
        const WalkSpec spec = make_walk_spec(*a);
        Walker walker(spec);
        const WalkResult w = walker.walk();
        std::optional<PoincareResult> p;
        if (a->poincare) {
          if (w.steps.empty() || !w.steps.front().touched_down || w.steps.front().failure_kind != WalkFailure::none) {
            p.emplace();
            p->residual = std::nan("");
            p->message = "not run: the walk's first step did not make a step (" + w.failure +
                         "), so there is no pre-impact state to start the search from";
          } else {
            const metrics::Trajectory& tr = w.steps.front().run.trajectory;
            p = analyze_poincare(spec, tr.state.row(tr.num_samples() - 1).transpose());
          }
        }
        const Model& model = find_model(spec.step.model);
        if (!a->csv.empty()) write_file(a->csv, walk_csv(model, w));
        if (!a->svg.empty()) {
          report::OutputSet svgs(a->svg);
          write_walk_figures(model, w, svgs);
          svgs.commit();
        }
        if (a->json_out) {
          nlohmann::json j = walk_json(w);
          if (p)
            j["poincare"] = poincare_json(*p), j["fixed_point_found"] = p->fixed_point_found,
            j["floquet_multipliers"] = j["poincare"]["floquet_multipliers"];
          std::cout << j.dump(2) << "\n";
        } else {
          print_walk(w, p);
        }
        return 0;
      }};
}

}  // namespace bipedlqr::cli
