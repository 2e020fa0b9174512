// The impact map at touchdown: rigid, instantaneous, plastic, no slip, the old stance foot leaving
// the ground without interaction (Hurmuzlu & Marghitu 1994; Westervelt, Grizzle et al., Feedback
// Control of Dynamic Bipedal Robot Locomotion, 2007, §3.4), then the relabelling into the other
// support phase's coordinates.
//
// The extended (unpinned) model of a variant has the coordinates q_e = (q, x, y), (x, y) the stance
// foot's position in the plane (m; x forward, y up). Every point moves with the stance foot, so its
// kinetic energy is ½ q̇ᵀ D q̇ + m (ẋ, ẏ)·J_c q̇ + ½ m |(ẋ, ẏ)|² and
//     D_e = [[D, m J_cᵀ], [m J_c, m I₂]]   ((n+2)×(n+2)),   E = ∂p_swing/∂q_e = [J_s, I₂]   (2×(n+2)),
// with D the pinned mass matrix, J_c, J_s the generated Jacobians of the centre of mass and of the
// swing foot, m the total mass. With q̇_e⁻ = (q̇⁻, 0, 0) (the stance foot at rest), the impact solves
//     [D_e  −Eᵀ] [q̇_e⁺]   [D_e q̇_e⁻]
//     [E     0 ] [F    ] = [0       ],
// F (N·s) the ground's impulse on the swing foot, so that the swing foot is at rest after it. The
// new phase stands on the old swing foot: q⁺ = R q, q̇⁺ = R q̇_e⁺[0..n) with R the variant's
// generated touchdown relabelling (every link keeps its absolute angle); the old stance foot leaves
// the ground with q̇_e⁺[n..n+2).
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

#include "runtime/model/model_registry.h"

namespace bipedlqr {

struct ImpactResult {
  std::string phase;  ///< the support phase after touchdown (Variant::touchdown_phase)
  /// The variant after touchdown: the new phase's full variant for a full or free variant, its
  /// variant with the same joint locked for a locked one (impact_map with a Model).
  std::string variant;
  /// A locked variant's joint after touchdown: its angle in the new phase's coordinates (rad; the
  /// new variant's run-time parameter), unset otherwise.
  std::optional<double> lock_angle;
  Eigen::VectorXd q_plus;            ///< R q, rad, in that phase's coordinates
  Eigen::VectorXd qd_plus;           ///< R q̇⁺, rad/s, in that phase's coordinates
  Eigen::VectorXd qd_e_plus;         ///< q̇_e⁺ (num_q + 2) in the old phase's extended coordinates
  Eigen::Vector2d impulse;           ///< F, N·s, the ground's impulse on the swing (new stance) foot
  Eigen::Vector2d touchdown_point;   ///< the swing foot's position before the impact, m, old stance foot at the origin
  double kinetic_energy_before = 0;  ///< J
  double kinetic_energy_after = 0;   ///< J, of the extended model (equals the new phase's T(q⁺, q̇⁺))
};

/// The extended mass matrix D_e(q) ((num_q+2)×(num_q+2)) of a variant, as above.
Eigen::MatrixXd extended_mass_matrix(const Variant& variant, const Eigen::VectorXd& q, const double* p = nullptr);
/// The swing foot's Jacobian E(q) = [J_s, I₂] (2×(num_q+2)) on the extended coordinates.
Eigen::MatrixXd swing_foot_extended_jacobian(const Variant& variant, const Eigen::VectorXd& q,
                                             const double* p = nullptr);

/// The impact at touchdown of a full or free variant in the pose q with velocities qd (num_q each,
/// finite), p the variant's run-time parameters (num_p values; may be null when num_p == 0). The pose
/// is not required to have the swing foot on the ground: the caller locates touchdown.
/// Throws InvalidArgument on wrong sizes, a non-finite value, a missing p, or a variant without a
/// touchdown relabelling (locked variants); NoSolution if D_e is not positive definite.
ImpactResult impact_map(const Variant& variant, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                        const double* p = nullptr);

/// The same for any variant of `model`, locked ones included: a locked joint stays locked through
/// the impact (the locked variant's own D_e and E, on its num_q coordinates; p[0] its lock angle),
/// and the relabelling is its phase's (the full variant's R with the lock angle put back), so that
/// q⁺, q̇⁺ are in the coordinates of the new phase's variant with the same joint locked, at the
/// angle lock_angle (its rate stays zero: the joint lies between the feet, R maps it to ± itself).
/// Throws InvalidArgument as above, and for a locked joint that is not a coordinate of the new phase
/// (the old stance ankle) or whose relabelled rate is not zero, or a new phase without that locked
/// variant.
ImpactResult impact_map(const Model& model, const Variant& variant, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                        const double* p = nullptr);

}  // namespace bipedlqr
