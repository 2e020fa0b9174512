// bipedlqr tune: NLopt search of the LQR weights (γ, Q, R) against the performance index over a
// list of scenarios, under torque (and damping) constraints. `tune --shard i/N --shard-out FILE`
// runs a block of the starts only and writes their results; `merge FILE…` assembles the run.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cli/cli_common.h"
#include "cli/mpi_study.h"
#include "cli/shard_files.h"
#include "cli/tune_args.h"
#include "runtime/common/error.h"
#include "runtime/common/shard_range.h"
#include "runtime/model/model_registry.h"
#include "runtime/report/output_set.h"
#include "runtime/tune/start_result_json.h"
#include "runtime/tune/tune_report.h"
#include "runtime/tune/tuner.h"

#if BIPEDLQR_WITH_MPI
#include "runtime/distributed/farm_rounds.h"
#endif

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

// The progress line on stderr every `every` evaluations (and at the last), redrawn on a terminal.
std::function<void(const tune::Progress&)> progress_printer(long every, bool tty) {
  return [every, tty](const tune::Progress& p) {
    if (p.evaluations % every != 0 && p.evaluations != p.budget) return;
    const int width = 20;
    const int filled = p.budget > 0 ? static_cast<int>(width * std::min(1.0, double(p.evaluations) / p.budget)) : 0;
    std::fprintf(stderr, "%stune: %5ld/%ld evaluations [%s%s] best %.6g%s, gamma %.3g, %.1f s%s", tty ? "\r" : "",
                 p.evaluations, p.budget, std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(),
                 p.best_objective, p.best_feasible ? "" : " (infeasible)", p.best_gamma, p.elapsed_s, tty ? "" : "\n");
    std::fflush(stderr);
  };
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

// Starts [begin, end) of a plan on `threads` threads (at least 1), in start order; `on_done` (may be
// empty) is called under a lock as each ends. Rethrows the first error (by start) of a start.
std::vector<tune::StartResult> run_starts(const tune::TunePlan& plan, int begin, int end, int threads,
                                          const std::function<void(const tune::StartResult&)>& on_done = {}) {
  std::vector<tune::StartResult> done(static_cast<std::size_t>(end - begin));
  std::vector<std::exception_ptr> errors(done.size());
  std::vector<std::thread> pool;
  std::atomic<int> next{begin};
  std::mutex mu;
  const auto worker = [&] {
    for (int s = next++; s < end; s = next++) try {
        tune::StartResult& r = done[static_cast<std::size_t>(s - begin)];
        r = tune::run_tuning_start(plan, s);
        if (on_done) {
          const std::lock_guard<std::mutex> lock(mu);
          on_done(r);
        }
      } catch (...) {
        errors[static_cast<std::size_t>(s - begin)] = std::current_exception();
      }
  };
  // DE's starts one after another: its threads evaluate each start's generations.
  const int outer = tune::evaluates_in_generations(*plan.options) ? 1 : threads;
  for (int t = 1; t < std::min(outer, end - begin); ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  return done;
}

#if BIPEDLQR_WITH_MPI
// A generation's points as bytes, the same bits on every rank: count, dimension, the doubles.
std::string points_bytes(const std::vector<std::vector<double>>& points) {
  const std::int64_t size[2] = {static_cast<std::int64_t>(points.size()),
                                points.empty() ? 0 : static_cast<std::int64_t>(points[0].size())};
  std::string bytes(reinterpret_cast<const char*>(size), sizeof size);
  for (const std::vector<double>& x : points) bytes.append(reinterpret_cast<const char*>(x.data()), x.size() * 8);
  return bytes;
}

std::vector<std::vector<double>> points_of_bytes(const std::string& bytes) {
  std::int64_t size[2] = {0, 0};
  if (bytes.size() >= sizeof size) std::memcpy(size, bytes.data(), sizeof size);
  if (size[0] < 0 || size[1] < 0 || bytes.size() != sizeof size + static_cast<std::size_t>(size[0] * size[1]) * 8)
    throw std::runtime_error("tune --mpi: a generation's points arrived damaged");
  std::vector<std::vector<double>> points(static_cast<std::size_t>(size[0]),
                                          std::vector<double>(static_cast<std::size_t>(size[1])));
  const char* p = bytes.data() + sizeof size;
  for (std::vector<double>& x : points) {
    std::memcpy(x.data(), p, x.size() * 8);
    p += x.size() * 8;
  }
  return points;
}

// Points [b, e) evaluated on the threads, as the exact JSON of their evaluations.
std::string evaluations_text(const tune::TunePlan& plan, const std::vector<std::vector<double>>& points, int b, int e,
                             int threads) {
  const std::vector<std::vector<double>> part(points.begin() + b, points.begin() + e);
  nlohmann::json out = nlohmann::json::array();
  for (const tune::Evaluation& ev : tune::evaluate_batch(plan, part, threads)) out.push_back(tune::evaluation_json(ev));
  return out.dump();
}

// `tune --mpi` with DE: rank 0 runs the starts one after another and hands each generation's points
// out to the ranks (farm_rounds: about four chunks per rank); the other ranks only evaluate. The
// evaluations come back to the bit and in point order, so the run is the one of a single process.
int run_tune_generations_mpi(distributed::MpiSession& session, const TuneArgs& a, TuneProblem& problem,
                             const tune::TunePlan& plan, int threads) {
  if (!session.root()) {
    distributed::serve_farm_rounds(session, [&](const std::string& input) {
      auto points = std::make_shared<const std::vector<std::vector<double>>>(points_of_bytes(input));
      return [&plan, points, threads](int b, int e) { return evaluations_text(plan, *points, b, e, threads); };
    });
    return 0;
  }
  distributed::FarmReport total;
  total.chunks_by_rank.assign(static_cast<std::size_t>(session.size()), 0);
  bool interrupted = false;  // a round ended on the stop: the other ranks are still in it
  // However rank 0 leaves (an error, an output it cannot write): the other ranks are told there are
  // no more rounds, or — still in an interrupted one — left to mpirun (MPI_Finalize would wait for them).
  struct EndRounds {
    distributed::MpiSession& session;
    const bool& interrupted;
    ~EndRounds() {
      if (interrupted)
        session.abandon();
      else
        distributed::end_farm_rounds(session);
    }
  } const end_rounds{session, interrupted};
  const tune::BatchEvaluator evaluate = [&](const std::vector<std::vector<double>>& points) {
    std::vector<tune::Evaluation> out;
    if (interrupted) return out;
    const int n = static_cast<int>(points.size());
    distributed::FarmOptions farm;
    farm.begin = 0, farm.end = n;
    // About four chunks per rank and generation, each a multiple of the rank's threads: few enough
    // that a chunk's fixed cost (messages, a thread, the JSON) is small beside its evaluations, enough
    // that a slow rank takes fewer.
    const int quarter = (n + 4 * session.size() - 1) / (4 * session.size());
    farm.chunk = threads * std::max(1, (quarter + threads - 1) / threads);
    farm.run = [&](int b, int e) { return evaluations_text(plan, points, b, e, threads); };
    farm.on_result = [&](int, int, int, std::string&& text) {
      for (const nlohmann::json& j : nlohmann::json::parse(text)) out.push_back(tune::evaluation_from_json(j, plan));
      return true;
    };
    farm.stop = &g_interrupted;
    const distributed::FarmReport r = distributed::run_farm_round(session, points_bytes(points), farm);
    for (std::size_t k = 0; k < r.chunks_by_rank.size(); ++k) total.chunks_by_rank[k] += r.chunks_by_rank[k];
    total.chunks += r.chunks, total.chunks_done += r.chunks_done, total.wall_s += r.wall_s;
    total.communication_s += r.communication_s, total.delivery_s += r.delivery_s;
    total.bytes_received += r.bytes_received;
    interrupted = r.interrupted;
    return out;
  };
  std::vector<tune::StartResult> results;
  for (int s = 0; s < problem.options.starts; ++s) results.push_back(tune::run_tuning_start(plan, s, evaluate));
  if (!a.quiet && isatty(STDERR_FILENO)) std::fprintf(stderr, "\n");
  if (!a.quiet) print_farm_report("tune", total);
  tune::TuneResult r = tune::assemble_tuning(plan, std::move(results));
  if (r.stopped) {
    // A signal: Ctrl-C, or mpirun ending the job, as it does when a rank is lost.
    const std::string why =
        "stopped by a signal (Ctrl-C, or mpirun ending the job, as when a rank is lost); the best point so far is "
        "reported";
    for (tune::StartOutcome& o : r.starts)
      if (o.result == "FORCED_STOP") o.message = why;
    if (r.result == "FORCED_STOP") r.message = why;
    std::fprintf(stderr, "tune: %s\n", why.c_str());
  }
  write_outputs(a, problem, r);
  std::cout.flush();
  return r.stopped ? kExitInterrupted : 0;
}
#endif

// `tune --mpi`: the starts handed out to the ranks (each runs its chunk of starts on its threads),
// assembled on rank 0 in start order: the result of one process. NLopt's population algorithms ask
// for their points one at a time (no batch of a generation to hand out): for them a start is the
// unit; DE's generations are handed out themselves (run_tune_generations_mpi).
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
  g_interrupted = false;
  problem->options.stop = &g_interrupted;  // rank 0's own evaluations end on the stop too
  const InterruptGuard guard(session.root(), on_sigint);
  if (tune::evaluates_in_generations(problem->options)) {
    if (session.root() && !a.quiet)
      problem->options.progress = progress_printer(a.progress_every, isatty(STDERR_FILENO));
    return run_tune_generations_mpi(session, a, *problem, plan, threads);
  }
  const int starts = problem->options.starts;
  distributed::FarmOptions farm;
  farm.begin = 0, farm.end = starts;
  // As many starts as a rank has threads, or fewer, so that every rank gets some.
  farm.chunk = std::max(1, std::min(threads, starts / session.size()));
  farm.run = [&](int b, int e) {
    nlohmann::json out = nlohmann::json::array();
    for (const tune::StartResult& r : run_starts(plan, b, e, threads)) out.push_back(tune::start_result_json(r));
    return out.dump();
  };
  std::vector<tune::StartResult> results;
  farm.on_result = [&](int, int, int, std::string&& text) {
    for (const nlohmann::json& j : nlohmann::json::parse(text))
      results.push_back(tune::start_result_from_json(j, plan));
    return true;
  };
  if (!a.quiet) farm.progress = farm_progress_printer("tune", "starts", session.size());
  farm.stop = &g_interrupted;
  const distributed::FarmReport report = distributed::run_farm(session, farm);
  if (!session.root()) return 0;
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

// Every option that affects the result, normalized, in a shard: tune_json's "inputs" but the
// threads, the build and the content of every model the scenarios run (a --model-file's).
nlohmann::json tune_shard_inputs(const TuneArgs& a, const TuneProblem& problem) {
  nlohmann::json in = tune_inputs_json(a, problem);
  in.erase("threads");
  in["bipedlqr_version"] = BIPEDLQR_VERSION;
  std::map<std::string, std::string> hashes;
  for (const tune::Scenario& s : problem.scenarios) hashes[s.spec.model] = find_model(s.spec.model).content_hash;
  in["model_hashes"] = hashes;
  return in;
}

// `tune --shard i/N --shard-out FILE`: the shard's block of the starts on the threads, their
// results (start_result_json) in a shard file with the options as given (`options`:
// tune_options_json, for merge to rebuild the problem). Ctrl-C writes nothing: merge needs every start.
int run_tune_shard(const TuneArgs& a, const nlohmann::json& options, TuneProblem& problem) {
  const int starts = problem.options.starts;
  const auto [index, count] = a.shard.empty() ? std::pair{1, 1} : parse_shard(a.shard, starts, "starts (--starts)");
  const auto [begin, end] = shard_range(starts, index, count, "starts");
  g_interrupted = false;
  problem.options.stop = &g_interrupted;
  const auto previous = std::signal(SIGINT, on_sigint);
  std::vector<tune::StartResult> done;
  tune::TunePlan plan;
  try {
    plan = tune::plan_tuning(problem.scenarios, problem.space, problem.objective, problem.options);
    const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    int finished = 0;
    const int shard_index = index;  // not the structured binding: captured below
    const int n = end - begin;
    done = run_starts(plan, begin, end, a.threads > 0 ? a.threads : std::min(n, hardware),
                      [&](const tune::StartResult& r) {
                        if (!a.quiet)
                          std::fprintf(stderr, "tune: shard %d: start %d done (%d of %d), %zu evaluations\n",
                                       shard_index, r.start, ++finished, n, r.history.size());
                      });
  } catch (...) {
    std::signal(SIGINT, previous);
    throw;
  }
  std::signal(SIGINT, previous);
  if (g_interrupted) {
    std::fprintf(stderr, "tune: interrupted; no shard written (merge needs every start)\n");
    return kExitInterrupted;
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - plan.t0).count();
  nlohmann::json results = nlohmann::json::array();
  long evaluations = 0;
  for (const tune::StartResult& r : done) {
    results.push_back(tune::start_result_json(r));
    evaluations += static_cast<long>(r.history.size());
  }
  nlohmann::json doc = shard_document(ShardKind::tune, index, count, begin, end, tune_shard_inputs(a, problem));
  doc["options"] = options;
  doc["starts"] = std::move(results);
  doc["wall_time_s"] = wall_s;
  write_file(a.shard_out, doc.dump(1) + "\n");
  std::printf("shard %d/%d: starts %d–%d of %d (%ld evaluations, %.2f s) written to %s\n", index, count, begin, end - 1,
              starts, evaluations, wall_s, a.shard_out.c_str());
  return 0;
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
  c->add_option("--shard", a->shard,
                "run only shard i of N (1-based): a contiguous block of the starts, written to --shard-out");
  c->add_option("--shard-out", a->shard_out, "write the shard's start results here (JSON) for `bipedlqr merge`");
  auto mpi = std::make_shared<bool>(false);
  add_mpi_flag(c, *mpi);
  return {c, [a, mpi] {
            const bool sharded = !a->shard.empty() || !a->shard_out.empty();
            if (sharded) {
              if (a->shard_out.empty()) throw InvalidArgument("--shard: give --shard-out FILE for its results");
              const char* output = a->json_out           ? "--json"
                                   : !a->history.empty() ? "--history"
                                   : !a->svg.empty()     ? "--svg"
                                   : !a->out.empty()     ? "--out"
                                                         : nullptr;
              if (output)
                throw InvalidArgument(std::string(output) +
                                      ": a shard has some of the starts: `bipedlqr merge` of the shard files prints "
                                      "the result (--json) and writes --history, --svg and --out");
              if (*mpi) throw InvalidArgument("--shard: not with --mpi (run the shards as processes of their own)");
              if (!a->shard.empty()) parse_shard(a->shard, a->starts, "starts (--starts)");
              check_output_file(a->shard_out, "--shard-out");
            }
            if (*mpi) return run_tune_mpi(*a);
            if (!a->out.empty()) check_output_directory(a->out, "--out");
            if (!a->history.empty()) check_output_file(a->history, "--history");
            if (!a->svg.empty()) check_output_file(a->svg, "--svg");
            const nlohmann::json options = tune_options_json(*a);  // as given, before the model is loaded
            resolve_model_source(a->model, a->model_file, a->model_lib);
            TuneProblem problem = make_tune_problem(*a);
            if (sharded) return run_tune_shard(*a, options, problem);
            tune::TuneOptions& to = problem.options;
            const bool tty = isatty(STDERR_FILENO);
            if (!a->quiet) to.progress = progress_printer(a->progress_every, tty);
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

void merge_tune_shards(const std::vector<const ShardFile*>& shards, const MergeOutputs& out) {
  // The problem rebuilt from the first shard's options (the shards' inputs are alike: order_shards).
  const ShardFile& first = *shards.front();
  const auto refuse = [&](const std::string& why) { return InvalidArgument("merge: " + first.path + ": " + why); };
  if (!first.doc.contains("options")) throw refuse("a tune shard without its options");
  TuneArgs a;
  try {
    a = tune_args_of_json(first.doc["options"]);
  } catch (const InvalidArgument& e) {
    throw refuse(e.what());
  }
  a.json_out = out.json_out, a.history = out.history, a.svg = out.svg, a.out = out.out, a.quiet = true;
  resolve_model_source(a.model, a.model_file, a.model_lib);
  TuneProblem problem = make_tune_problem(a);
  const nlohmann::json here = tune_shard_inputs(a, problem);
  if (const std::string d = first_difference(first.doc["inputs"], here, "inputs"); !d.empty())
    throw refuse("its options give another tuning run here: " + d + " differs (" +
                 brief(value_at(first.doc["inputs"], d)) + " in the shards, " + brief(value_at(here, d)) +
                 " here; its --scenario gait files and --model-file are read again)");
  const tune::TunePlan plan = tune::plan_tuning(problem.scenarios, problem.space, problem.objective, problem.options);
  std::vector<tune::StartResult> results;
  double wall_s = 0;
  for (const ShardFile* s : shards) {
    const nlohmann::json& items = shard_items(*s, problem.options.starts, "starts", "starts");
    for (std::size_t k = 0; k < items.size(); ++k) try {
        results.push_back(tune::start_result_from_json(items[k], plan));
      } catch (const InvalidArgument& e) {
        throw InvalidArgument("merge: " + s->path + ": starts[" + std::to_string(k) + "]: " + e.what());
      }
    wall_s += s->doc.value("wall_time_s", 0.0);
  }
  tune::TuneResult r = tune::assemble_tuning(plan, std::move(results));
  r.wall_time_s = wall_s;  // the shards' times summed
  write_outputs(a, problem, r);
  std::cout.flush();
}

}  // namespace bipedlqr::cli
