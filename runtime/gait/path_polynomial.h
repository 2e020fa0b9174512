// The path polynomial of one joint over a support phase: the thesis' cubic between boundary
// conditions (Leines 2010, section 2.1.4, eq. 2–4), or a Bézier polynomial of a designed gait
// (Westervelt, Grizzle & Koditschek 2003; runtime/gait_design/).
#pragma once

#include <array>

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

/// The highest Bézier degree a path takes: beyond it the coefficients' conditioning buys nothing a
/// gait needs.
inline constexpr int kMaxBezierDegree = 12;

/// q(t) = Σ_{k=0}^{M} α_k b_{k,M}(s), s = t/T, with the Bernstein polynomials
/// b_{k,M}(s) = C(M,k) s^k (1 − s)^(M−k): q(0) = α_0, q(T) = α_M, q̇(0) = M(α_1 − α_0)/T,
/// q̇(T) = M(α_M − α_{M−1})/T, and q stays within the hull of the α_k on [0, T]. Evaluated by de
/// Casteljau's algorithm (no allocation); outside [0, T] the polynomial extrapolates. Units: α in
/// rad, t and T in s.
struct BezierPath {
  int degree = 0;                                    ///< M, 1 ≤ M ≤ kMaxBezierDegree
  double duration = 1;                               ///< T, s, > 0
  std::array<double, kMaxBezierDegree + 1> alpha{};  ///< α_0 … α_M (the rest unused)

  double position(double t) const;
  /// dq/dt, rad/s.
  double velocity(double t) const;
  /// d²q/dt², rad/s² (0 for M = 1).
  double acceleration(double t) const;
};

/// The Bézier path through the coefficients `alpha` (alpha_count = M + 1 values) over duration T.
/// Throws InvalidArgument if M is outside [1, kMaxBezierDegree], T ≤ 0 or a value is not finite.
BezierPath make_bezier_path(const double* alpha, int alpha_count, double duration);

/// A joint's path in a gait: a cubic (the thesis' gaits) or a Bézier polynomial (a designed gait).
/// The cubic's arithmetic is CubicPath's own, so a cubic gait evaluates to the same bits.
class JointPath {
 public:
  explicit JointPath(const CubicPath& cubic) : cubic_(cubic) {}
  explicit JointPath(const BezierPath& bezier) : bezier_(bezier), is_bezier_(true) {}

  double position(double t) const { return is_bezier_ ? bezier_.position(t) : cubic_.position(t); }
  double velocity(double t) const { return is_bezier_ ? bezier_.velocity(t) : cubic_.velocity(t); }
  double acceleration(double t) const { return is_bezier_ ? bezier_.acceleration(t) : cubic_.acceleration(t); }
  bool is_bezier() const { return is_bezier_; }
  const CubicPath& cubic() const { return cubic_; }
  const BezierPath& bezier() const { return bezier_; }

 private:
  CubicPath cubic_;
  BezierPath bezier_;
  bool is_bezier_ = false;
};

}  // namespace bipedlqr::gait
