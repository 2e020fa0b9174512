// bipedlqr merge FILE…: the shard files of `faults --shard i/N --shard-out FILE` (every i of one N,
// in any order) rebuilt into what the command prints and writes run unsharded. The checks of the
// set are cli/shard_files.h's, the rebuilding the command's (merge_fault_shards).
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

}  // namespace

Command add_merge_command(CLI::App& root) {
  auto a = std::make_shared<MergeArgs>();
  CLI::App* c = root.add_subcommand("merge",
                                    "combine the shard files of `faults --shard i/N --shard-out FILE` into the whole "
                                    "fault study");
  c->add_option("files", a->files, "the shard files of one command, every i of one N, in any order")->required();
  c->add_flag("--json", a->out.json_out, "print JSON: the bytes the command's --json prints for the same options");
  c->add_option("--svg", a->out.svg, "faults: a heat map per strategy into this directory");
  return {c, [a] {
            if (!a->out.svg.empty()) check_output_directory(a->out.svg, "--svg");
            std::vector<ShardFile> shards;
            for (const std::string& f : a->files) shards.push_back(read_shard_file(f));
            merge_fault_shards(order_shards(shards), a->out);
            return 0;
          }};
}

}  // namespace bipedlqr::cli
