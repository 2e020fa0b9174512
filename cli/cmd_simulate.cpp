// bipedlqr simulate | sweep: one closed-loop run of a variant, or one run per γ with the same options.
// `sweep --shard i/N --shard-out FILE` runs a block of the γ values only and writes its runs; `merge
// FILE…` prints and writes the whole sweep from them.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cli/cli_common.h"
#include "cli/experiment.h"
#include "cli/mpi_study.h"
#include "cli/shard_files.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/common/shard_range.h"
#include "runtime/experiment/experiment_json.h"
#include "runtime/model/model_registry.h"
#include "runtime/report/output_set.h"

namespace bipedlqr::cli {

namespace {

struct SimArgs : ExperimentArgs {
  std::string csv, svg, gammas;
  std::string shard, shard_out;  ///< sweep's --shard i/N and --shard-out FILE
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

// One γ of a sweep, run: what the command prints and writes for it, as text (so that a rank of an MPI
// job can send it to rank 0, which writes it).
struct GammaRun {
  json summary;                                                           ///< summary_json
  std::string row;                                                        ///< the line of the text table
  std::vector<std::pair<std::string, std::string>> csv_files, svg_files;  ///< (name in the set, contents)
};

// `title`: the figures' (the --variant given); `csv`, `svg`: whether to make the files.
GammaRun run_gamma(const ExperimentSpec& spec, const std::string& title, bool csv, bool svg) {
  const ExperimentResult r = run_experiment(spec);
  GammaRun g;
  const std::string stem = gamma_stem(spec.gamma);
  if (csv) g.csv_files.emplace_back(stem + ".csv", trajectory_csv(r));
  if (svg) g.svg_files = run_svg_files(r, stem + "/", title);
  g.summary = summary_json(r);
  char row[256];
  if (r.score.metrics)
    std::snprintf(row, sizeof row, "%-10.3g %-32s %12.5g %12.5g %12.5g %12.5g", spec.gamma, outcome(r).c_str(),
                  r.score.metrics->all.position, r.score.metrics->all.velocity, r.score.metrics->subset.position,
                  r.score.metrics->subset.velocity);
  else
    std::snprintf(row, sizeof row, "%-10.3g %-32s", spec.gamma, outcome(r).c_str());
  g.row = row;
  return g;
}

json gamma_run_json(const GammaRun& g) {
  return {{"summary", g.summary}, {"row", g.row}, {"csv", g.csv_files}, {"svg", g.svg_files}};
}

GammaRun gamma_run_of_json(const json& j) {
  return {j.at("summary"), j.at("row").get<std::string>(),
          j.at("csv").get<std::vector<std::pair<std::string, std::string>>>(),
          j.at("svg").get<std::vector<std::pair<std::string, std::string>>>()};
}

// What sweep prints and writes, the runs taken in γ order: the same for sweep (one process or MPI's
// rank 0) and merge. Each directory is one set, put in place once every run has written into it.
class SweepReport {
 public:
  SweepReport(bool json_out, const std::string& csv, const std::string& svg) : json_out_(json_out) {
    if (!csv.empty()) csvs_.emplace(csv);
    if (!svg.empty()) svgs_.emplace(svg);
    if (!json_out_)
      std::printf("%-10s %-32s %12s %12s %12s %12s\n", "gamma", "outcome", "PI pos", "PI vel", "PI pos act",
                  "PI vel act");
  }
  void take(const GammaRun& g) {
    if (csvs_)
      for (const auto& [name, text] : g.csv_files) csvs_->write(name, text);
    if (svgs_)
      for (const auto& [name, text] : g.svg_files) svgs_->write(name, text);
    rows_.push_back(g.summary);
    if (!json_out_) std::printf("%s\n", g.row.c_str());
  }
  void finish() {
    if (csvs_) csvs_->commit();
    if (svgs_) svgs_->commit();
    if (json_out_) std::cout << json{{"rows", rows_}}.dump(2) << "\n";
  }

 private:
  bool json_out_;
  std::optional<report::OutputSet> csvs_, svgs_;
  json rows_ = json::array();
};

// Every option that affects a sweep's runs, normalized: the spec every run shares but its γ
// (spec_json, as simulate --json's inputs), the γ values as the runs use them, the figures' title
// (the --variant given), the build and the model's content (a --model-file's).
json sweep_inputs(const std::vector<ExperimentSpec>& specs, const std::string& title) {
  json experiment = spec_json(specs.front());
  experiment.erase("gamma");
  json gammas = json::array();
  for (const ExperimentSpec& s : specs) gammas.push_back(s.gamma);
  return {{"experiment", std::move(experiment)},
          {"gammas", std::move(gammas)},
          {"figure_title", title},
          {"bipedlqr_version", BIPEDLQR_VERSION},
          {"model_hash", find_model(specs.front().model).content_hash}};
}

// `sweep --shard i/N --shard-out FILE`: the runs of the shard's block of γ values, with their
// trajectories and figures (merge writes them), in a shard file.
int run_sweep_shard(const SimArgs& a, const std::vector<ExperimentSpec>& specs) {
  const int n_gammas = static_cast<int>(specs.size());
  const auto [index, count] = a.shard.empty() ? std::pair{1, 1} : parse_shard(a.shard, n_gammas, "γ values (--gammas)");
  const auto [begin, end] = shard_range(n_gammas, index, count, "γ values");
  const auto t0 = std::chrono::steady_clock::now();
  json runs = json::array();
  for (int k = begin; k < end; ++k)
    runs.push_back(gamma_run_json(run_gamma(specs[static_cast<std::size_t>(k)], a.variant, true, true)));
  json doc = shard_document(ShardKind::sweep, index, count, begin, end, sweep_inputs(specs, a.variant));
  doc["runs"] = std::move(runs);
  write_file(a.shard_out, doc.dump(1) + "\n");
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("shard %d/%d: γ values %d–%d of %d (%.2f s) written to %s\n", index, count, begin, end - 1, n_gammas,
              wall_s, a.shard_out.c_str());
  return 0;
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
  auto mpi = std::make_shared<bool>(false);
  CLI::App* c =
      root.add_subcommand("sweep", "one closed-loop run per γ, with every option of simulate (thesis Fig. 19, 27)");
  add_list_option(c, "--gammas", a->gammas, "comma-separated γ values (R = γ I), each 1e-20 … 1e20")->required();
  add_experiment_options(c, *a, false);
  c->add_option("--csv", a->csv, "write each run's trajectory into this directory, as gamma-<γ>.csv");
  c->add_option("--svg", a->svg, "write each run's figures into this directory, under gamma-<γ>/");
  c->add_flag("--json", a->json_out, "print JSON");
  c->add_option("--shard", a->shard,
                "run only shard i of N (1-based): a contiguous block of the γ values, written to --shard-out");
  c->add_option("--shard-out", a->shard_out,
                "write the shard's runs (rows, trajectories, figures) here (JSON) for `bipedlqr merge`");
  add_mpi_flag(c, *mpi);
  return {c, [a, mpi] {
            const bool sharded = !a->shard.empty() || !a->shard_out.empty();
            if (sharded) {
              if (a->shard_out.empty()) throw InvalidArgument("--shard: give --shard-out FILE for its runs");
              if (a->json_out || !a->csv.empty() || !a->svg.empty())
                throw InvalidArgument(std::string(a->json_out       ? "--json"
                                                  : !a->csv.empty() ? "--csv"
                                                                    : "--svg") +
                                      ": a shard holds its runs' rows, trajectories and figures: `bipedlqr merge` of "
                                      "the shard files prints the sweep (--json) and writes its files (--csv DIR, "
                                      "--svg DIR)");
              if (*mpi) throw InvalidArgument("--shard: not with --mpi (run the shards as processes of their own)");
            }
            if (*mpi) require_mpi_build("sweep");
#if BIPEDLQR_WITH_MPI
            std::optional<distributed::MpiSession> session;
            if (*mpi) session.emplace();
            const bool root = !session || session->root();
            errors_left_to_root() = !root;
#else
            const bool root = true;
#endif
            std::vector<ExperimentSpec> specs;
            // Under MPI only rank 0 writes, and checks the output paths.
            const auto prepare = [&] {
              const std::vector<double> gammas = parse_list(a->gammas, "--gammas", kWeight);
              if (!a->shard.empty()) parse_shard(a->shard, static_cast<int>(gammas.size()), "γ values (--gammas)");
              if (!a->shard_out.empty()) check_output_file(a->shard_out, "--shard-out");
              if (!a->csv.empty() && root) check_output_directory(a->csv, "--csv");
              if (!a->svg.empty() && root) check_output_directory(a->svg, "--svg");
              if (!a->gait_file.empty()) check_input_file(a->gait_file, "--gait");  // before a model build
              resolve_model_source(a->model, a->model_file, a->model_lib);
              for (double g : gammas) {
                SimArgs b = *a;
                b.gamma = format_number(g, 17);
                specs.push_back(make_spec(b));
              }
            };
#if BIPEDLQR_WITH_MPI
            if (session)
              session->agree(prepare);
            else
              prepare();
#else
            prepare();
#endif
            if (sharded) return run_sweep_shard(*a, specs);
            std::optional<SweepReport> report;
            if (root) report.emplace(a->json_out, a->csv, a->svg);
            const bool csv = !a->csv.empty(), svg = !a->svg.empty();
            if (!*mpi)
              for (const ExperimentSpec& spec : specs) report->take(run_gamma(spec, a->variant, csv, svg));
#if BIPEDLQR_WITH_MPI
            if (session) {
              // One γ per chunk: a run takes long enough that handing them out one by one costs nothing.
              distributed::FarmOptions farm;
              farm.begin = 0, farm.end = static_cast<int>(specs.size()), farm.chunk = 1;
              farm.run = [&](int b, int e) {
                json runs = json::array();
                for (int i = b; i < e; ++i)
                  runs.push_back(gamma_run_json(run_gamma(specs[static_cast<std::size_t>(i)], a->variant, csv, svg)));
                return runs.dump();
              };
              // The runs in γ order, whichever rank ran them.
              farm.on_result = [&](int, int, int, std::string&& text) {
                for (const json& g : json::parse(text)) report->take(gamma_run_of_json(g));
                return true;
              };
              farm.progress = farm_progress_printer("sweep", "γ values", session->size());
              const distributed::FarmReport farmed = distributed::run_farm(*session, farm);
              if (!root) return 0;
              print_farm_report("sweep", farmed);
            }
#endif
            report->finish();
            return 0;
          }};
}

void merge_sweep_shards(const std::vector<const ShardFile*>& shards, const MergeOutputs& out) {
  const json& gammas = shards.front()->doc["inputs"].value("gammas", json());
  if (!gammas.is_array() || gammas.empty())
    throw InvalidArgument("merge: " + shards.front()->path + ": a sweep shard without its inputs.gammas");
  std::vector<GammaRun> runs;
  for (const ShardFile* s : shards) {
    const json& items = shard_items(*s, static_cast<int>(gammas.size()), "runs", "γ values");
    for (std::size_t k = 0; k < items.size(); ++k) try {
        runs.push_back(gamma_run_of_json(items[k]));
      } catch (const json::exception& e) {
        throw InvalidArgument("merge: " + s->path + ": runs[" + std::to_string(k) + "]: " + e.what());
      }
  }
  SweepReport report(out.json_out, out.csv, out.svg);
  for (const GammaRun& g : runs) report.take(g);
  report.finish();
}

}  // namespace bipedlqr::cli
