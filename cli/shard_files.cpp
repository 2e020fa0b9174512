#include "cli/shard_files.h"

#include <map>

#include "cli/cli_common.h"
#include "runtime/common/shard_range.h"

namespace bipedlqr::cli {

namespace {

// "a", "a or b", "a, b or c".
std::string one_of(const std::vector<std::string>& items) {
  std::string text;
  for (std::size_t k = 0; k < items.size(); ++k)
    text += (k == 0 ? "" : k + 1 == items.size() ? " or " : ", ") + items[k];
  return text;
}

const char* kind_name(ShardKind kind) {
  switch (kind) {
    case ShardKind::faults:
      return "faults";
    case ShardKind::sweep:
      return "sweep";
    case ShardKind::tune:
      return "tune";
  }
  return "";
}

}  // namespace

nlohmann::json read_format_document(const std::string& text, const std::vector<FileFormat>& formats,
                                    const Refusal& refuse, std::size_t* which) {
  std::vector<std::string> names, writers;
  for (const FileFormat& f : formats) {
    names.push_back(std::string("\"") + f.format + "\"");
    writers.push_back(std::string("`") + f.writer + "`");
  }
  const std::string not_one = std::string("not a ") + formats.front().kind + " file (";
  const std::string written = one_of(writers) + (writers.size() == 1 ? " writes them)" : " write them)");
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    throw refuse(not_one + "not JSON; " + written);
  }
  std::size_t k = 0;
  if (doc.is_object())
    while (k < formats.size() && doc.value("format", nlohmann::json()) != formats[k].format) ++k;
  if (!doc.is_object() || k == formats.size())
    throw refuse(not_one + "no \"format\": " + one_of(names) + "; " + written);
  const FileFormat& f = formats[k];
  if (doc.value("format_version", 0) != f.version)
    throw refuse(std::string(f.kind) + " format version " + brief(doc.value("format_version", nlohmann::json())) +
                 ", this bipedlqr reads version " + std::to_string(f.version));
  if (which) *which = k;
  return doc;
}

std::string first_difference(const nlohmann::json& a, const nlohmann::json& b, const std::string& path) {
  if (a.is_object() && b.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      const std::string key = path.empty() ? it.key() : path + "." + it.key();
      if (!b.contains(it.key())) return key;
      if (std::string d = first_difference(*it, b[it.key()], key); !d.empty()) return d;
    }
    for (auto it = b.begin(); it != b.end(); ++it)
      if (!a.contains(it.key())) return path.empty() ? it.key() : path + "." + it.key();
    return "";
  }
  if (a.is_array() && b.is_array() && a.size() == b.size()) {
    for (std::size_t i = 0; i < a.size(); ++i)
      if (std::string d = first_difference(a[i], b[i], path + "[" + std::to_string(i) + "]"); !d.empty()) return d;
    return "";
  }
  return a == b ? "" : path;
}

std::string brief(const nlohmann::json& v) {
  std::string t = v.dump();
  return t.size() > 60 ? t.substr(0, 57) + "..." : t;
}

nlohmann::json value_at(const nlohmann::json& root, const std::string& path) {
  const nlohmann::json* v = &root;
  std::size_t at = path.find_first_of(".[");  // past the root's own name
  while (at != std::string::npos && at < path.size()) {
    if (path[at] == '.') {
      const std::size_t next = path.find_first_of(".[", at + 1);
      const std::string key = path.substr(at + 1, next == std::string::npos ? std::string::npos : next - at - 1);
      if (!v->is_object() || !v->contains(key)) return nullptr;
      v = &(*v)[key], at = next;
    } else {
      const std::size_t close = path.find(']', at);
      const std::size_t i = std::stoul(path.substr(at + 1, close - at - 1));
      if (!v->is_array() || i >= v->size()) return nullptr;
      v = &(*v)[i], at = path.find_first_of(".[", close);
    }
  }
  return *v;
}

std::pair<int, int> parse_shard(const std::string& text, int count, const std::string& items) {
  const auto bad = [&](const std::string& why) { return InvalidArgument("--shard: '" + text + "' " + why); };
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) throw bad("is not i/N (shard i of N, 1-based, e.g. 2/8)");
  auto integer = [&](const std::string& part) {
    if (part.empty() || part.size() > 9 || part.find_first_not_of("0123456789") != std::string::npos)
      throw bad("is not i/N with whole numbers i and N (e.g. 2/8)");
    return std::stoi(part);
  };
  const int i = integer(text.substr(0, slash)), n = integer(text.substr(slash + 1));
  if (n < 1) throw bad("has no shard: N must be at least 1");
  if (i < 1 || i > n) throw bad("names no shard: i runs from 1 to N");
  if (n > count) throw bad("has more shards than the " + std::to_string(count) + " " + items);
  return {i, n};
}

const FileFormat& shard_format(ShardKind kind) {
  static const FileFormat formats[] = {
      {"shard", "bipedlqr faults shard", 1, "bipedlqr faults --shard i/N --shard-out FILE"},
      {"shard", "bipedlqr sweep shard", 1, "bipedlqr sweep --shard i/N --shard-out FILE"},
      {"shard", "bipedlqr tune shard", 1, "bipedlqr tune --shard i/N --shard-out FILE"}};
  return formats[static_cast<int>(kind)];
}

ShardFile read_shard_file(const std::string& path) {
  ShardFile s{path, ShardKind::faults, 0, 0, {}};
  const auto refuse = [&](const std::string& why) { return InvalidArgument("merge: " + path + ": " + why); };
  const std::vector<FileFormat> formats = {shard_format(ShardKind::faults), shard_format(ShardKind::sweep),
                                           shard_format(ShardKind::tune)};
  std::size_t which = 0;
  s.doc = read_format_document(read_input(path, "merge"), formats, refuse, &which);
  s.kind = static_cast<ShardKind>(which);
  const nlohmann::json& sh = s.doc.value("shard", nlohmann::json());
  if (!sh.is_object() || !sh.value("index", nlohmann::json()).is_number_integer() ||
      !sh.value("count", nlohmann::json()).is_number_integer() || !s.doc.contains("inputs"))
    throw refuse("a shard file without its shard {index, count} or inputs");
  s.index = sh["index"].get<int>(), s.count = sh["count"].get<int>();
  if (s.count < 1 || s.index < 1 || s.index > s.count)
    throw refuse("shard " + std::to_string(s.index) + "/" + std::to_string(s.count) + " names no shard");
  return s;
}

std::vector<const ShardFile*> order_shards(const std::vector<ShardFile>& shards) {
  const ShardFile& first = shards.front();
  const char* what = first.kind == ShardKind::faults  ? "study"
                     : first.kind == ShardKind::sweep ? "sweep"
                                                      : "tuning run";
  std::map<int, const ShardFile*> by_index;
  for (const ShardFile& s : shards) {
    if (s.kind != first.kind)
      throw InvalidArgument("merge: " + s.path + ": a " + kind_name(s.kind) + " shard, but " + first.path + " is a " +
                            kind_name(first.kind) + " shard: merge takes the shards of one command");
    if (s.count != first.count)
      throw InvalidArgument("merge: " + s.path + ": shard " + std::to_string(s.index) + "/" + std::to_string(s.count) +
                            ", but " + first.path + " is shard " + std::to_string(first.index) + "/" +
                            std::to_string(first.count) + ": shards of different N");
    if (const std::string d = first_difference(first.doc["inputs"], s.doc["inputs"], "inputs"); !d.empty())
      throw InvalidArgument("merge: " + s.path + ": not a shard of the same " + std::string(what) + " as " +
                            first.path + ": " + d + " differs (" + brief(value_at(first.doc["inputs"], d)) +
                            " against " + brief(value_at(s.doc["inputs"], d)) + ")");
    const auto [it, fresh] = by_index.emplace(s.index, &s);
    if (!fresh)
      throw InvalidArgument("merge: shard " + std::to_string(s.index) + "/" + std::to_string(s.count) +
                            " given twice: " + it->second->path + " and " + s.path);
  }
  std::string missing;
  int n_missing = 0;
  for (int i = 1; i <= first.count; ++i)
    if (!by_index.count(i)) missing += (n_missing++ ? ", " : "") + std::to_string(i);
  if (n_missing)
    throw InvalidArgument("merge: shard" + std::string(n_missing > 1 ? "s " : " ") + missing + " of " +
                          std::to_string(first.count) + " missing (" + std::to_string(shards.size()) + " given)");
  std::vector<const ShardFile*> ordered;
  for (const auto& entry : by_index) ordered.push_back(entry.second);
  return ordered;
}

const nlohmann::json& shard_items(const ShardFile& s, int total, const char* key, const std::string& items) {
  const auto [begin, end] = shard_range(total, s.index, s.count, items);
  const nlohmann::json& sh = s.doc["shard"];
  static const nlohmann::json none;
  const nlohmann::json& list = s.doc.contains(key) ? s.doc.at(key) : none;
  if (sh.value("begin", nlohmann::json()) != begin || sh.value("end", nlohmann::json()) != end || !list.is_array() ||
      list.size() != static_cast<std::size_t>(end - begin))
    throw InvalidArgument("merge: " + s.path + ": shard " + std::to_string(s.index) + "/" + std::to_string(s.count) +
                          " of " + std::to_string(total) + " " + items + " holds [" + std::to_string(begin) + ", " +
                          std::to_string(end) + "), not this file's shard " + brief(sh) + " with " +
                          (list.is_array() ? std::to_string(list.size()) : std::string("no")) + " \"" + key + "\"");
  return list;
}

nlohmann::json shard_document(ShardKind kind, int index, int count, int begin, int end, nlohmann::json inputs,
                              const char* begin_key, const char* end_key) {
  const FileFormat& f = shard_format(kind);
  return {{"format", f.format},
          {"format_version", f.version},
          {"shard", {{"index", index}, {"count", count}, {begin_key, begin}, {end_key, end}}},
          {"inputs", std::move(inputs)}};
}

}  // namespace bipedlqr::cli
