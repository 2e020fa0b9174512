// Fixed linear systems for the Riccati tests and benchmarks.
#pragma once

#include <Eigen/Core>

namespace bipedlqr::testing {

/// ẋ = Ax + Bu.
struct LinearSystem {
  Eigen::MatrixXd A;  ///< n×n
  Eigen::MatrixXd B;  ///< n×m
};

/// A 10-state, 5-input stand-in for the linearized biped until the generated linearization
/// exists: a planar five-link tree (stance shank, stance thigh, torso, swing thigh, swing shank;
/// lengths, masses, centres of mass and inertias of models/leines2010.toml) in single support
/// on a pinned stance foot, linearized at a static mid-stance pose with the gravity-compensating
/// torque as operating point, so A = [0 I; −M⁻¹∇²V 0], B = [0; M⁻¹Sᵀ].
///
/// Coordinates: absolute link angles θ from the upward vertical, clockwise positive (rad), in
/// the order above; the pose is θ* = (0.08, −0.06, 0.12, π − 0.35, π − 0.15) rad (stance leg
/// and torso upright-ish, swing leg hanging behind). State x = [θ − θ*; θ̇] (rad, rad/s);
/// inputs u = (ankle, stance knee, stance hip, swing hip, swing knee) torques (N·m), each acting
/// +u on the distal and −u on the proximal link. M is the 5×5 mass matrix at θ* (kg·m²), ∇²V the
/// Hessian of the gravitational potential (N·m/rad; indefinite: the stance leg and torso form an
/// inverted pendulum, the swing leg a hanging one). Open loop: three real unstable eigenvalues
/// (a few rad/s), two oscillatory pairs. Fully actuated, hence controllable.
LinearSystem biped_like_10x5();

/// Double integrator ẍ = b u: A = [0 1; 0 0], B = [0; b].
LinearSystem double_integrator(double b);

}  // namespace bipedlqr::testing
