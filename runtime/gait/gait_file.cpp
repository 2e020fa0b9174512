#include "runtime/gait/gait_file.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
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

const char* const kDesignNumbers[] = {"cost",
                                      "passive_fit_error_rad",
                                      "torque_limit_nm",
                                      "landing_speed_m_s",
                                      "max_trunk_tilt_rad",
                                      "samples",
                                      "max_evaluations",
                                      "thesis_gait_cost",
                                      "step_length_m",
                                      "duration_s",
                                      "speed_m_s",
                                      "degree",
                                      "clearance_m",
                                      "min_clearance_m",
                                      "min_normal_force_n",
                                      "normal_force_margin_n",
                                      "max_friction_ratio",
                                      "friction",
                                      "max_torque_ratio",
                                      "periodicity_error",
                                      "landing_velocity_m_s",
                                      "seed",
                                      "starts",
                                      "evaluations",
                                      "max_violation"};

GaitDesignRecord parse_design(const std::string& source, const toml::node& node) {
  if (!node.is_table()) fail(source, line_of(node), "design", "must be a table");
  GaitDesignRecord r;
  for (const auto& [k, v] : *node.as_table()) {
    const std::string key(k.str()), where = "design." + key;
    if (key == "model" || key == "objective" || key == "free_joint") {
      if (!v.is_string()) fail(source, line_of(v), where, "must be a string");
      (key == "model" ? r.model : key == "objective" ? r.objective : r.free_joint) = v.as_string()->get();
    } else if (key == "feasible") {
      if (!v.is_boolean()) fail(source, line_of(v), where, "must be true or false");
      r.feasible = v.as_boolean()->get();
    } else if (std::find_if(std::begin(kDesignNumbers), std::end(kDesignNumbers),
                            [&](const char* n) { return key == n; }) != std::end(kDesignNumbers)) {
      const std::optional<double> x = v.value<double>();
      if (!v.is_number() || !x) fail(source, line_of(v), where, "must be a number");
      if (!std::isfinite(*x)) fail(source, line_of(v), where, "must be finite");
      r.figures.emplace_back(key, *x);
    } else {
      fail(source, line_of(v), where, "unknown key (model, objective, feasible, cost, step_length_m, …)");
    }
  }
  return r;
}

std::string exact(double v) { return format_number(v, 17); }

}  // namespace

// The [[joint]] tables of `table` (the file's, or its [next]'s: `prefix` "next."), with the file's
// duration_s for a Bézier gait.
GaitConditions parse_joints(const std::string& source, const toml::table& table, long table_line,
                            const std::string& prefix, const toml::node* duration) {
  const toml::node* joints = table.get("joint");
  if (!joints || !joints->is_array_of_tables() || joints->as_array()->empty())
    fail(source, joints ? line_of(*joints) : table_line, prefix + "joint",
         "at least one [[" + prefix + "joint]] table is required");
  const toml::array& list = *joints->as_array();
  const auto count = static_cast<Eigen::Index>(list.size());
  GaitConditions c;
  c.q0.resize(count);
  c.qf.resize(count);
  c.qd0.resize(count);
  c.qdf.resize(count);
  std::set<std::string> seen;
  // A Bézier gait: every joint has bezier_rad, of one length, and the file a duration_s.
  const toml::node* first_bezier = list[0].is_table() ? list[0].as_table()->get("bezier_rad") : nullptr;
  const bool bezier = first_bezier != nullptr;
  std::vector<std::vector<double>> alphas;
  for (Eigen::Index i = 0; i < count; ++i) {
    const toml::table& t = *list[static_cast<std::size_t>(i)].as_table();
    const long line = line_of(t);
    const std::string where = prefix + "joint[" + std::to_string(i) + "]";
    for (const auto& [k, v] : t) {
      const std::string key(k.str());
      if (key != "name" && key != "q0_rad" && key != "qf_rad" && key != "qd0_rad_s" && key != "qdf_rad_s" &&
          key != "bezier_rad")
        fail(source, line_of(v), where + "." + key,
             "unknown key (name, q0_rad, qf_rad, qd0_rad_s, qdf_rad_s; or name, bezier_rad)");
      if (bezier && key != "name" && key != "bezier_rad")
        fail(source, line_of(v), where + "." + key,
             "a Bezier gait gives bezier_rad only (joint[0] has bezier_rad): not both kinds");
      if (!bezier && key == "bezier_rad")
        fail(source, line_of(v), where + "." + key,
             "joint[0] gives boundary conditions: every joint gives the same kind (bezier_rad in all or none)");
    }
    const toml::node* name = t.get("name");
    if (!name || !name->is_string() || name->as_string()->get().empty())
      fail(source, name ? line_of(*name) : line, where + ".name", "a non-empty string naming a coordinate is required");
    const std::string joint = name->as_string()->get();
    if (!seen.insert(joint).second) fail(source, line_of(*name), where + ".name", "'" + joint + "' appears twice");
    c.joint_names.push_back(joint);
    if (bezier) {
      const toml::node* b = t.get("bezier_rad");
      if (!b) fail(source, line, where + ".bezier_rad", "missing (joint[0] gives bezier_rad: every joint does)");
      const toml::array* a = b->as_array();
      if (!a) fail(source, line_of(*b), where + ".bezier_rad", "must be an array of numbers");
      const int m = static_cast<int>(a->size()) - 1;
      if (m < 1 || m > kMaxBezierDegree)
        fail(source, line_of(*b), where + ".bezier_rad",
             std::to_string(a->size()) + " coefficients: a Bezier degree from 1 to " +
                 std::to_string(kMaxBezierDegree) + " has 2 to " + std::to_string(kMaxBezierDegree + 1));
      if (!alphas.empty() && alphas.front().size() != a->size())
        fail(source, line_of(*b), where + ".bezier_rad",
             std::to_string(a->size()) + " coefficients where joint[0] has " + std::to_string(alphas.front().size()) +
                 " (one degree for every joint)");
      std::vector<double> alpha;
      for (const toml::node& e : *a) {
        const std::optional<double> v = e.value<double>();
        const std::string at = where + ".bezier_rad[" + std::to_string(alpha.size()) + "]";
        if (!e.is_number() || !v) fail(source, line_of(e), at, "must be a number");
        if (!std::isfinite(*v)) fail(source, line_of(e), at, "must be finite");
        if (std::abs(*v) > kMaxAngle)
          fail(source, line_of(e), at,
               format_number(*v) + " rad lies beyond ±2π (angles are in radians, relative as in the link table)");
        alpha.push_back(*v);
      }
      alphas.push_back(std::move(alpha));
      continue;
    }
    c.q0[i] = number(source, t, line, where, "q0_rad", true);
    c.qf[i] = number(source, t, line, where, "qf_rad", true);
    c.qd0[i] = number(source, t, line, where, "qd0_rad_s", false);
    c.qdf[i] = number(source, t, line, where, "qdf_rad_s", false);
  }
  if (bezier) {
    if (!duration)
      fail(source, line_of(*first_bezier), "duration_s",
           "missing: a Bezier gait gives the SSP duration t_f it was designed for");
    const std::optional<double> T = duration->value<double>();
    if (!duration->is_number() || !T) fail(source, line_of(*duration), "duration_s", "must be a number");
    if (!std::isfinite(*T) || *T < 1e-3 || *T > 100)
      fail(source, line_of(*duration), "duration_s", format_number(*T) + " s must lie in [0.001, 100] s");
    Eigen::MatrixXd b(count, static_cast<Eigen::Index>(alphas.front().size()));
    for (Eigen::Index i = 0; i < count; ++i)
      for (Eigen::Index k = 0; k < b.cols(); ++k)
        b(i, k) = alphas[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)];
    return bezier_conditions(c.joint_names, std::move(b), *T);
  } else if (duration) {
    fail(source, line_of(*duration), "duration_s",
         "applies to a Bezier gait (bezier_rad); boundary conditions fit any t_f (--ssp)");
  }
  return c;
}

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
    if (k.str() != "phase" && k.str() != "joint" && k.str() != "duration_s" && k.str() != "design" && k.str() != "next")
      fail(source, line_of(v), std::string(k.str()),
           "unknown key (a gait file has phase, duration_s, [[joint]] tables, a [next] and a [design] table)");
  const toml::node* phase = root.get("phase");
  if (!phase) fail(source, 1, "phase", "missing (the support phase the conditions describe, e.g. \"right_ssp\")");
  if (!phase->is_string() || phase->as_string()->get().empty())
    fail(source, line_of(*phase), "phase", "must be a non-empty string");
  f.phase = phase->as_string()->get();
  const toml::node* duration = root.get("duration_s");
  f.conditions = parse_joints(source, root, 1, "", duration);
  if (const toml::node* next = root.get("next")) {
    if (!next->is_table()) fail(source, line_of(*next), "next", "must be a table ([next])");
    const toml::table& t = *next->as_table();
    for (const auto& [k, v] : t)
      if (k.str() != "phase" && k.str() != "joint")
        fail(source, line_of(v), "next." + std::string(k.str()), "unknown key (phase and [[next.joint]] tables)");
    const toml::node* np = t.get("phase");
    if (!np || !np->is_string() || np->as_string()->get().empty() || np->as_string()->get() == f.phase)
      fail(source, np ? line_of(*np) : line_of(t), "next.phase",
           "the other support phase's name is required (not " + f.phase + ")");
    f.next_phase = np->as_string()->get();
    f.next = parse_joints(source, t, line_of(t), "next.", duration);
    if (f.next->is_bezier() != f.conditions.is_bezier() ||
        (f.next->is_bezier() && f.next->bezier.cols() != f.conditions.bezier.cols()))
      fail(source, line_of(t), "next.joint", "the next step's gait must be of the first's kind and degree");
  }
  if (const toml::node* d = root.get("design")) f.design = parse_design(source, *d);
  return f;
}

GaitFile read_gait_file(const std::string& path) {
  // A device or a pipe (/dev/zero, a FIFO) would never end: only a regular file is read, and no
  // more of it than the pre-scan's limit takes.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw IoError(path + ": " + (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file") +
                  " (a gait file is a TOML file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open the gait file");
  std::string text(kGaitLimits.max_bytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw IoError(path + ": cannot read the gait file");
  text.resize(static_cast<std::size_t>(in.gcount()));
  return parse_gait_file(text, path);
}

GaitConditions gait_for_phase(const GaitFile& file, const std::string& phase,
                              const std::vector<std::string>& coordinates) {
  GaitConditions c;
  if (phase == file.phase) {
    c = file.conditions;
  } else if (file.next && phase == file.next_phase) {
    c = *file.next;
  } else if (file.next) {
    throw InvalidArgument(file.source + ": the gait describes " + file.phase + " and " + file.next_phase + ", not " +
                          phase);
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

std::string gait_file_text(const GaitFile& file, const std::string& header) {
  const GaitConditions& c = file.conditions;
  validate_gait_conditions(c, "gait_file_text");
  std::ostringstream o;
  std::istringstream lines(header);
  for (std::string line; std::getline(lines, line);) o << "# " << line << "\n";
  o << "phase = \"" << file.phase << "\"\n";
  if (c.is_bezier()) o << "duration_s = " << exact(c.duration) << "\n";
  // The [[joint]] tables of one step's conditions ("joint", or "next.joint" for the [next] step).
  auto write_joints = [&](const GaitConditions& g, const char* table) {
    for (std::size_t j = 0; j < g.joint_names.size(); ++j) {
      const auto i = static_cast<Eigen::Index>(j);
      o << "\n[[" << table << "]]\nname = \"" << g.joint_names[j] << "\"\n";
      if (g.is_bezier()) {
        o << "bezier_rad = [";
        for (Eigen::Index k = 0; k < g.bezier.cols(); ++k) o << (k ? ", " : "") << exact(g.bezier(i, k));
        o << "]\n";
      } else {
        o << "q0_rad = " << exact(g.q0[i]) << "\nqf_rad = " << exact(g.qf[i]) << "\nqd0_rad_s = " << exact(g.qd0[i])
          << "\nqdf_rad_s = " << exact(g.qdf[i]) << "\n";
      }
    }
  };
  write_joints(c, "joint");
  if (file.next) {
    validate_gait_conditions(*file.next, "gait_file_text (next)");
    o << "\n[next]\nphase = \"" << file.next_phase << "\"\n";
    write_joints(*file.next, "next.joint");
  }
  if (file.design) {
    const GaitDesignRecord& d = *file.design;
    o << "\n[design]\nmodel = \"" << d.model << "\"\nobjective = \"" << d.objective << "\"\n";
    if (!d.free_joint.empty()) o << "free_joint = \"" << d.free_joint << "\"\n";
    o << "feasible = " << (d.feasible ? "true" : "false") << "\n";
    for (const auto& [key, value] : d.figures) {
      if (!std::isfinite(value)) throw InvalidArgument("gait_file_text: design." + key + " is not finite");
      o << key << " = " << exact(value) << "\n";
    }
  }
  return o.str();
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
