// The files the study commands write for other processes and read back: a JSON object with its
// "format" and "format_version" — the shards of `faults|sweep|tune --shard i/N --shard-out FILE`
// and the checkpoints of `faults --checkpoint` — and what `bipedlqr merge` does with any kind of
// shard: reading them, the checks of a set (one command's, one N, one run's inputs, every i once)
// and the refusals that name the key two runs differ in.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/common/error.h"

namespace bipedlqr::cli {

/// A kind of file a command writes for itself.
struct FileFormat {
  const char* kind;    ///< "shard", "checkpoint"
  const char* format;  ///< the "format" value, e.g. "bipedlqr faults shard"
  int version;         ///< the "format_version" this build reads and writes
  const char* writer;  ///< the command line that writes such files, for the refusal
};

/// What a refusal throws, given the reason (it adds the command and the file).
using Refusal = std::function<InvalidArgument(const std::string& why)>;

/// The document of `text` when it is a file of one of `formats` (its index in *which); otherwise
/// throws refuse(why): not JSON, no such "format", another "format_version".
nlohmann::json read_format_document(const std::string& text, const std::vector<FileFormat>& formats,
                                    const Refusal& refuse, std::size_t* which = nullptr);

/// The first key path where two JSON values differ ("" when equal): "inputs.seed",
/// "inputs.strategies[1]", for a refusal that names it. `path` is the values' own name.
std::string first_difference(const nlohmann::json& a, const nlohmann::json& b, const std::string& path);
/// The value at a path of first_difference (past the root's own name); null if absent.
nlohmann::json value_at(const nlohmann::json& root, const std::string& path);
/// A value in a message: its JSON, cut at 60 characters.
std::string brief(const nlohmann::json& value);

/// `--shard i/N` as (i, N): 1-based, 1 ≤ i ≤ N ≤ items. `items` names them and their option in the
/// refusal ("scenarios (--scenarios)"). Throws InvalidArgument naming --shard.
std::pair<int, int> parse_shard(const std::string& text, int count, const std::string& items);

/// The kinds of shard file: the command that writes them.
enum class ShardKind { faults, sweep, tune };

/// The file format of a kind's shards ("bipedlqr faults shard", version 1).
const FileFormat& shard_format(ShardKind kind);

/// A shard file read by merge.
struct ShardFile {
  std::string path;
  ShardKind kind = ShardKind::faults;
  int index = 0, count = 0;  ///< shard index/count
  nlohmann::json doc;
};

/// Reads a shard file of any kind; refuses, naming the file, one that cannot be read, that is not
/// JSON, not a shard file or of another format version, or without its shard {index, count} and
/// inputs.
ShardFile read_shard_file(const std::string& path);

/// The shards of one run in index order, checked: every file of one kind (the first's), of one N and
/// of the same inputs (naming the first differing key and both values), no i twice, none missing. Throws
/// InvalidArgument naming the files.
std::vector<const ShardFile*> order_shards(const std::vector<ShardFile>& shards);

/// A shard's items (doc[key]: a sweep's "runs", a tuning run's "starts"), checked to be the block of `total` items
/// (`items` names them: "γ values", "starts") that shard_range gives its index and count, as doc.shard.begin and end
/// say. Throws InvalidArgument naming the file.
const nlohmann::json& shard_items(const ShardFile& shard, int total, const char* key, const std::string& items);

/// The shard's header: format, format_version, shard {index, count, begin, end} (`begin_key`,
/// `end_key`: faults' "scenario_begin", "scenario_end"), inputs.
nlohmann::json shard_document(ShardKind kind, int index, int count, int begin, int end, nlohmann::json inputs,
                              const char* begin_key = "begin", const char* end_key = "end");

/// What `merge` writes and prints besides the report (the options each kind takes: faults --svg DIR;
/// sweep --csv DIR, --svg DIR; tune --history FILE, --svg FILE, --out DIR).
struct MergeOutputs {
  bool json_out = false;
  std::string svg, csv, history, out;
};

/// Each command's merge, from the shards of order_shards: prints (and writes) what the command
/// run unsharded prints (and writes). In cmd_faults.cpp, cmd_simulate.cpp and cmd_tune.cpp.
void merge_fault_shards(const std::vector<const ShardFile*>& shards, const MergeOutputs& out);
void merge_sweep_shards(const std::vector<const ShardFile*>& shards, const MergeOutputs& out);
void merge_tune_shards(const std::vector<const ShardFile*>& shards, const MergeOutputs& out);

}  // namespace bipedlqr::cli
