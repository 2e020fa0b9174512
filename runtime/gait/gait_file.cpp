#include "runtime/gait/gait_file.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/common/toml_prescan.h"

namespace bipedlqr::gait {

namespace {

// Far above any gait (a joint is ~100 bytes) and far below what strains the parser.
constexpr TomlLimits kGaitLimits{std::size_t{1} << 20, std::size_t{4} << 10, 8, 8};
// An angle beyond a few turns is a unit slip (degrees for radians), not a gait.
constexpr double kMaxAngle = 2 * 3.14159265358979323846;

long line_of(const toml::node& n) { return static_cast<long>(n.source().begin.line); }

[[noreturn]] void fail(const std::string& source, long line, const std::string& key, const std::string& problem) {
  throw InvalidArgument(source + ":" + std::to_string(line) + ": " + key + ": " + problem);
}

double number(const std::string& source, const toml::table& t, long table_line, const std::string& where,
              const char* key, bool required) {
  const toml::node* n = t.get(key);
  if (!n) {
    if (required) fail(source, table_line, where + "." + key, "missing");
    return 0;
  }
  std::optional<double> v = n->value<double>();
  if (!n->is_number() || !v) fail(source, line_of(*n), where + "." + key, "must be a number");
  if (!std::isfinite(*v)) fail(source, line_of(*n), where + "." + key, "must be finite");
  if (std::string(key).find("_rad_s") == std::string::npos && std::abs(*v) > kMaxAngle)
    fail(source, line_of(*n), where + "." + key,
         format_number(*v) + " rad lies beyond ±2π (angles are in radians, relative as in the link table)");
  return *v;
}

}  // namespace

GaitFile parse_gait_file(const std::string& text, const std::string& source) {
  if (const auto p = toml_shape_problem(text, kGaitLimits, "a gait file")) fail(source, p->line, p->field, p->problem);
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    fail(source, static_cast<long>(e.source().begin.line), "toml", std::string(e.description()));
  }
  GaitFile f;
  f.source = source;
  for (const auto& [k, v] : root)
    if (k.str() != "phase" && k.str() != "joint")
      fail(source, line_of(v), std::string(k.str()), "unknown key (a gait file has phase and [[joint]] tables)");
  const toml::node* phase = root.get("phase");
  if (!phase) fail(source, 1, "phase", "missing (the support phase the conditions describe, e.g. \"right_ssp\")");
  if (!phase->is_string() || phase->as_string()->get().empty())
    fail(source, line_of(*phase), "phase", "must be a non-empty string");
  f.phase = phase->as_string()->get();
  const toml::node* joints = root.get("joint");
  if (!joints || !joints->is_array_of_tables() || joints->as_array()->empty())
    fail(source, joints ? line_of(*joints) : 1, "joint", "at least one [[joint]] table is required");
  const toml::array& list = *joints->as_array();
  const auto count = static_cast<Eigen::Index>(list.size());
  GaitConditions& c = f.conditions;
  c.q0.resize(count);
  c.qf.resize(count);
  c.qd0.resize(count);
  c.qdf.resize(count);
  std::set<std::string> seen;
  for (Eigen::Index i = 0; i < count; ++i) {
    const toml::table& t = *list[static_cast<std::size_t>(i)].as_table();
    const long line = line_of(t);
    const std::string where = "joint[" + std::to_string(i) + "]";
    for (const auto& [k, v] : t) {
      const std::string key(k.str());
      if (key != "name" && key != "q0_rad" && key != "qf_rad" && key != "qd0_rad_s" && key != "qdf_rad_s")
        fail(source, line_of(v), where + "." + key, "unknown key (name, q0_rad, qf_rad, qd0_rad_s, qdf_rad_s)");
    }
    const toml::node* name = t.get("name");
    if (!name || !name->is_string() || name->as_string()->get().empty())
      fail(source, name ? line_of(*name) : line, where + ".name", "a non-empty string naming a coordinate is required");
    const std::string joint = name->as_string()->get();
    if (!seen.insert(joint).second) fail(source, line_of(*name), where + ".name", "'" + joint + "' appears twice");
    c.joint_names.push_back(joint);
    c.q0[i] = number(source, t, line, where, "q0_rad", true);
    c.qf[i] = number(source, t, line, where, "qf_rad", true);
    c.qd0[i] = number(source, t, line, where, "qd0_rad_s", false);
    c.qdf[i] = number(source, t, line, where, "qdf_rad_s", false);
  }
  return f;
}

GaitFile read_gait_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open the gait file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw IoError(path + ": cannot read the gait file");
  return parse_gait_file(text.str(), path);
}

GaitConditions gait_for_phase(const GaitFile& file, const std::string& phase,
                              const std::vector<std::string>& coordinates) {
  GaitConditions c;
  if (phase == file.phase) {
    c = file.conditions;
  } else if (mirror_joint_name(file.phase) == phase) {
    c = mirror(file.conditions);
  } else {
    throw InvalidArgument(file.source + ": the gait describes " + file.phase + ", which is neither " + phase +
                          " nor its mirror");
  }
  std::string missing, extra;
  for (const std::string& q : coordinates)
    if (std::find(c.joint_names.begin(), c.joint_names.end(), q) == c.joint_names.end())
      missing += (missing.empty() ? "" : ", ") + q;
  for (const std::string& j : c.joint_names)
    if (std::find(coordinates.begin(), coordinates.end(), j) == coordinates.end())
      extra += (extra.empty() ? "" : ", ") + j;
  if (!missing.empty() || !extra.empty())
    throw InvalidArgument(file.source + ": the gait's joints do not match " + phase + "'s coordinates" +
                          (missing.empty() ? "" : "; missing: " + missing) +
                          (extra.empty() ? "" : "; not coordinates of " + phase + ": " + extra));
  return reorder(c, coordinates);
}

std::string gait_file_template(const std::string& model, const std::string& phase,
                               const std::vector<std::string>& coordinates) {
  std::ostringstream o;
  o << "# bipedlqr gait for model " << model << ": the boundary conditions of one single-support phase\n"
    << "# (thesis eq. 2), a cubic per joint between them; the other phase walks their mirror (right <-> left).\n"
    << "# Angles in rad (relative joint angles, as in the link table), velocities in rad/s; t_f is --ssp.\n"
    << "phase = \"" << phase << "\"\n";
  for (const std::string& q : coordinates)
    o << "\n[[joint]]\nname = \"" << q << "\"\nq0_rad = 0.0\nqf_rad = 0.0\nqd0_rad_s = 0.0\nqdf_rad_s = 0.0\n";
  return o.str();
}

}  // namespace bipedlqr::gait
