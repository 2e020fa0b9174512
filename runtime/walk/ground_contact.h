// The ground contact of the pinned model during a support phase: the force the ground must exert on
// the stance foot to keep it pinned, and how far the rest of the biped reaches below the ground.
//
// The stance foot is the origin of every variant's frame and the ground is the line y = 0 (x forward,
// y up). Joint torques are internal, so the only external forces on the biped are its weight and the
// ground's force F on the stance foot; Newton's law for the whole body gives
//     F = m (J_c q̈ + J̇_c q̇) + m g ŷ,
// m the total mass, J_c = ∂com/∂q the generated Jacobian of the centre of mass, g the gravitational
// acceleration. This is the constraint force of the extended (unpinned) model's stance-foot rows
// (runtime/walk/impact.h: D_e's last two rows, m J_c q̈ + m (ẍ, ẏ) + m J̇_c q̇ + m g ŷ = F with the
// foot at rest). A unilateral contact with Coulomb friction μ holds only while F_y > 0 and
// |F_x| ≤ μ F_y: the pinned model is valid while friction_ratio ≤ μ and the foot does not lift.
//
// g is not a registry field. The generated gravity vector is g(q) = ∂V/∂q with V = m g y_com (zero at
// the stance foot's height), i.e. g(q) = m g J_c,yᵀ, which gravity_acceleration inverts at a fixed
// well-conditioned pose.
#pragma once

#include <string>

#include <Eigen/Core>

#include "runtime/model/model_registry.h"

namespace bipedlqr {

/// The gravitational acceleration g (m/s², acting along −y) of a variant's kernels, derived as
/// g = (g(q)·J_c,y) / (m |J_c,y|²) at the best conditioned (largest |J_c,y|) of a few fixed poses
/// (J_c,y vanishes at the home pose, every link vertical, so that pose is never used). The same
/// value for every call with the same p: cache it. p: the variant's num_p run-time parameters (may
/// be null when num_p == 0). Throws InvalidArgument on a missing or non-finite p or a variant
/// without the kernels; NoSolution if J_c,y vanishes at every fixed pose or the gravity vector is
/// not m g J_c,yᵀ there (relative residual above 1e-9: kernels not of a biped under gravity alone).
double gravity_acceleration(const Variant& variant, const double* p = nullptr);

struct StanceReaction {
  Eigen::Vector2d force = Eigen::Vector2d::Zero();  ///< F, N: x tangential (forward), y normal (up)
  /// |F_x| / F_y, the least Coulomb friction coefficient that keeps the foot from slipping;
  /// +inf when F_y ≤ 0.
  double friction_ratio = 0;
  /// F_y ≤ 0: the ground would have to pull the foot down, a unilateral contact lets go.
  bool lifts = false;
};

/// The ground's force on the stance foot of the pinned model in the state (q, q̇) with the
/// accelerations q̈ (num_q values each, finite; q̈ e.g. from the variant's forward_dynamics), p the
/// variant's num_p run-time parameters (may be null when num_p == 0), `gravity` the gravitational
/// acceleration (m/s², finite; gravity_acceleration(variant, p)). J̇_c q̇ is a central difference of
/// com_jacobian along q̇ (fourth order; relative error ~1e-12, see ground_contact.cpp).
/// Throws InvalidArgument on a null or non-finite argument, a missing p, or a variant without a
/// centre-of-mass Jacobian.
StanceReaction stance_reaction(const Variant& variant, const double* q, const double* qd, const double* qdd,
                               const double* p, double gravity);
/// Same, with gravity = gravity_acceleration(variant, p) computed on each call (a few kernel
/// evaluations); may also throw what that throws.
StanceReaction stance_reaction(const Variant& variant, const double* q, const double* qd, const double* qdd,
                               const double* p = nullptr);

struct GroundPenetration {
  /// The deepest point below the ground: a name of the variant's point_names, or "<link> upper end"
  /// / "<link> lower end" for a link end that is not one of them; "" when nothing is below.
  std::string point;
  double depth = 0;  ///< m below the ground line y = 0, > 0; 0 when nothing is below
};

/// The deepest point of the biped below the ground in the pose q (num_q values, finite), among the
/// variant's joint_positions and the ends of its links (link_endpoints; a link is a straight
/// segment, so its lowest point is an end); the stance foot, exactly at the origin, is excluded.
/// A point on the ground to within 1e-9 m (rounding: a foot the impact put there) is not below it. A link end within
/// 1e-12 m of a joint position is reported under the joint position's name. p: the variant's num_p run-time parameters
/// (may be null when num_p == 0). Throws InvalidArgument on a null or non-finite q, a missing p.
GroundPenetration ground_penetration(const Variant& variant, const double* q, const double* p = nullptr);

}  // namespace bipedlqr
