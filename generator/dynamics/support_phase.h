// A support phase: the link table's tree re-rooted at one foot, with its generalized coordinates
// (relative joint angles, measured outward from the stance foot, all in one rotational sense) and
// its model in the TrigPoly canonical form: the body-frame inertia couplings and gravity moments of
// the links (from which the emitter prints every dynamics kernel) and the kinematics.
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

  // The model in the body frame, built from the tree directly (no Lagrangian is expanded): with φ_k
  // the absolute angle of phase link k (links[k].angle) and, on each link, the levers from its inner
  // joint to its centre of mass and to its children's joints,
  //   kinetic energy  T = ½ Σ_{g,h} K_gh cos(φ_g − φ_h) φ̇_g φ̇_h,   potential energy  V = −Σ_k G_k cos φ_k,
  // so that the link-frame mass matrix is K_gh cos(φ_g − φ_h) and the link-frame bias is
  // Σ_h K_gh sin(φ_g − φ_h) φ̇_h² + G_g sin φ_g (thesis eq. 9–16). Every K_gh and G_k is a polynomial
  // in the link parameters alone; K_gh = 0 unless one of g, h is an ancestor of the other (or g = h).
  //   K_kk = I_k + m_k c_k² + Σ_{child j} e_kj² M_j,   K_gh = e_g,j S_h  (g an ancestor of h, j its child toward h),
  //   S_k = m_k c_k + Σ_{child j} e_kj M_j,   M_k = m_k + Σ_{child j} M_j,   G_k = gravity · S_k,
  // with c_k the lever to the centre of mass and e_kj the lever to child j's joint (m along the link
  // from the inner joint, in its home-pose direction), M_k the subtree's mass and S_k its first moment.
  std::vector<std::vector<sym::TrigPoly>> coupling;  ///< K, links × links (phase link order)
  /// Per phase link, polynomials in the parameters: c_k (to the centre of mass), e (from the inner
  /// link's inner joint to this link's joint, zero for the stance link), mass and inertia.
  std::vector<sym::TrigPoly> lever_com, lever_joint, link_mass, link_inertia;
  std::unique_ptr<sym::TrigPoly> gravity_constant;  ///< the gravity parameter, m/s²
  std::vector<sym::TrigPoly> gravity_moment;        ///< G, per phase link
  std::vector<std::vector<bool>> related;           ///< g is h, or an ancestor or descendant of h
  std::unique_ptr<sym::TrigPoly> potential_energy;

  // Kinematics: (x, y) of each named point; link end points; whole-body mass moment.
  std::vector<std::string> point_names;  ///< the coordinates' joints, then the swing ankle (swing foot)
  std::vector<sym::TrigPoly> point_x, point_y;
  std::vector<sym::TrigPoly> link_top_x, link_top_y, link_bottom_x, link_bottom_y;  ///< table link order
  std::unique_ptr<sym::TrigPoly> mass_moment_x, mass_moment_y, total_mass;          ///< CoM = Σ m p / Σ m

  int n() const { return static_cast<int>(coordinates.size()); }
  int coordinate_index(const std::string& joint) const;  ///< −1 if not a coordinate of this phase
};

/// Re-roots the table at feet[stance_foot] and derives the couplings, gravity moments, V and the
/// kinematics. The work and the size of the result grow as links² (the couplings of related links).
SupportPhase derive_support_phase(const LinkTable& table, int stance_foot);

}  // namespace bipedlqr::gen
