#include "generator/model/link_table.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "runtime/common/toml_prescan.h"

#include "generator/model/limits.h"

namespace bipedlqr::gen {

LinkTableError::LinkTableError(const std::string& file, long line, const std::string& field, const std::string& problem)
    : std::runtime_error(file + ":" + std::to_string(line) + ": " + field + ": " + problem),
      file_(file),
      line_(line),
      field_(field) {}

int LinkTable::link_index(const std::string& n) const {
  for (size_t i = 0; i < links.size(); ++i)
    if (links[i].name == n) return static_cast<int>(i);
  return -1;
}

namespace {

// Refuses text whose shape could make the TOML parser crash or crawl, before it parses
// (runtime/common/toml_prescan.h).
void prescan(const std::string& text, const std::string& path) {
  const TomlLimits limits{kMaxTableBytes, kMaxLineBytes, kMaxKeyParts, kMaxNesting};
  if (const auto p = toml_shape_problem(text, limits, "a link table"))
    throw LinkTableError(path, p->line, p->field, p->problem);
}

std::string fnv1a_hex(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// Field access that reports file:line:field on every failure.
class Reader {
 public:
  Reader(const std::string& file, const toml::table& t, std::string where, long line)
      : file_(file), t_(t), where_(std::move(where)), line_(line) {}

  long line_of(const std::string& key) const {
    const toml::node* n = t_.get(key);
    return n ? static_cast<long>(n->source().begin.line) : line_;
  }
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    throw LinkTableError(file_, line_of(key), where_ + key, problem);
  }
  bool has(const std::string& key) const { return t_.contains(key); }

  std::string str(const std::string& key, bool required) const {
    const toml::node* n = t_.get(key);
    if (!n) {
      if (required) fail(key, "missing required field");
      return {};
    }
    auto v = n->value<std::string>();
    if (!n->is_string() || !v) fail(key, "must be a string");
    if (!is_identifier(*v)) fail(key, "'" + *v + "' is not a name (letters, digits, '_')");
    if (v->size() > kMaxNameBytes) fail(key, too_long(*v));
    return *v;
  }
  std::string text(const std::string& key) const {
    const toml::node* n = t_.get(key);
    if (!n) return {};
    if (!n->is_string()) fail(key, "must be a string");
    return *n->value<std::string>();
  }
  /// The number at `key`, finite and 0 or of a magnitude in [kMinMagnitude, kMaxMagnitude].
  std::optional<double> number(const std::string& key, bool required, bool positive = false) const {
    const toml::node* n = t_.get(key);
    if (!n) {
      if (required) fail(key, "missing required field");
      return std::nullopt;
    }
    if (!n->is_number()) fail(key, "must be a number");
    double v = *n->value<double>();
    if (!std::isfinite(v)) fail(key, "must be finite");
    if (v != 0 && !(std::fabs(v) >= kMinMagnitude && std::fabs(v) <= kMaxMagnitude))
      fail(key, std::string(positive ? "must be within [1e-100, 1e100]"
                                     : "must be 0 or within [1e-100, 1e100] in magnitude") +
                    " (got " + toml_repr(v) + ")");
    return v;
  }
  double positive(const std::string& key) const {
    double v = *number(key, true, true);
    if (!(v > 0)) fail(key, "must be positive (got " + toml_repr(v) + ")");
    return v;
  }
  std::optional<double> optional_positive(const std::string& key) const {
    std::optional<double> v = number(key, false, true);
    if (v && !(*v > 0)) fail(key, "must be positive (got " + toml_repr(*v) + ")");
    return v;
  }
  std::vector<std::string> names(const std::string& key) const {
    std::vector<std::string> out;
    const toml::node* n = t_.get(key);
    if (!n) return out;
    const toml::array* a = n->as_array();
    if (!a) fail(key, "must be an array of names");
    for (const toml::node& e : *a) {
      auto v = e.value<std::string>();
      if (!e.is_string() || !v || !is_identifier(*v)) fail(key, "must be an array of names");
      out.push_back(*v);
    }
    return out;
  }
  void reject_unknown(const std::set<std::string>& known) const {
    for (const auto& [k, v] : t_) {
      std::string key(k.str());
      if (!known.count(key)) fail(key, "unknown field");
    }
  }
  static std::string too_long(const std::string& name) {
    return "'" + name.substr(0, 16) + "…' has " + std::to_string(name.size()) + " bytes; a name may have at most " +
           std::to_string(kMaxNameBytes);
  }
  static std::string toml_repr(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }

 private:
  const std::string& file_;
  const toml::table& t_;
  std::string where_;
  long line_;
};

// A number of the table and the field it came from, for messages.
struct Sourced {
  double value = 0;
  std::string field;  // e.g. "link[2].com"
  long line = 0;
};

// The kernels' constants are the inputs' products: the mass matrix's m·d_a·d_b and I (d a distance
// between two points of a link: its ends, centre of mass, joints and foot), gravity's m·g·d,
// the centre of mass' m·d and 1/Σm, summed over links with small rational factors. Each input is
// already bounded; this bounds the products conservatively, the smallest mass with the shortest
// distance and the total mass with the longest, so that every constant is finite and normal.
void check_kernel_constants(const LinkTable& lt, const toml::array& links, const toml::array& feet, long gravity_line) {
  const std::string& path = lt.file;
  auto field_of = [&](const toml::array& a, const std::string& kind, size_t i, const std::string& key) {
    const toml::table& t = *a[i].as_table();
    const toml::node* n = t.get(key);
    return Sourced{0, kind + "[" + std::to_string(i) + "]." + key,
                   static_cast<long>((n ? n->source() : t.source()).begin.line)};
  };
  // The points of each link, with their sources; the ends are always points.
  std::map<std::string, int> index;
  for (size_t i = 0; i < lt.links.size(); ++i) index[lt.links[i].name] = static_cast<int>(i);
  std::vector<std::vector<Sourced>> points(lt.links.size());
  auto add = [&](int link, double value, Sourced s) {
    s.value = value;
    points[link].push_back(std::move(s));
  };
  for (size_t i = 0; i < lt.links.size(); ++i) {
    const Link& L = lt.links[i];
    Sourced upper = field_of(links, "link", i, "length");
    upper.field = "the upper end of link[" + std::to_string(i) + "]";
    add(static_cast<int>(i), 0.0, upper);
    add(static_cast<int>(i), L.length, field_of(links, "link", i, "length"));
    add(static_cast<int>(i), L.com, field_of(links, "link", i, "com"));
    if (L.joint_at != 0) add(static_cast<int>(i), L.joint_at, field_of(links, "link", i, "joint_at"));
    if (L.parent_at) add(index.at(L.parent), *L.parent_at, field_of(links, "link", i, "parent_at"));
  }
  for (size_t f = 0; f < lt.feet.size(); ++f)
    if (lt.feet[f].at) add(index.at(lt.feet[f].link), *lt.feet[f].at, field_of(feet, "foot", f, "at"));

  // The shortest non-zero distance between two points of a link, the longest (a link's length),
  // the lightest link and the total mass.
  Sourced shortest, shortest_from, longest, lightest;
  double total_mass = 0;
  for (size_t i = 0; i < lt.links.size(); ++i) {
    std::vector<Sourced>& p = points[i];
    std::sort(p.begin(), p.end(), [](const Sourced& a, const Sourced& b) { return a.value < b.value; });
    for (size_t k = 1; k < p.size(); ++k) {
      const double d = p[k].value - p[k - 1].value;
      if (d > 0 && (shortest.field.empty() || d < shortest.value)) {
        shortest = p[k];
        shortest.value = d;
        shortest_from = p[k - 1];
      }
    }
    const Link& L = lt.links[i];
    if (longest.field.empty() || L.length > longest.value) {
      longest = field_of(links, "link", i, "length");
      longest.value = L.length;
    }
    if (lightest.field.empty() || L.mass < lightest.value) {
      lightest = field_of(links, "link", i, "mass");
      lightest.value = L.mass;
    }
    total_mass += L.mass;
  }
  auto repr = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", v);
    return std::string(b);
  };
  auto too_small = [](double v) { return !(v >= kMinConstant); };
  auto too_large = [](double v) { return !(v <= kMaxConstant); };
  const double g = lt.gravity, d = shortest.value, m = lightest.value, l = longest.value;
  const std::string normal = "; the kernels' constants must be normal doubles";
  if (!shortest.field.empty() && too_small(m * d * d))
    throw LinkTableError(path, shortest.line, shortest.field,
                         "lies only " + repr(d) + " m from " + shortest_from.field + ": with " + lightest.field +
                             " = " + repr(m) + " the kernels would hold mass × distance² = " + repr(m * d * d) +
                             ", below 2^-1000" + normal);
  if (too_large(total_mass * l * l))
    throw LinkTableError(path, longest.line, longest.field,
                         "with the links' total mass " + repr(total_mass) +
                             " the kernels would hold total mass × length² = " + repr(total_mass * l * l) +
                             ", above 2^1000" + normal);
  // (mass × gravity × distance cannot fall below 2^-1000 while mass × distance² does not: that
  // would take gravity below the distance and a mass below 1e-101, outside the inputs' range.)
  if (too_large(total_mass * g * l))
    throw LinkTableError(path, gravity_line, "model.gravity",
                         "with the links' total mass " + repr(total_mass) + " and " + longest.field + " = " + repr(l) +
                             " the kernels would hold total mass × gravity × length = " + repr(total_mass * g * l) +
                             ", above 2^1000" + normal);
}

}  // namespace

LinkTable parse_link_table(const std::string& text, const std::string& path) {
  LinkTable lt;
  lt.file = path;
  lt.content_hash = fnv1a_hex(text);
  prescan(text, path);
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw LinkTableError(path, static_cast<long>(e.source().begin.line), "toml", std::string(e.description()));
  }
  Reader top(path, root, "", 1);
  top.reject_unknown({"model", "link", "foot"});

  const toml::table* model = root["model"].as_table();
  if (!model)
    throw LinkTableError(path, top.line_of("model"), "model",
                         top.has("model") ? "must be a table ([model])" : "missing [model] table");
  Reader m(path, *model, "model.", static_cast<long>(model->source().begin.line));
  m.reject_unknown({"name", "description", "gravity", "trunk"});
  {
    const toml::node* n = model->get("name");
    if (!n || !n->is_string()) m.fail("name", n ? "must be a string" : "missing required field");
    lt.name = *n->value<std::string>();
    if (lt.name.empty()) m.fail("name", "must not be empty");
    for (char c : lt.name)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'))
        m.fail("name", "'" + lt.name + "' may hold only letters, digits, '_' and '-'");
    if (lt.name.size() > kMaxNameBytes) m.fail("name", Reader::too_long(lt.name));
    const std::string id = cpp_identifier(lt.name);
    if (const std::string why = identifier_problem(id); !why.empty())
      m.fail("name", "'" + lt.name + "' would be the C++ namespace '" + id + "' of the generated code, which " + why);
  }
  lt.description = m.text("description");
  lt.gravity = *m.number("gravity", true);
  if (!(lt.gravity >= 0)) m.fail("gravity", "must be non-negative (it acts along -y)");

  const toml::array* links = root["link"].as_array();
  if (!links || links->empty()) throw LinkTableError(path, top.line_of("link"), "link", "no [[link]] tables");
  // Every lookup by name goes through these maps, so that validation is O(n log n) in the links.
  std::map<std::string, int> link_of;  // link name → index
  std::map<std::string, long> joint_lines;
  for (size_t i = 0; i < links->size(); ++i) {
    const toml::table* t = (*links)[i].as_table();
    long line = static_cast<long>((*links)[i].source().begin.line);
    if (!t) throw LinkTableError(path, line, "link", "must be an array of tables");
    std::string where = "link[" + std::to_string(i) + "].";
    Reader r(path, *t, where, line);
    r.reject_unknown(
        {"name", "parent", "joint", "length", "com", "mass", "inertia", "joint_at", "parent_at", "torque_limit"});
    Link L;
    L.line = line;
    L.name = r.str("name", true);
    L.parent = r.str("parent", false);
    L.joint = r.str("joint", false);
    if (!L.parent.empty() && L.joint.empty()) r.fail("joint", "a link with a parent needs the joint's name");
    if (L.parent.empty() && !L.joint.empty()) r.fail("parent", "a link with a joint needs a parent");
    L.length = r.positive("length");
    L.mass = r.positive("mass");
    L.inertia = r.positive("inertia");
    L.com = *r.number("com", true);
    if (L.com < 0 || L.com > L.length)
      r.fail("com", "centre of mass " + Reader::toml_repr(L.com) + " m lies outside the link [0, " +
                        Reader::toml_repr(L.length) + "]");
    L.joint_at = r.number("joint_at", false).value_or(0.0);
    if (L.joint_at < 0 || L.joint_at > L.length) r.fail("joint_at", "lies outside the link");
    L.parent_at = r.number("parent_at", false);
    L.torque_limit = r.optional_positive("torque_limit");
    if (L.parent.empty() && L.torque_limit) r.fail("torque_limit", "the root link has no joint to a parent");
    if (L.parent.empty() && (r.has("joint_at") || r.has("parent_at")))
      r.fail(r.has("joint_at") ? "joint_at" : "parent_at", "the root link has no joint to a parent");
    if (const auto [at, added] = link_of.emplace(L.name, static_cast<int>(i)); !added)
      r.fail("name",
             "duplicate link '" + L.name + "' (first at line " + std::to_string(lt.links[at->second].line) + ")");
    if (!L.joint.empty()) {
      if (joint_lines.count(L.joint))
        r.fail("joint",
               "duplicate joint '" + L.joint + "' (first at line " + std::to_string(joint_lines[L.joint]) + ")");
      joint_lines[L.joint] = r.line_of("joint");
    }
    lt.links.push_back(L);
  }

  // Tree checks: known parents, exactly one root, no cycles.
  auto link_reader = [&](size_t i) {
    return Reader(path, *(*links)[i].as_table(), "link[" + std::to_string(i) + "].", lt.links[i].line);
  };
  const int n = static_cast<int>(lt.links.size());
  std::vector<int> parent(n, -1);
  int roots = 0;
  for (int i = 0; i < n; ++i) {
    const Link& L = lt.links[i];
    if (L.parent.empty()) {
      if (++roots > 1)
        link_reader(i).fail("parent", "a second root link '" + L.name + "': every link but one needs a parent");
      continue;
    }
    const auto p = link_of.find(L.parent);
    if (p == link_of.end()) link_reader(i).fail("parent", "unknown parent link '" + L.parent + "'");
    parent[i] = p->second;
    if (L.parent_at && (*L.parent_at < 0 || *L.parent_at > lt.links[p->second].length))
      link_reader(i).fail("parent_at", "lies outside the parent link '" + L.parent + "'");
  }
  // Walk up from each link in file order until the root or a link already known to reach it; a
  // walk that meets its own path is a cycle. Each link is walked over once: O(n) in all.
  enum class Mark : char { unknown, on_path, reaches_root };
  std::vector<Mark> mark(n, Mark::unknown);
  std::vector<int> path_links;
  for (int i = 0; i < n; ++i) {
    path_links.clear();
    int k = i;
    while (k >= 0 && mark[k] == Mark::unknown) {
      mark[k] = Mark::on_path;
      path_links.push_back(k);
      k = parent[k];
    }
    if (k >= 0 && mark[k] == Mark::on_path) {
      // The cycle is the part of the path from k on; name a few of its links.
      std::string cycle;
      const auto from = std::find(path_links.begin(), path_links.end(), k);
      int shown = 0;
      for (auto it = from; it != path_links.end() && shown < 6; ++it, ++shown) cycle += lt.links[*it].name + " -> ";
      cycle += path_links.end() - from > shown ? "..." : lt.links[k].name;
      link_reader(i).fail("parent", "the parent chain of '" + lt.links[i].name +
                                        (k == i ? "' is a cycle (" : "' runs into a cycle (") + cycle + ")");
    }
    for (int j : path_links) mark[j] = Mark::reaches_root;
  }
  if (roots == 0)
    throw LinkTableError(path, lt.links.front().line, "link", "no root link: the parent chains form a cycle");

  const toml::array* feet = root["foot"].as_array();
  if (!feet || feet->size() != 2)
    throw LinkTableError(path,
                         feet && !feet->empty() ? static_cast<long>(feet->source().begin.line) : top.line_of("foot"),
                         "foot", "exactly two [[foot]] tables are required");
  for (size_t i = 0; i < feet->size(); ++i) {
    const toml::table* t = (*feet)[i].as_table();
    long line = static_cast<long>((*feet)[i].source().begin.line);
    if (!t) throw LinkTableError(path, line, "foot", "must be an array of tables");
    Reader r(path, *t, "foot[" + std::to_string(i) + "].", line);
    r.reject_unknown({"name", "link", "ankle", "at", "coordinates", "ankle_torque_limit"});
    Foot f;
    f.line = line;
    f.name = r.str("name", true);
    if (f.name == "all") r.fail("name", "'all' is not a foot name: bipedgen --phase all means both feet");
    f.link = r.str("link", true);
    f.ankle = r.str("ankle", true);
    const auto found = link_of.find(f.link);
    if (found == link_of.end()) r.fail("link", "unknown link '" + f.link + "'");
    const int li = found->second;
    f.at = r.number("at", false);
    if (f.at && (*f.at < 0 || *f.at > lt.links[li].length)) r.fail("at", "lies outside the link '" + f.link + "'");
    if (joint_lines.count(f.ankle)) r.fail("ankle", "'" + f.ankle + "' is already the name of a joint");
    if (link_of.count(f.ankle)) r.fail("ankle", "'" + f.ankle + "' is already the name of a link");
    for (const Foot& g : lt.feet) {
      if (g.name == f.name) r.fail("name", "duplicate foot '" + f.name + "'");
      if (g.ankle == f.ankle) r.fail("ankle", "duplicate ankle '" + f.ankle + "'");
      if (g.link == f.link) r.fail("link", "both feet on link '" + f.link + "'");
    }
    f.coordinates = r.names("coordinates");
    f.ankle_torque_limit = r.optional_positive("ankle_torque_limit");
    if (r.has("coordinates")) {  // given, even as [], it must list every coordinate
      std::set<std::string> want;
      for (const Link& L : lt.links)
        if (!L.joint.empty()) want.insert(L.joint);
      want.insert(f.ankle);
      std::set<std::string> got(f.coordinates.begin(), f.coordinates.end());
      if (got.size() != f.coordinates.size()) r.fail("coordinates", "lists a joint twice");
      if (got != want)
        r.fail("coordinates", "must list exactly the table's joints and this foot's ankle '" + f.ankle + "'");
    }
    lt.feet.push_back(f);
  }
  // Names become identifiers and files of the generated code: the variants bipedgen emits by default
  // (each support phase's full model, and each of its joints free and locked) must each have names
  // that are identifiers and that no other variant has.
  OutputNames names;
  for (size_t f = 0; f < lt.feet.size(); ++f) {
    const Foot& foot = lt.feet[f];
    const Reader fr(path, *(*feet)[f].as_table(), "foot[" + std::to_string(f) + "].", foot.line);
    const std::string phase = phase_name(foot.name);
    if (const std::string why = names.add_variant(
            phase, "the full model of foot '" + foot.name + "' (line " + std::to_string(fr.line_of("name")) + ")");
        !why.empty())
      fr.fail("name", why);
    auto add_joint = [&](const std::string& joint, const Reader& r, const std::string& key) {
      for (bool locked : {false, true}) {
        const std::string origin = std::string("the ") + (locked ? "locked" : "free") + " variant of joint '" + joint +
                                   "' (line " + std::to_string(r.line_of(key)) + ") in the " + phase + " support phase";
        if (const std::string why = names.add_variant(passive_variant_name(phase, locked, {joint}), origin);
            !why.empty())
          r.fail(key, why);
      }
    };
    for (size_t i = 0; i < lt.links.size(); ++i)
      if (!lt.links[i].joint.empty()) add_joint(lt.links[i].joint, link_reader(i), "joint");
    add_joint(foot.ankle, fr, "ankle");
  }
  lt.trunk = m.str("trunk", false);
  if (m.has("trunk")) {
    if (!link_of.count(lt.trunk)) m.fail("trunk", "unknown link '" + lt.trunk + "'");
  } else {
    // The root link is the trunk when the feet's links descend from it through different
    // children, i.e. the two legs meet there; a table rooted elsewhere (at a leg, say) names it.
    const int root = static_cast<int>(std::find(parent.begin(), parent.end(), -1) - parent.begin());
    auto leg_of = [&](int link) {
      while (link >= 0 && parent[link] != root && link != root) link = parent[link];
      return link;
    };
    const int a = leg_of(link_of.at(lt.feet[0].link)), b = leg_of(link_of.at(lt.feet[1].link));
    if (a != root && b != root && a != b) lt.trunk = lt.links[root].name;
  }
  check_kernel_constants(lt, *links, *feet, m.line_of("gravity"));
  return lt;
}

void check_model_size(const LinkTable& table) {
  if (table.links.size() > static_cast<size_t>(kMaxLinks))
    throw LinkTableError(table.file, table.links[kMaxLinks].line, "link",
                         "the table has " + std::to_string(table.links.size()) +
                             " links; bipedgen derives models of at most " + std::to_string(kMaxLinks) +
                             " (kMaxLinks, generator/model/limits.h)");
}

LinkTable read_link_table(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw LinkTableError(path, 0, "file", "is a directory, not a link table");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LinkTableError(path, 0, "file", "cannot open");
  // Read at most one byte more than a table may have: a device or pipe that never ends is refused too.
  std::string text;
  char buf[1 << 16];
  while (text.size() <= kMaxTableBytes && in.read(buf, sizeof buf).gcount() > 0)
    text.append(buf, static_cast<size_t>(in.gcount()));
  if (in.bad()) throw LinkTableError(path, 0, "file", "cannot read");
  if (text.size() > kMaxTableBytes)
    throw LinkTableError(
        path, 0, "file",
        "is larger than the " + std::to_string(kMaxTableBytes) + " bytes (8 MiB) a link table may have");
  return parse_link_table(text, path);
}

}  // namespace bipedlqr::gen
