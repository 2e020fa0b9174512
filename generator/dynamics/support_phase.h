// A support phase: the link table's tree re-rooted at one foot, with its generalized coordinates
// (relative joint angles, measured outward from the stance foot, all in one rotational sense) and
// the Euler–Lagrange model derived from it in the TrigPoly canonical form.
//
// Geometry: in the home pose every link is vertical, its upper end above its lower end. A point at
// distance s from a link's upper end sits at p(s) = p(s_in) + (s − s_in)·(sin φ, −cos φ), where
// s_in is the link's inner joint (toward the stance foot) and φ its absolute angle, the sum of the
// coordinates on the path from the stance foot (the stance ankle first). x points forward, y up.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "generator/model/link_table.h"
#include "generator/symbolic/trig_poly.h"

namespace bipedlqr::gen {

struct PhaseLink {
  int link = -1;           ///< index into LinkTable::links
  int inner = -1;          ///< index into SupportPhase::links of the link toward the stance foot
  int joint = -1;          ///< coordinate index of the joint to `inner` (the ankle for the stance link)
  std::vector<int> angle;  ///< absolute angle as an integer combination of the coordinates
};

/// Polynomial variables of a phase's TrigSpace: the link parameters, then q̇, then q̈, then the
/// body rates ω and accelerations α. The derivation uses only the first three; ω_i and α_i are the
/// absolute angular velocity and acceleration of the body whose inner joint is coordinate i, which
/// the emitter substitutes for q̇ and q̈ (q̇_i = ω_i − ω_inner) to print kernels in the body frame.
struct PhaseVariables {
  std::vector<std::string> param_names;  ///< mass_<link>, inertia_<link>, length_<link>, com_<link>, gravity
  std::vector<double> param_values;
  int num_params() const { return static_cast<int>(param_names.size()); }
  int n = 0;
  int qd(int i) const { return num_params() + i; }
  int qdd(int i) const { return num_params() + n + i; }
  int omega(int i) const { return num_params() + 2 * n + i; }
  int alpha(int i) const { return num_params() + 3 * n + i; }
  int num_vars() const { return num_params() + 4 * n; }
};

struct SupportPhase {
  std::string name;                       ///< "<foot>_ssp"
  int stance_foot = -1, swing_foot = -1;  ///< indices into LinkTable::feet
  std::vector<std::string> coordinates;   ///< joint names, in coordinate order
  std::vector<PhaseLink> links;           ///< breadth-first from the stance link

  std::shared_ptr<sym::TrigSpace> space;
  PhaseVariables vars;

  // The model, as exact TrigPolys in the parameters, q̇ and q (row-major n×n where a matrix).
  std::vector<sym::TrigPoly> mass_matrix;
  std::vector<sym::TrigPoly> coriolis_matrix;
  std::vector<sym::TrigPoly> gravity;
  std::vector<sym::TrigPoly> bias;  ///< C(q, q̇) q̇ + g(q)
  std::unique_ptr<sym::TrigPoly> kinetic_energy, potential_energy;

  // Kinematics: (x, y) of each named point; link end points; whole-body mass moment.
  std::vector<std::string> point_names;  ///< the coordinates' joints, then the swing ankle (swing foot)
  std::vector<sym::TrigPoly> point_x, point_y;
  std::vector<sym::TrigPoly> link_top_x, link_top_y, link_bottom_x, link_bottom_y;  ///< table link order
  std::unique_ptr<sym::TrigPoly> mass_moment_x, mass_moment_y, total_mass;          ///< CoM = Σ m p / Σ m

  int n() const { return static_cast<int>(coordinates.size()); }
  int coordinate_index(const std::string& joint) const;  ///< −1 if not a coordinate of this phase
};

/// Re-roots the table at feet[stance_foot] and derives D, C, g, b, T, V and the kinematics.
SupportPhase derive_support_phase(const LinkTable& table, int stance_foot);

}  // namespace bipedlqr::gen
