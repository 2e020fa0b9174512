// The cubic path polynomial of one joint over a support phase (Leines 2010, section 2.1.4, eq.
// 2–4).
#pragma once

namespace bipedlqr::gait {

/// q(t) = a0 + a1 t + a2 t² + a3 t³ on [0, t_f], t in s, q in rad (thesis eq. 3 with t₀ = 0).
/// The polynomial is defined for every t: evaluating it outside [0, t_f] extrapolates.
struct CubicPath {
  double a0 = 0.0;
  double a1 = 0.0;
  double a2 = 0.0;
  double a3 = 0.0;

  double position(double t) const { return a0 + t * (a1 + t * (a2 + t * a3)); }
  /// The analytic derivative dq/dt (rad/s).
  double velocity(double t) const { return a1 + t * (2.0 * a2 + t * 3.0 * a3); }
  /// The analytic second derivative d²q/dt² (rad/s²).
  double acceleration(double t) const { return 2.0 * a2 + 6.0 * a3 * t; }
};

/// Solves eq. (3) with t₀ = 0 for the cubic through q(0) = q0, q̇(0) = qd0, q(tf) = qf, q̇(tf) = qdf:
///   a0 = q0,  a1 = qd0,  a2 = (3(qf − q0) − tf(2 qd0 + qdf)) / tf²,
///   a3 = (2(q0 − qf) + tf(qd0 + qdf)) / tf³.
/// Eq. (4) as printed has −tf(q̇f + q̇0) in a3, a sign error: the + sign is the one that satisfies
/// the boundary conditions and reproduces the thesis' Table 6. Units: rad, rad/s, s. Throws
/// InvalidArgument if tf ≤ 0 or any argument is not finite.
CubicPath solve_cubic_path(double q0, double qf, double qd0, double qdf, double tf);

}  // namespace bipedlqr::gait
