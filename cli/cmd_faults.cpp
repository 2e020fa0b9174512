// bipedlqr faults: the fault study (runtime/fault/fault_study.h) — seeded random fault scenarios in
// a walk, each walked with every strategy, summarized per strategy and per (joint, type), with a
// heat map per strategy. `faults --shard i/N --shard-out FILE` walks a block of the scenarios only
// and writes its raw results; `merge FILE…` rebuilds the whole study from them.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "cli/cli_common.h"
#include "cli/faults_args.h"
#include "cli/mpi_study.h"
#include "cli/shard_files.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/fault/fault_study.h"
#include "runtime/model/model_registry.h"
#include "runtime/report/output_set.h"

namespace bipedlqr::cli {

namespace {

std::string number_or_dash(const nlohmann::json& v, int digits) {
  return v.is_null() ? "–" : format_number(v.get<double>(), digits);
}

/// `how`: where the study ran ("2 threads", "3 shards").
void print_study(const FaultStudyResult& r, const std::string& how) {
  const nlohmann::json j = fault_study_json(r);
  std::printf(
      "fault study of %s: %d scenarios (seed %llu), %d steps each, faults on %zu joints, nominal controller %s, %s\n",
      r.options.walk.walk.step.model.c_str(), j["scenarios"].get<int>(),
      static_cast<unsigned long long>(r.options.seed), r.options.walk.walk.steps, r.joints.size(),
      to_string(r.options.walk.walk.step.controller_kind), how.c_str());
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

// The outputs of a whole study, the same for `faults` and `merge`.
void write_study(const FaultStudyResult& r, bool as_json, const std::string& svg, const std::string& how) {
  if (!svg.empty()) {
    report::OutputSet svgs(svg);
    for (std::size_t s = 0; s < r.options.strategies.size(); ++s)
      svgs.write("success_" + file_stem(r.options.strategies[s]) + ".svg", fault_heat_map_svg(r, s));
    svgs.commit();
  }
  if (as_json)
    std::cout << fault_study_json(r).dump(2) << "\n";
  else
    print_study(r, how);
}

constexpr const char* kCheckpointFormat = "bipedlqr faults checkpoint";
constexpr int kCheckpointFormatVersion = 1;

// Provenance beyond the options, in a shard's and a checkpoint's inputs: the build, and the
// model's content (a --model-file's).
nlohmann::json provenance_inputs(const FaultStudyOptions& o) {
  nlohmann::json in = fault_study_inputs_json(o);
  in["bipedlqr_version"] = BIPEDLQR_VERSION;
  in["model_hash"] = find_model(o.walk.walk.step.model).content_hash;
  return in;
}

// The checkpoint of a run's range [begin, end): a part (fault_study_part_json) of the scenarios done.
std::string checkpoint_text(nlohmann::json part, const FaultStudyOptions& o, int begin, int end) {
  nlohmann::json doc = std::move(part);
  doc["format"] = kCheckpointFormat;
  doc["format_version"] = kCheckpointFormatVersion;
  doc["inputs"] = provenance_inputs(o);
  doc["study_range"] = {begin, end};
  return doc.dump(1) + "\n";
}

// The scenarios done that a checkpoint holds, for --resume: refuses, naming the file, one that is not
// a checkpoint, or of other inputs (naming the key) or another range (--shard).
struct Checkpoint {
  nlohmann::json document;  ///< the file, checked
  FaultStudyResult done;    ///< the scenarios it holds
};

Checkpoint read_checkpoint(const std::string& path, const FaultStudyOptions& o, int begin, int end) {
  const auto refuse = [&](const std::string& why) { return InvalidArgument("--resume: " + path + ": " + why); };
  nlohmann::json doc = read_format_document(
      read_input(path, "--checkpoint"),
      {{"checkpoint", kCheckpointFormat, kCheckpointFormatVersion, "bipedlqr faults --checkpoint FILE"}}, refuse);
  const nlohmann::json mine = provenance_inputs(o);
  if (const std::string d = first_difference(doc.value("inputs", nlohmann::json()), mine, "inputs"); !d.empty())
    throw refuse("a checkpoint of another study: " + d + " differs (" +
                 brief(value_at(doc.value("inputs", nlohmann::json()), d)) + " in the file, " +
                 brief(value_at(mine, d)) + " in this command)");
  if (doc.value("study_range", nlohmann::json()) != nlohmann::json{begin, end})
    throw refuse("a checkpoint of scenarios " + brief(doc.value("study_range", nlohmann::json())) +
                 ", this command walks [" + std::to_string(begin) + ", " + std::to_string(end) + ") (--shard)");
  FaultStudyResult done = fault_study_resume_part(doc, o, "--resume: " + path);
  return {std::move(doc), std::move(done)};
}

std::atomic<bool> g_interrupted{false};

extern "C" void on_stop_signal(int) {
  g_interrupted.store(true);
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process
  std::signal(SIGTERM, SIG_DFL);
}

// The study, with --checkpoint, --resume and --stop-after-chunks: a stopped run (those or Ctrl-C,
// SIGTERM) has written the scenarios done to the checkpoint and said so on stderr.
FaultStudyResult run_study(const FaultsArgs& a, const FaultStudyOptions& o) {
  if (a.checkpoint.empty()) return run_fault_study(o);
  const int begin = o.range_begin, end = o.range_end == 0 ? o.scenarios : o.range_end;
  FaultStudyResult done;
  FaultStudyProgress progress;
  if (a.resume) {
    if (std::filesystem::exists(a.checkpoint)) {
      done = read_checkpoint(a.checkpoint, o, begin, end).done;
      progress.resume = &done;
    } else {
      std::fprintf(stderr, "faults: no checkpoint %s yet: starting afresh\n", a.checkpoint.c_str());
    }
  }
  const int resumed = static_cast<int>(done.scenarios.size());
  std::fprintf(stderr, "faults: %d of %d scenarios resumed from %s, %d to run now\n", resumed, end - begin,
               a.checkpoint.c_str(), end - begin - resumed);
  // Chunks of the whole range (not of what is left), so that a resumed run checkpoints as often.
  progress.chunk = a.checkpoint_every > 0 ? a.checkpoint_every : std::max(1, (end - begin + 19) / 20);
  int chunks = 0;
  progress.on_chunk = [&](const FaultStudyResult& d) {
    write_file(a.checkpoint, checkpoint_text(fault_study_part_json(d), o, begin, end));
    return a.stop_after_chunks == 0 || ++chunks < a.stop_after_chunks;
  };
  g_interrupted = false;
  progress.stop = &g_interrupted;
  // Restored when the run returns: a Ctrl-C while the checkpoint is written must not cut it short
  // (it is atomic anyway).
  const InterruptGuard guard(true, on_stop_signal);
  const FaultStudyResult r = run_fault_study(o, progress);
  // A signal stops at the prefix done, which may pass the last chunk: written too.
  if (r.stopped) write_file(a.checkpoint, checkpoint_text(fault_study_part_json(r), o, begin, end));
  // Counted by the study as it walks: what tests read to see that the resumed scenarios were not walked again.
  std::fprintf(stderr, "faults: %d scenarios walked by this run\n", r.walked);
  if (r.stopped)
    std::fprintf(stderr,
                 "faults: %s; %zu of the scenarios [%d, %d) are done and in %s: the same command with --resume "
                 "walks the rest\n",
                 g_interrupted
                     ? "interrupted"
                     : ("stopped after " + std::to_string(chunks) + (chunks == 1 ? " chunk" : " chunks")).c_str(),
                 r.scenarios.size(), begin, end, a.checkpoint.c_str());
  return r;
}

// The study a command line asks for, checked: its options (the shard's range set) and shard.
struct StudyPlan {
  FaultStudyOptions options;
  int shard_index = 1, shard_count = 1;
};

// `check_outputs`: the output paths too (under MPI only rank 0 writes, and checks them).
StudyPlan plan_study(const FaultsArgs& a, bool check_outputs) {
  const bool sharded = !a.shard.empty() || !a.shard_out.empty();
  if (sharded) {
    if (a.shard_out.empty()) throw InvalidArgument("--shard: give --shard-out FILE for its results");
    if (a.json_out || !a.svg.empty())
      throw InvalidArgument(std::string(a.json_out ? "--json" : "--svg") +
                            ": a shard has part of the study; `bipedlqr merge` of the shard files "
                            "prints it (--json) and draws its heat maps (--svg)");
    if (check_outputs) check_output_file(a.shard_out, "--shard-out");
  }
  if (a.checkpoint.empty() && (a.resume || a.checkpoint_every || a.stop_after_chunks))
    throw InvalidArgument(std::string(a.resume             ? "--resume"
                                      : a.checkpoint_every ? "--checkpoint-every"
                                                           : "--stop-after-chunks") +
                          ": give --checkpoint FILE");
  if (!a.checkpoint.empty() && check_outputs) check_output_file(a.checkpoint, "--checkpoint");
  StudyPlan plan;
  std::tie(plan.shard_index, plan.shard_count) =
      a.shard.empty() ? std::pair{1, 1} : parse_shard(a.shard, a.scenarios, "scenarios (--scenarios)");
  if (!a.svg.empty() && check_outputs) check_output_directory(a.svg, "--svg");
  if (!a.gait_file.empty() && a.gait_file != "thesis") check_input_file(a.gait_file, "--gait");
  FaultsArgs resolved = a;
  resolve_model_source(resolved.model, resolved.model_file, resolved.model_lib);
  plan.options = make_fault_study_options(resolved);
  std::tie(plan.options.range_begin, plan.options.range_end) =
      fault_study_shard_range(plan.options.scenarios, plan.shard_index, plan.shard_count);
  return plan;
}

// The shard file of a run (`part`: its scenarios, fault_study_part_json) and its line on stdout.
void write_shard(const FaultsArgs& a, const StudyPlan& plan, nlohmann::json part, double wall_s) {
  const FaultStudyOptions& o = plan.options;
  nlohmann::json doc = std::move(part);
  const std::size_t walks = doc["outcomes"].size() * o.strategies.size();
  // Provenance beyond the options: the build, and the model's content (a --model-file's).
  doc.update(shard_document(ShardKind::faults, plan.shard_index, plan.shard_count, o.range_begin, o.range_end,
                            provenance_inputs(o), "scenario_begin", "scenario_end"));
  write_file(a.shard_out, doc.dump(1) + "\n");
  std::printf("shard %d/%d: scenarios %d–%d of %d (%zu walks, %.2f s) written to %s\n", plan.shard_index,
              plan.shard_count, o.range_begin, o.range_end - 1, o.scenarios, walks, wall_s, a.shard_out.c_str());
}

// `faults --mpi`: the study as one rank of an MPI job. Rank 0 hands out chunks of the range (of what
// a checkpoint does not hold), walks chunks itself meanwhile, and rebuilds the study from the
// chunks' parts in order: the bytes one process prints, whatever the ranks and threads.
int run_faults_mpi(const FaultsArgs& a) {
  require_mpi_build("faults");
#if BIPEDLQR_WITH_MPI
  distributed::MpiSession session;
  errors_left_to_root() = !session.root();
  StudyPlan plan;
  session.agree([&] {
    plan = plan_study(a, session.root());
    if (a.mpi_lose_rank >= session.size())
      throw InvalidArgument("--mpi-test-lose-rank: no rank " + std::to_string(a.mpi_lose_rank) + " in a job of " +
                            std::to_string(session.size()));
  });
  FaultStudyOptions& o = plan.options;
  o.threads = rank_threads(a.threads, session);
  const int begin = o.range_begin, end = o.range_end == 0 ? o.scenarios : o.range_end;

  // Every rank: a chunk's part, designed once per rank (the workspace).
  FaultStudyWorkspace workspace;
  distributed::FarmOptions farm;
  farm.run = [&](int b, int e) {
    if (a.mpi_lose_rank > 0 && a.mpi_lose_rank == session.rank()) std::raise(SIGKILL);
    FaultStudyOptions chunk = o;
    chunk.range_begin = b, chunk.range_end = e;
    FaultStudyProgress reuse;
    reuse.workspace = &workspace;
    if (session.root()) reuse.stop = &g_interrupted;
    const FaultStudyResult r = run_fault_study(chunk, reuse);
    return r.stopped ? std::string() : fault_study_part_json(r).dump();  // a stopped chunk is dropped
  };

  // Rank 0: what a checkpoint holds (read under agree: a refused file stops every rank), then the
  // chunks' parts in order.
  std::vector<nlohmann::json> parts;
  int resumed = 0;
  session.agree([&] {
    if (!session.root() || !a.resume) return;
    if (!std::filesystem::exists(a.checkpoint)) {
      std::fprintf(stderr, "faults: no checkpoint %s yet: starting afresh\n", a.checkpoint.c_str());
      return;
    }
    Checkpoint checkpoint = read_checkpoint(a.checkpoint, o, begin, end);
    resumed = static_cast<int>(checkpoint.done.scenarios.size());
    if (resumed > 0) {
      // The file itself is the first part: it holds the MJLS reports.
      nlohmann::json part = std::move(checkpoint.document);
      for (const char* key : {"format", "format_version", "study_range"}) part.erase(key);
      part["inputs"] = fault_study_inputs_json(o);
      parts.push_back(std::move(part));
    }
  });
  if (session.root() && !a.checkpoint.empty())
    std::fprintf(stderr, "faults: %d of %d scenarios resumed from %s, %d to run now\n", resumed, end - begin,
                 a.checkpoint.c_str(), end - begin - resumed);
  const int left = end - begin - resumed;
  farm.begin = begin + resumed, farm.end = end;
  // A checkpoint's chunks, as without MPI; otherwise about eight chunks per rank (a slow rank
  // takes fewer), at most 100 scenarios each.
  farm.chunk = a.checkpoint_every > 0  ? a.checkpoint_every
               : !a.checkpoint.empty() ? std::max(1, (end - begin + 19) / 20)
                                       : std::clamp(left / (8 * session.size()), 1, 100);
  int chunks_done = 0, walked = 0;
  farm.on_result = [&](int, int b, int e, std::string&& text) {
    parts.push_back(nlohmann::json::parse(text));
    walked += e - b;
    if (!a.checkpoint.empty()) write_file(a.checkpoint, checkpoint_text(fault_study_join_parts(parts), o, begin, end));
    return a.stop_after_chunks == 0 || ++chunks_done < a.stop_after_chunks;
  };
  farm.progress = farm_progress_printer("faults", "scenarios", session.size());
  g_interrupted = false;
  farm.stop = &g_interrupted;
  // When the job is ended (Ctrl-C on mpirun, or mpirun ending it after a lost rank), rank 0 stops and
  // says what is done (InterruptGuard); the farm has no chunk when a checkpoint holds them all.
  const InterruptGuard guard(session.root(), on_stop_signal);
  const distributed::FarmReport report = distributed::run_farm(session, farm);
  if (!session.root()) return 0;
  print_farm_report("faults", report);
  // Every chunk that came back, kept or not (a stop drops those past it): what tests count.
  std::fprintf(stderr, "faults: %ld scenarios walked by this run\n", report.items_returned);
  if (report.stopped) {
    const int done = resumed + walked;
    std::string running;
    for (const auto& [chunk, rank] : report.unfinished)
      running += (running.empty() ? "" : ", ") + std::string("chunk ") + std::to_string(chunk) + " on rank " +
                 std::to_string(rank);
    std::fprintf(
        stderr, "faults: %s; %d of the scenarios [%d, %d) are done%s%s\n",
        report.interrupted
            ? "interrupted (a signal: mpirun sends one to every rank when it ends a job, "
              "also after it lost a rank — its message names that rank)"
            : ("stopped after " + std::to_string(chunks_done) + (chunks_done == 1 ? " chunk" : " chunks")).c_str(),
        done, begin, end,
        a.checkpoint.empty() ? ", and lost: no --checkpoint FILE keeps them"
                             : (" and in " + a.checkpoint + ": the same command with --resume walks the rest").c_str(),
        running.empty() ? "" : ("; unfinished: " + running).c_str());
    if (report.interrupted) session.abandon();  // the other ranks are not waited for
    return kExitInterrupted;
  }
  if (!a.shard_out.empty()) {
    write_shard(a, plan, fault_study_join_parts(parts), report.wall_s);
    return 0;
  }
  const auto merge0 = std::chrono::steady_clock::now();
  FaultStudyResult r = fault_study_from_parts(parts);
  std::fprintf(stderr, "faults: the study rebuilt from %zu parts in %.3f s\n", parts.size(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - merge0).count());
  r.wall_s = report.wall_s, r.threads = o.threads;
  write_study(r, a.json_out, a.svg,
              std::to_string(session.size()) + " MPI ranks × " + std::to_string(o.threads) +
                  (o.threads == 1 ? " thread" : " threads"));
  return 0;
#else
  (void)a;
  return 2;
#endif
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
  c->add_option("--shard", a->shard,
                "walk only shard i of N (1-based): a contiguous block of the scenarios, written to --shard-out");
  c->add_option("--shard-out", a->shard_out, "write the shard's raw results here (JSON) for `bipedlqr merge`");
  c->add_option("--checkpoint", a->checkpoint,
                "rewrite this file (atomically) with the scenarios done after every chunk of them, for --resume");
  add_number_option(c, "--checkpoint-every", a->checkpoint_every,
                    "scenarios per chunk of --checkpoint (0: a twentieth of those walked, at least 1)", {0, 1e6});
  c->add_flag("--resume", a->resume,
              "walk only the scenarios the --checkpoint file does not hold (none there yet: start afresh)");
  // For tests and demonstrations: a deterministic interruption, as Ctrl-C after that chunk.
  add_number_option(c, "--stop-after-chunks", a->stop_after_chunks,
                    "stop (exit 130) once N chunks of this run are in the --checkpoint file", {0, 1e6});
  add_mpi_flag(c, a->mpi);
  add_number_option(c, "--mpi-test-lose-rank", a->mpi_lose_rank,
                    "for tests: rank R dies (SIGKILL) as it starts its first chunk, as a lost node does", {1, 1e6})
      ->group("Testing");
  return {c, [a] {
            if (a->mpi) return run_faults_mpi(*a);
            if (a->mpi_lose_rank) throw InvalidArgument("--mpi-test-lose-rank: only with --mpi");
            const StudyPlan plan = plan_study(*a, true);
            const FaultStudyOptions& o = plan.options;
            const FaultStudyResult r = run_study(*a, o);
            if (r.stopped) return kExitInterrupted;
            if (a->shard_out.empty()) {
              write_study(r, a->json_out, a->svg, r.threads == 1 ? "1 thread" : std::to_string(r.threads) + " threads");
              return 0;
            }
            write_shard(*a, plan, fault_study_part_json(r), r.wall_s);
            return 0;
          }};
}

void merge_fault_shards(const std::vector<const ShardFile*>& shards, const MergeOutputs& out) {
  std::vector<nlohmann::json> parts;
  for (const ShardFile* s : shards) parts.push_back(s->doc);
  const FaultStudyResult r = fault_study_from_parts(parts);
  const int n = static_cast<int>(shards.size());
  write_study(r, out.json_out, out.svg,
              std::to_string(n) + (n == 1 ? " shard" : " shards") + ", times summed over them");
}

}  // namespace bipedlqr::cli
