// bipedlqr tune: NLopt search of the LQR weights (γ, Q, R) against the performance index over a
// list of scenarios, under torque (and damping) constraints.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cli/cli_common.h"
#include "cli/mpi_study.h"
#include "cli/tune_args.h"
#include "runtime/report/output_set.h"
#include "runtime/tune/start_result_json.h"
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

// What a run writes and prints: --out, --history, --svg, then the JSON or the text report.
void write_outputs(const TuneArgs& args, const TuneProblem& problem, const tune::TuneResult& r) {
  const TuneArgs* a = &args;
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
}

// `tune --mpi`: the starts handed out to the ranks (each runs its chunk of starts on its threads),
// assembled on rank 0 in start order: the result of one process. NLopt's population algorithms ask
// for their points one at a time (no batch of a generation to hand out): a start is the unit.
int run_tune_mpi(const TuneArgs& args) {
  require_mpi_build("tune");
#if BIPEDLQR_WITH_MPI
  distributed::MpiSession session;
  errors_left_to_root() = !session.root();
  TuneArgs a = args;
  std::optional<TuneProblem> problem;  // in place: the plan points into it
  tune::TunePlan plan;
  session.agree([&] {
    if (session.root()) {
      if (!a.out.empty()) check_output_directory(a.out, "--out");
      if (!a.history.empty()) check_output_file(a.history, "--history");
      if (!a.svg.empty()) check_output_file(a.svg, "--svg");
    }
    resolve_model_source(a.model, a.model_file, a.model_lib);
    problem.emplace(make_tune_problem(a));
    plan = tune::plan_tuning(problem->scenarios, problem->space, problem->objective, problem->options);
  });
  const int threads = rank_threads(a.threads, session);
  const int starts = problem->options.starts;
  distributed::FarmOptions farm;
  farm.begin = 0, farm.end = starts;
  // As many starts as a rank has threads, or fewer, so that every rank gets some.
  farm.chunk = std::max(1, std::min(threads, starts / session.size()));
  farm.run = [&](int b, int e) {
    std::vector<tune::StartResult> done(static_cast<std::size_t>(e - b));
    std::vector<std::exception_ptr> errors(done.size());
    std::vector<std::thread> pool;
    std::atomic<int> next{b};
    const auto worker = [&] {
      for (int s = next++; s < e; s = next++) try {
          done[static_cast<std::size_t>(s - b)] = tune::run_tuning_start(plan, s);
        } catch (...) {
          errors[static_cast<std::size_t>(s - b)] = std::current_exception();
        }
    };
    for (int t = 1; t < std::min(threads, e - b); ++t) pool.emplace_back(worker);
    worker();
    for (std::thread& t : pool) t.join();
    nlohmann::json out = nlohmann::json::array();
    for (std::size_t k = 0; k < done.size(); ++k) {
      if (errors[k]) std::rethrow_exception(errors[k]);
      out.push_back(tune::start_result_json(done[k]));
    }
    return out.dump();
  };
  std::vector<tune::StartResult> results;
  farm.on_result = [&](int, int, int, std::string&& text) {
    for (const nlohmann::json& j : nlohmann::json::parse(text))
      results.push_back(tune::start_result_from_json(j, plan));
    return true;
  };
  if (!a.quiet) farm.progress = farm_progress_printer("tune", "starts", session.size());
  g_interrupted = false;
  farm.stop = &g_interrupted;
  const auto previous = session.root() ? std::signal(SIGINT, on_sigint) : SIG_DFL;
  const distributed::FarmReport report = distributed::run_farm(session, farm);
  if (!session.root()) return 0;
  std::signal(SIGINT, previous);
  if (!a.quiet) print_farm_report("tune", report);
  if (report.interrupted) {
    // Not the best point so far, as without MPI: the other ranks' starts are not waited for, and a
    // result needs every start.
    std::fprintf(stderr, "tune: interrupted after %d of %d starts; no result (every start is needed)\n",
                 static_cast<int>(results.size()), starts);
    session.abandon();
    return kExitInterrupted;
  }
  const tune::TuneResult r = tune::assemble_tuning(plan, std::move(results));
  write_outputs(a, *problem, r);
  std::cout.flush();
  return 0;
#else
  (void)args;
  return 2;
#endif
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
  auto mpi = std::make_shared<bool>(false);
  add_mpi_flag(c, *mpi);
  return {c, [a, mpi] {
            if (*mpi) return run_tune_mpi(*a);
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

            write_outputs(*a, problem, r);
            std::cout.flush();
            // Restored only now: a Ctrl-C while the results are written must not cut them short.
            std::signal(SIGINT, previous);
            return r.stopped ? kExitInterrupted : 0;
          }};
}

}  // namespace bipedlqr::cli
