// A compliant ground for the points of the biped other than its stance foot: a spring, a damper and
// regularized Coulomb friction on every point below the ground line y = 0 (x forward, y up; the
// stance foot, pinned at the origin, carries the model's own constraint). Without it the ground is
// rigid at the stance foot only, and the swing side's points pass through it (they are reported,
// runtime/walk/ground_contact.h); with it a dragged foot or a falling free shank rests on it.
//
// The force law on a point at height y < 0 (depth d = −y > 0) moving at (v_x, v_y), ḋ = −v_y:
//     F_n = max(0, k d + c ḋ)                  (Kelvin–Voigt, cut at zero: it never pulls the point down)
//     F_t = −μ F_n tanh(v_x / v_s)             (Coulomb's law, regularized over the slip velocity v_s)
// and no force at y ≥ 0. A linear spring makes the statics plain (a weight W rests at d = W / k);
// the price is a force that starts at c ḋ when a point arrives at speed, a jump the adaptive
// integrators resolve with a few rejected steps. The generalized force on the coordinates is
// τ_c = Σ_p J_pᵀ F_p, J_p = ∂p/∂q the point's Jacobian.
//
// The defaults suit the default model (leines2010: 77.0 kg, a weight W = 755 N):
//   k = 1e5 N/m: the whole weight on one point sinks d = W/k = 7.5 mm, a swing foot or shank carrying
//     a tenth of it under 1 mm; the free swing shank (about 1.2 kg effective at its foot) rings at
//     √(k/m) ≈ 290 rad/s, which RK4's default step of 1e-4 s resolves.
//   c = 1e3 N·s/m: above critical (2√(k m) ≈ 700 N·s/m) for the shank's 1.2 kg, 0.7 of it for 5 kg, so
//     that a light link lands without bouncing; 0.18 of critical for the whole body on one point.
//   μ = 0.6: a shoe on a dry floor (0.5 … 1).
//   v_s = 0.01 m/s: below it friction is viscous (a sticking point creeps at most v_s); its stiffness
//     μ F_n / v_s is the contact's fastest rate (6000 N·s/m at F_n = 100 N).
// The implicit integrators (rodas, bdf) take the contact's Jacobian (ContactDynamics::add_jacobian);
// rk4 and dopri5 need steps below about 2.8 m/|∂F/∂v| and 2.8 √(m/k) of the lightest point in contact
// (m its effective mass): ~1e-4 s and below for a point pressed hard by its friction.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "runtime/model/model_registry.h"

namespace bipedlqr {

/// What the ground is under the biped's points other than its stance foot.
enum class GroundKind {
  rigid,      ///< rigid at the stance foot only; every other point passes through it (the default)
  compliant,  ///< the spring, damper and friction of CompliantGround on every point below it
};
/// "rigid", "compliant".
const char* to_string(GroundKind kind);
/// The inverse of to_string; throws InvalidArgument naming `what` (e.g. the option) otherwise.
GroundKind parse_ground_kind(std::string_view name, std::string_view what = "ground");

/// The compliant ground's parameters (see the file's comment for the force law and the defaults).
struct CompliantGround {
  double stiffness = 1e5;       ///< k, N/m
  double damping = 1e3;         ///< c, N·s/m
  double friction = 0.6;        ///< μ
  double slip_velocity = 0.01;  ///< v_s, m/s
};

/// Throws InvalidArgument "<where>: the compliant ground's <parameter> must be finite and > 0 (got …)"
/// unless every parameter of `ground` is finite and > 0.
void check_compliant_ground(const CompliantGround& ground, std::string_view where);

/// The ground's force on one point, and its derivative over the point's velocity.
struct PointContactForce {
  Eigen::Vector2d force = Eigen::Vector2d::Zero();  ///< N: x tangential, y normal (≥ 0)
  /// ∂force/∂velocity (N·s/m; rows force x, y; columns v_x, v_y); zero where the force is.
  Eigen::Matrix2d d_velocity = Eigen::Matrix2d::Zero();
  bool in_contact = false;  ///< the point is below the ground (y < 0)
};

/// The force law at `position` (m; the ground is y = 0) and `velocity` (m/s). The parameters are
/// taken as they are (check_compliant_ground validates them).
PointContactForce compliant_contact_force(const CompliantGround& ground, const Eigen::Vector2d& position,
                                          const Eigen::Vector2d& velocity);

/// The compliant ground under one variant's points: every point of its joint_positions and every
/// end of its links (link_endpoints), each physical point once, except the stance foot (the kernels
/// put it exactly at the origin). Points that coincide (a link end at a joint, two joints at the
/// hip) are recognized at two fixed poses, within 1e-9 m at both. The points' Jacobians are central
/// differences of the two kernels in q with the step h = 1e-5 rad: truncation h²/6 |∂³p/∂q³| ≤ 2e-11 L
/// and rounding ε |p| / h ≈ 2e-11 L, L the model's size (m), so J_p to ~1e-10 m/rad on a 2 m biped.
/// Not thread-safe (it keeps its working storage); one per run.
class CompliantContact {
 public:
  /// `variant` is a support phase's full (or free) variant, whose kernels take no run-time
  /// parameters. Throws InvalidArgument for a bad ground (check_compliant_ground, naming
  /// "compliant ground") or a variant without joint positions, link ends or with parameters.
  CompliantContact(const Variant& variant, const CompliantGround& ground);

  const Variant& variant() const { return *variant_; }
  const CompliantGround& ground() const { return ground_; }
  /// The points that take part, named as ground_penetration names them (a joint's name, or
  /// "<link> upper end" / "<link> lower end").
  const std::vector<std::string>& point_names() const { return names_; }

  struct Totals {
    int points_in_contact = 0;
    Eigen::Vector2d force =
        Eigen::Vector2d::Zero();  ///< Σ F_p, N: the ground's force on the biped besides the stance foot's
  };
  /// τ_c = Σ J_pᵀ F_p at (q, q̇) of the variant (num_q values each) into tau (num_q); unless null,
  /// ∂τ_c/∂q̇ = Σ J_pᵀ (∂F_p/∂v) J_p into dtau_dqd (num_q×num_q, row-major). Both are zero when no
  /// point is below the ground (then only the positions are evaluated, not their Jacobians).
  Totals generalized_force(const double* q, const double* qd, double* tau, double* dtau_dqd = nullptr);

 private:
  void positions(const double* q, double* xy);  // every candidate's (x, y) into xy
  const Variant* variant_;
  CompliantGround ground_;
  std::vector<int> index_;  // the kept candidates: c < num_points a joint position, else link end c − num_points
  std::vector<std::string> names_;
  std::vector<double> P_, E_, xy_, xy_plus_, xy_minus_, qs_, J_;
};

/// The compliant contact's part of a plant's accelerations, a_c = D_p(q_p)⁻¹ τ_c,p, so that the
/// plant's q̈ = D_p⁻¹ (B u − b + τ_c,p) is its forward_dynamics plus a_c. The plant is a variant of
/// the contact's phase: the full or a free variant (the phase's coordinates) or a locked one (one
/// coordinate fewer, held at its lock angle, the run-time parameter p): the contact is evaluated on
/// the phase's full state, τ_c,p is τ_c on the plant's coordinates (the locked one does no work).
class ContactDynamics {
 public:
  /// Throws InvalidArgument if a coordinate of `plant` is not one of the contact's variant.
  ContactDynamics(CompliantContact& contact, const Variant& plant, double lock_angle = 0);

  /// a_c (num_q of the plant) at the plant state x_p = [q_p; q̇_p]; zero when nothing touches.
  CompliantContact::Totals acceleration(const double* xp, double* ac);
  /// Adds ∂a_c/∂x_p into the rows num_q … 2 num_q − 1 of J (2 num_q × 2 num_q, row-major, the plant's
  /// ∂f/∂x): over q̇ from ∂τ_c/∂q̇ (exact for the J_p above), over q by central differences of a_c with
  /// the step 1e-5 rad (the points' own differences nested inside: relative accuracy ~1e-6 of the
  /// contact's stiffness k |J_p|², ample for a Newton matrix). Nothing when no point touches.
  void add_jacobian(const double* xp, double* J);

 private:
  void expand(const double* xp);
  CompliantContact* contact_;
  const Variant* plant_;
  double lock_angle_;
  int n_, np_, locked_ = -1;
  std::vector<int> coord_;  // plant coordinate → phase coordinate
  std::vector<double> x_, tau_, dtau_, D_, ac_plus_, ac_minus_, xs_;
};

}  // namespace bipedlqr
