// bipedlqr merge FILE…: the shard files of `faults|sweep --shard i/N --shard-out FILE` (one
// command's, every i of one N, in any order) rebuilt into what the command prints and writes run
// unsharded. The kind is each file's "format"; the checks of the set are cli/shard_files.h's, the
// rebuilding each command's (merge_fault_shards, merge_sweep_shards).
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
  if (kind == ShardKind::faults && !o.csv.empty())
    throw InvalidArgument("merge: --csv: not an output of faults shards (their merge takes --json and --svg DIR)");
  if (!o.svg.empty()) check_output_directory(o.svg, "--svg");
  if (!o.csv.empty()) check_output_directory(o.csv, "--csv");
}

}  // namespace

Command add_merge_command(CLI::App& root) {
  auto a = std::make_shared<MergeArgs>();
  CLI::App* c = root.add_subcommand("merge",
                                    "combine the shard files of `faults|sweep --shard i/N --shard-out FILE` into "
                                    "what the command prints and writes unsharded");
  c->add_option("files", a->files, "the shard files of one command, every i of one N, in any order")->required();
  c->add_flag("--json", a->out.json_out, "print JSON: the bytes the command's --json prints for the same options");
  c->add_option("--svg", a->out.svg,
                "faults: a heat map per strategy into this directory; sweep: each run's figures into this "
                "directory, under gamma-<γ>/");
  c->add_option("--csv", a->out.csv, "sweep: each run's trajectory into this directory, as gamma-<γ>.csv");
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
            }
            return 0;
          }};
}

}  // namespace bipedlqr::cli
