// bipedlqr tune: NLopt search of the LQR weights (γ, Q, R) against the performance index over a
// list of scenarios, under torque (and damping) constraints.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <string>

#include "cli/cli_common.h"
#include "cli/tune_args.h"
#include "runtime/report/output_set.h"
#include "runtime/tune/tune_report.h"
#include "runtime/tune/tuner.h"

namespace bipedlqr::cli {

namespace {

std::atomic<bool> g_interrupted{false};

extern "C" void on_sigint(int) {
  g_interrupted.store(true);
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process
}

void print_outcomes(const char* title, const tune::Evaluation& e) {
  std::printf("%s: objective %.6g\n", title, e.objective);
  for (const tune::ScenarioOutcome& s : e.scenarios) {
    std::string peaks;
    for (const auto& [j, u] : s.peak_torque) {
      char b[64];
      std::snprintf(b, sizeof b, " %s %.4g", j.c_str(), u);
      peaks += b;
    }
    std::printf("  %-28s %-11s PI position %10.5g  velocity %10.5g  peak |u| N·m:%s\n", s.label.c_str(),
                s.status.c_str(), s.pi_position, s.pi_velocity, peaks.c_str());
    if (!s.failure.empty()) std::printf("  %-28s %s\n", "", s.failure.c_str());
  }
}

void print_result(const tune::TuneResult& r) {
  std::printf("tune: %s over %zu parameters and %zu scenario(s): %ld evaluations in %.2f s\n", r.algorithm.c_str(),
              r.parameter_names.size(), r.best.scenarios.size(), r.evaluations, r.wall_time_s);
  std::printf("result: %s (%s)\n", r.result.c_str(), r.message.c_str());
  if (!r.constraint_names.empty() && !r.feasible)
    std::printf("no point satisfying the constraints was found; the least infeasible one is reported\n");
  print_outcomes("start", r.start);
  print_outcomes("best", r.best);
  for (const tune::ScenarioOutcome& s : r.best.scenarios)
    if (s.status != "completed")
      std::printf(
          "warning: at the best point scenario %s does not complete (%s): raise --max-evals, try --starts or "
          "a global algorithm, or relax the constraints\n",
          s.label.c_str(), s.status.c_str());
  std::printf("best weights (log10):");
  for (std::size_t i = 0; i < r.parameter_names.size(); ++i)
    std::printf(" %s=%.4f", r.parameter_names[i].c_str(), r.x_best[i]);
  std::printf("\ngamma = %.6g\n", r.weights_best.gamma);
  for (std::size_t i = 0; i < r.constraint_names.size(); ++i)
    std::printf("constraint %s = %.4g (≤ 0 when satisfied)\n", r.constraint_names[i].c_str(), r.best.constraints[i]);
  if (!r.best.scenarios.empty() && r.best.scenarios[0].K.size()) {
    const tune::ScenarioOutcome& s0 = r.best.scenarios[0];
    print_matrix("K of " + s0.label + " (u = K (r − x))", s0.K, s0.input_names, s0.state_names);
  }
}

}  // namespace

Command add_tune_command(CLI::App& root) {
  auto a = std::make_shared<TuneArgs>();
  CLI::App* c = root.add_subcommand("tune", "NLopt search of the LQR weights against the performance index");
  add_tune_options(c, *a);
  add_number_option(c, "--progress-every", a->progress_every, "a progress line on stderr every N evaluations", {1})
      ->capture_default_str();
  c->add_flag("--quiet", a->quiet, "no progress lines");
  c->add_flag("--json", a->json_out, "print the result as JSON");
  c->add_option("--history", a->history, "write every evaluation as CSV");
  c->add_option("--svg", a->svg, "write the convergence plot");
  c->add_option("--out", a->out, "write tune.json, history.csv and convergence.svg into this directory");
  return {c, [a] {
            if (!a->out.empty()) check_output_directory(a->out, "--out");
            if (!a->history.empty()) check_output_file(a->history, "--history");
            if (!a->svg.empty()) check_output_file(a->svg, "--svg");
            resolve_model_source(a->model, a->model_file, a->model_lib);
            TuneProblem problem = make_tune_problem(*a);
            tune::TuneOptions& to = problem.options;
            const bool tty = isatty(STDERR_FILENO);
            if (!a->quiet) {
              const long every = a->progress_every;
              to.progress = [every, tty](const tune::Progress& p) {
                if (p.evaluations % every != 0 && p.evaluations != p.budget) return;
                const int width = 20;
                const int filled =
                    p.budget > 0 ? static_cast<int>(width * std::min(1.0, double(p.evaluations) / p.budget)) : 0;
                std::fprintf(stderr, "%stune: %5ld/%ld evaluations [%s%s] best %.6g%s, gamma %.3g, %.1f s%s",
                             tty ? "\r" : "", p.evaluations, p.budget, std::string(filled, '#').c_str(),
                             std::string(width - filled, '.').c_str(), p.best_objective,
                             p.best_feasible ? "" : " (infeasible)", p.best_gamma, p.elapsed_s, tty ? "" : "\n");
                std::fflush(stderr);
              };
            }
            to.stop = &g_interrupted;
            g_interrupted = false;
            auto previous = std::signal(SIGINT, on_sigint);
            tune::TuneResult r;
            try {
              r = tune::tune_weights(problem.scenarios, problem.space, problem.objective, to);
            } catch (...) {
              std::signal(SIGINT, previous);
              if (!a->quiet && tty) std::fprintf(stderr, "\n");
              throw;
            }
            if (!a->quiet && tty) std::fprintf(stderr, "\n");
            if (r.stopped) std::fprintf(stderr, "tune: interrupted; reporting the best point so far\n");

            const nlohmann::json doc = tune_json(*a, problem, r);
            const std::string title = r.algorithm + ", " + std::to_string(r.evaluations) + " evaluations";
            const std::string history = tune::history_csv(r), convergence = tune::convergence_svg(r, title);
            if (!a->out.empty()) {
              report::OutputSet files(a->out);
              files.write("tune.json", doc.dump(2) + "\n");
              files.write("history.csv", history);
              files.write("convergence.svg", convergence);
              files.commit();
            }
            if (!a->history.empty()) write_file(a->history, history);
            if (!a->svg.empty()) write_file(a->svg, convergence);
            if (a->json_out)
              std::cout << doc.dump(2) << "\n";
            else
              print_result(r);
            std::cout.flush();
            // Restored only now: a Ctrl-C while the results are written must not cut them short.
            std::signal(SIGINT, previous);
            return r.stopped ? kExitInterrupted : 0;
          }};
}

}  // namespace bipedlqr::cli
