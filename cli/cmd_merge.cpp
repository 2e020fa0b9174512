// bipedlqr merge FILE…: the shard files of `faults|sweep|tune --shard i/N --shard-out FILE` (one
// command's, every i of one N, in any order) rebuilt into what the command prints and writes run
// unsharded. The kind is each file's "format"; the checks of the set are cli/shard_files.h's, the
// rebuilding each command's (merge_fault_shards, merge_sweep_shards, merge_tune_shards).
#include <memory>
#include <string>
#include <vector>

#include "cli/cli_common.h"
#include "cli/shard_files.h"
#include "runtime/common/error.h"

namespace bipedlqr::cli {

namespace {

struct MergeArgs {
  std::vector<std::string> files;
  MergeOutputs out;
};

// Refuses the outputs a kind does not have and checks the paths of those it has, before any work.
void check_outputs(ShardKind kind, const MergeOutputs& o) {
  const bool faults = kind == ShardKind::faults, sweep = kind == ShardKind::sweep, tune = kind == ShardKind::tune;
  const char* takes = faults  ? "faults shards (their merge takes --json and --svg DIR)"
                      : sweep ? "sweep shards (their merge takes --json, --csv DIR and --svg DIR)"
                              : "tune shards (their merge takes --json, --history FILE, --svg FILE and --out DIR)";
  const char* other = !o.csv.empty() && !sweep      ? "--csv"
                      : !o.history.empty() && !tune ? "--history"
                      : !o.out.empty() && !tune     ? "--out"
                                                    : nullptr;
  if (other) throw InvalidArgument(std::string("merge: ") + other + ": not an output of " + takes);
  if (!o.svg.empty()) {
    if (tune)
      check_output_file(o.svg, "--svg");
    else
      check_output_directory(o.svg, "--svg");
  }
  if (!o.csv.empty()) check_output_directory(o.csv, "--csv");
  if (!o.history.empty()) check_output_file(o.history, "--history");
  if (!o.out.empty()) check_output_directory(o.out, "--out");
}

}  // namespace

Command add_merge_command(CLI::App& root) {
  auto a = std::make_shared<MergeArgs>();
  CLI::App* c = root.add_subcommand("merge",
                                    "combine the shard files of `faults|sweep|tune --shard i/N --shard-out FILE` into "
                                    "what the command prints and writes unsharded");
  c->add_option("files", a->files, "the shard files of one command, every i of one N, in any order")->required();
  c->add_flag("--json", a->out.json_out, "print JSON: the bytes the command's --json prints for the same options");
  c->add_option("--svg", a->out.svg,
                "faults: a heat map per strategy into this directory; sweep: each run's figures into this "
                "directory, under gamma-<γ>/; tune: the convergence plot (a file)");
  c->add_option("--csv", a->out.csv, "sweep: each run's trajectory into this directory, as gamma-<γ>.csv");
  c->add_option("--history", a->out.history, "tune: every evaluation as CSV");
  c->add_option("--out", a->out.out, "tune: tune.json, history.csv and convergence.svg into this directory");
  return {c, [a] {
            std::vector<ShardFile> shards;
            for (const std::string& f : a->files) shards.push_back(read_shard_file(f));
            const std::vector<const ShardFile*> ordered = order_shards(shards);
            check_outputs(shards.front().kind, a->out);
            switch (shards.front().kind) {
              case ShardKind::faults:
                merge_fault_shards(ordered, a->out);
                break;
              case ShardKind::sweep:
                merge_sweep_shards(ordered, a->out);
                break;
              case ShardKind::tune:
                merge_tune_shards(ordered, a->out);
                break;
            }
            return 0;
          }};
}

}  // namespace bipedlqr::cli
