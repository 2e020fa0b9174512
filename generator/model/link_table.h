// The link table: a planar tree of rigid links joined by revolute joints, with two feet.
// Read from TOML (format documented in README.md, "Link tables"); every validation error names the
// file, the line and the field. Units: SI. Positions along a link are distances from its upper end
// in the home pose (every link vertical).
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "generator/model/output_names.h"

namespace bipedlqr::gen {

/// A malformed or non-physical link table. what() reads "<file>:<line>: <field>: <problem>".
class LinkTableError : public std::runtime_error {
 public:
  LinkTableError(const std::string& file, long line, const std::string& field, const std::string& problem);
  const std::string& file() const { return file_; }
  long line() const { return line_; }
  const std::string& field() const { return field_; }

 private:
  std::string file_;
  long line_;
  std::string field_;
};

struct Link {
  std::string name;
  std::string parent;                  ///< empty for the table's root link
  std::string joint;                   ///< the revolute joint to the parent (empty for the root)
  double length = 0;                   ///< m, upper end to lower end
  double com = 0;                      ///< m, centre of mass measured from the upper end, in [0, length]
  double mass = 0;                     ///< kg, > 0
  double inertia = 0;                  ///< kg·m² about the centre of mass, > 0
  double joint_at = 0;                 ///< m from this link's upper end where the joint to the parent sits
  std::optional<double> parent_at;     ///< m from the parent's upper end; default: the parent's lower end
  std::optional<double> torque_limit;  ///< N·m, > 0: the joint's actuator limit, if known
  long line = 0;                       ///< source line of the [[link]] table, for messages
};

struct Foot {
  std::string name;                          ///< names the support phase "<name>_ssp"
  std::string link;                          ///< the link whose end touches the ground
  std::string ankle;                         ///< the foot-ground joint, a coordinate only while this foot is the stance
  std::optional<double> at;                  ///< m from the link's upper end; default: its lower end
  std::vector<std::string> coordinates;      ///< optional order of this phase's coordinates
  std::optional<double> ankle_torque_limit;  ///< N·m, > 0: the ankle actuator's limit, if known
  long line = 0;
};

struct LinkTable {
  std::string file;  ///< path as given
  std::string name;  ///< model name (C++ namespace after '-' → '_')
  std::string description;
  std::string content_hash;  ///< FNV-1a 64 of the file's bytes, hex
  double gravity = 9.81;     ///< m/s², acting along −y
  std::vector<Link> links;   ///< in file order
  std::vector<Foot> feet;    ///< exactly two
  /// The link whose tilt and lower end's height tell a fall (the simulator's fall detection):
  /// [model] trunk, else the root link when the two feet hang from different links attached to it
  /// (the legs branch from it); empty when the table names none and none can be derived.
  std::string trunk;

  int link_index(const std::string& name) const;  ///< −1 if absent
};

/// Parses and validates a link table. Throws LinkTableError.
LinkTable read_link_table(const std::string& path);
/// Same, from a string (path is used in messages only).
LinkTable parse_link_table(const std::string& text, const std::string& path);

/// Throws LinkTableError, naming the limit and the table's size, when the table has more links
/// than the symbolic stage derives (kMaxLinks, generator/model/limits.h). Validation accepts any
/// size; bipedgen calls this before any derivation work.
void check_model_size(const LinkTable& table);

}  // namespace bipedlqr::gen
