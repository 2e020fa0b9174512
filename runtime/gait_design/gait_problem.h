// The gait design problem: a gait of one single support phase (SSP) that the biped can execute step
// after step — periodic through the impact at touchdown, its swing foot clearing the ground, its
// stance foot holding, its torques within the actuators' limits — at the least cost (Westervelt,
// Grizzle & Koditschek 2003; Westervelt et al., Feedback Control of Dynamic Bipedal Robot
// Locomotion, 2007, ch. 6; FROST, Hereid & Ames 2017).
//
// The parametrization. Every coordinate q_j of the phase follows a Bézier polynomial of degree M in
// the phase variable s = t/T (runtime/gait/path_polynomial.h), T the step's duration; the other
// phase walks the mirror (right ↔ left in every name). Time is the phase variable because the rest
// of the project is time-indexed; the hybrid-zero-dynamics literature uses instead a monotone
// mechanical angle (the stance leg's absolute angle θ, s = (θ − θ⁺)/(θ⁻ − θ⁺)), which makes the gait
// invariant under time but needs the controller to be written in s — a later extension.
//
// Periodicity through the impact is built into the parametrization, the way the HZD literature
// does it: the decision variables are α_2 … α_M of every joint; the end of the step gives
// q⁻ = α_M and q̇⁻ = M(α_M − α_{M−1})/T, the impact map (runtime/walk/impact.h) gives the
// post-impact state in the other phase's coordinates, and the mirror of that state is the start of
// this phase's step: α_0 = q(0) and α_1 = α_0 + (T/M) q̇(0). Every gait of the family is periodic
// through the impact by construction (to rounding).
//
// This phase's model is fully actuated (the full variant: an actuator on every coordinate, the
// stance ankle's included), so the gait determines the torques by inverse dynamics,
// u = D(q) q̈ + C(q, q̇) q̇ + g(q), and the stance foot's reaction by the extended model
// (runtime/walk/ground_contact.h). The problem is sampled on N + 1 equally spaced instants
// t_k = kT/N:
//   objective  torque: ∫ uᵀu dt (N²·m²·s); energy: ∫ Σ_j max(u_j q̇_j, 0) dt (J), the positive
//              mechanical work with max(p, 0) smoothed as (p + √(p² + ε²))/2, ε = 1 W, so that the
//              optimizer sees a smooth function; cot: energy / (m g L), the cost of transport.
//              Simpson's rule on the N intervals.
//   equalities the swing foot lands at (L, 0) at t = T.
//   inequalities (each ≤ 0; scaled to O(1) by the weight m g, the limits, centimetres):
//              the swing foot's height ≥ the clearance profile 4 c s(1 − s) at the interior samples
//              (so it touches the ground only at the ends); the normal force ≥ a margin and
//              |F_t| ≤ μ F_n at every sample; |u_j| ≤ the joint's limit where it has one; the swing
//              foot comes down at the end at least at a landing speed; the impact's impulse pushes
//              (F_n ≥ 0) within the friction cone; the old stance foot leaves the ground after it
//              (its vertical velocity ≥ 0, as the impact map assumes); the biped stays clear of the
//              walk's fall criterion: every link end but the feet above the ground, the trunk's
//              lower end (the hip) above half its standing height and its tilt within
//              max_trunk_tilt (runtime/simulate/simulate.h's defaults).
//
// Gradients are central finite differences of the whole evaluation (objective and every
// constraint in one pass per perturbation), steps h_i = ε^(1/3) max(1, |x_i|) (ε the machine
// epsilon): relative errors ~1e-10 on this smooth problem, checked against a Richardson-extrapolated
// difference in tests/gait_design.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "runtime/gait/gait.h"
#include "runtime/model/model_registry.h"
#include "runtime/walk/impact.h"

namespace bipedlqr::gait_design {

enum class GaitObjective { torque, energy, cot };
/// "torque", "energy", "cot".
const char* to_string(GaitObjective objective);
/// The inverse of to_string; throws InvalidArgument naming `what` (e.g. the option) otherwise.
GaitObjective parse_gait_objective(std::string_view name, std::string_view what = "objective");

struct GaitDesignOptions {
  std::string model;                ///< a registered model (required)
  std::string phase = "right_ssp";  ///< the phase designed; its touchdown phase walks the mirror
  double step_length = 0.4;         ///< L, m: the swing foot lands at (L, 0), 0 < L ≤ 10
  double duration = 0.8;            ///< T, s, in [0.01, 10]
  int degree = 5;                   ///< M, in [3, kMaxBezierDegree]
  GaitObjective objective = GaitObjective::torque;
  /// |u_j| ≤ limit for every joint, N·m (> 0); unset: the link table's torque_limit, joints
  /// without one unlimited.
  std::optional<double> torque_limit;
  double friction = 0.6;  ///< μ of the stance foot and of the impact, > 0
  /// The least normal force on the stance foot, N (≥ 0); unset: 10 % of the weight m g.
  std::optional<double> min_normal_force;
  double clearance = 0.02;             ///< c, m (≥ 0): the profile's peak at mid-step
  double landing_speed = 0.05;         ///< the swing foot's least downward speed at touchdown, m/s (≥ 0)
  double max_trunk_tilt = 1.0;         ///< the trunk's tilt from vertical, rad, in (0, π/2] (the fall criterion's)
  int samples = 40;                    ///< N, even, in [4, 2000]
  int starts = 4;                      ///< multi-start points (the first is the deterministic guess), ≥ 1
  unsigned long long seed = 1;         ///< the other starts' perturbations
  int max_evaluations = 600;           ///< per start (one evaluation = objective, constraints, gradients)
  double constraint_tolerance = 1e-8;  ///< in the scaled units above; feasible: every violation ≤ it
  /// A joint whose actuator has failed free: a limping gait over two steps whose passive joint
  /// follows its zero dynamics (limping_gait.h); empty: the fully actuated gait of one mirrored step.
  std::string free_joint;
};

/// Throws InvalidArgument naming the option for a value outside its range (above), an unknown
/// model or phase, a phase without a touchdown phase, phases whose coordinates do not mirror each
/// other, or a variant without the walking kernels.
void validate(const GaitDesignOptions& options);

/// What a gait achieves, measured on a grid of samples.
struct GaitMargins {
  /// min over the interior samples of (swing-foot height − clearance profile), m: ≥ 0 when the
  /// foot clears the profile.
  double min_clearance_m = 0;
  double min_normal_force_n = 0;  ///< the stance foot's least normal force, N
  double max_friction_ratio = 0;  ///< max |F_t| / F_n (inf where F_n ≤ 0)
  double max_torque_ratio = 0;    ///< max |u_j| / limit_j over the limited joints; 0 if none is
  double peak_torque_nm = 0;      ///< max |u_j| over every joint
  /// ‖(q, q̇)(0) − mirror(Δ(q, q̇)(T))‖∞, rad and rad/s: the start of the step against the mirrored
  /// post-impact state of its end.
  double periodicity_error = 0;
  double landing_velocity_m_s = 0;                    ///< the swing foot's vertical velocity at T (< 0: downward)
  double touchdown_error_m = 0;                       ///< |p_swing(T) − (L, 0)|
  Eigen::Vector2d impulse = Eigen::Vector2d::Zero();  ///< the impact's impulse on the landing foot, N·s
  double liftoff_velocity_m_s = 0;                    ///< the old stance foot's vertical velocity after the impact
  double min_swing_height_m = 0;                      ///< the swing foot's least height at the interior samples, m
  double min_body_height_m = 0;                       ///< the least height of a link end but the feet, m (inf: none)
  double min_hip_height_m = 0;                        ///< the trunk's lower end's least height, m (inf: no trunk)
  double max_trunk_tilt_rad = 0;                      ///< the trunk's largest |tilt| from vertical, rad (0: no trunk)
  double cost = 0;                                    ///< the objective
};

/// The gait design problem of `options` (validated on construction).
class GaitProblem {
 public:
  explicit GaitProblem(GaitDesignOptions options);

  const GaitDesignOptions& options() const { return options_; }
  const Variant& variant() const { return *variant_; }
  int num_variables() const { return n_ * (options_.degree - 1); }
  int num_inequalities() const { return num_inequalities_; }
  int num_equalities() const { return 2; }
  double weight() const { return mass_ * gravity_; }  ///< m g, N
  /// Joint j's limit (N·m) or 0 for none, in the phase's coordinate order.
  const std::vector<double>& torque_limits() const { return limits_; }

  /// The Bézier coefficients (coordinates × (M + 1), the phase's coordinate order) of the decision
  /// vector x: α_2 … α_M from x, α_0 and α_1 from periodicity through the impact. Throws
  /// InvalidArgument on a wrong size or a non-finite value.
  Eigen::MatrixXd coefficients(const Eigen::VectorXd& x) const;
  /// The decision vector of coefficients (their α_2 … α_M).
  Eigen::VectorXd variables(const Eigen::MatrixXd& alpha) const;
  /// The gait of x: its Bézier conditions at duration T, named by the phase's coordinates.
  gait::GaitConditions conditions(const Eigen::VectorXd& x) const;

  struct Evaluation {
    double objective = 0;          ///< scaled (the cost / cost_scale())
    Eigen::VectorXd inequalities;  ///< num_inequalities(), each ≤ 0 when it holds
    Eigen::VectorXd equalities;    ///< num_equalities(), 0 when they hold
    GaitMargins margins;           ///< in physical units, on the problem's grid
    double max_violation() const;  ///< max(0, max inequality, max |equality|)
  };
  Evaluation evaluate(const Eigen::VectorXd& x) const;
  /// Central differences of evaluate at x with relative step `step` (h_i = step·max(1, |x_i|)):
  /// the objective's gradient and the constraints' Jacobians (rows: constraints, columns: x).
  void gradients(const Eigen::VectorXd& x, Eigen::VectorXd& objective_gradient, Eigen::MatrixXd& inequality_jacobian,
                 Eigen::MatrixXd& equality_jacobian, double step = kDefaultStep) const;
  static const double kDefaultStep;

  /// The phase's share of a design along a motion made elsewhere (evaluate's Bézier motion, or a
  /// limping design's zero dynamics): Q, QD, QDD the N + 1 instants' q, q̇, q̈ (rows, the phase's
  /// coordinates). Writes num_inequalities() values (the layout evaluate uses) into `out`, the
  /// margins into `g` (periodicity left 0), the swing foot at the last instant into *landing and the
  /// impact there into *impact (each unless null); returns the cost (physical units). Throws
  /// InvalidArgument on wrong sizes; what impact_map throws.
  double phase_constraints(const Eigen::MatrixXd& Q, const Eigen::MatrixXd& QD, const Eigen::MatrixXd& QDD, double* out,
                           GaitMargins& g, ImpactResult* impact, Eigen::Vector2d* landing) const;

  /// The objective's physical value is objective · cost_scale().
  double cost_scale() const { return cost_scale_; }
  /// What any gait of this phase achieves over its own duration, sampled as the problem samples
  /// (e.g. the thesis' gait, to compare): the cost, the clearance above this problem's profile, the
  /// swing foot's least height, the stance foot's reaction and the torques; not the impact or the
  /// periodicity (a gait not designed here need not land where this problem asks). The cost of
  /// transport counts the gait's own step length. Throws InvalidArgument unless the gait's joints
  /// are the phase's coordinates.
  GaitMargins measure(const gait::Gait& gait) const;
  /// measure(gait).cost.
  double cost_of(const gait::Gait& gait) const { return measure(gait).cost; }
  /// Margins to accumulate into: every minimum +inf, every maximum 0.
  static GaitMargins empty_margins();
  /// Accumulates into `g` what the state (q, q̇) with accelerations q̈ (the phase's coordinates)
  /// at phase s = t/T in [0, 1] achieves: the stance reaction, the torques (inverse dynamics), the
  /// body's heights and the trunk's tilt, and for 0 < s < 1 the swing foot's height and clearance.
  void accumulate(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd, double s,
                  GaitMargins& g) const;

  /// The first start: end pose with the swing foot at (L, 0) (damped least squares from the home
  /// pose), a mid pose with the swing foot lifted at mid-step, and the end velocity of a straight
  /// line from the mirrored start.
  Eigen::VectorXd initial_guess() const;
  /// The initial guess perturbed by Gaussian noise of `spread` rad on every variable.
  Eigen::VectorXd perturbed_guess(std::mt19937_64& rng, double spread) const;

 private:
  struct Point;
  void measure_body(const Point& p, GaitMargins& g) const;
  void accumulate_point(const Point& p, double s, GaitMargins& g) const;  // accumulate on a completed point
  void complete_point(Point& p) const;  // u, the swing foot and the reaction from p.q, p.qd, p.qdd
  Eigen::VectorXd solve_pose(const Eigen::Vector2d& foot, const Eigen::VectorXd& from) const;

  GaitDesignOptions options_;
  const Variant* variant_ = nullptr;
  int n_ = 0;                   // coordinates
  std::vector<int> mirror_of_;  // the other phase's coordinate i ↔ this phase's coordinate mirror_of_[i]
  std::vector<double> limits_;  // per coordinate, 0 = none
  double mass_ = 0, gravity_ = 0, min_normal_ = 0;
  double cost_scale_ = 1;
  int num_inequalities_ = 0;
  std::vector<int> body_ends_;  // link ends (2 l + 0 upper, 2 l + 1 lower) kept above the ground
  int trunk_ = -1;              // the trunk link, −1 for none
  double min_hip_ = 0;          // half the trunk's lower end's standing height, m
};

/// Central differences of problem.evaluate at x with relative step `step` (h_i = step·max(1, |x_i|)):
/// the objective's gradient and the constraints' Jacobians (rows: constraints, columns: x), one
/// pass of evaluate per perturbation. Problem: GaitProblem or LimpingGaitProblem.
template <class Problem>
void central_differences(const Problem& problem, const Eigen::VectorXd& x, Eigen::VectorXd& objective_gradient,
                         Eigen::MatrixXd& inequality_jacobian, Eigen::MatrixXd& equality_jacobian, double step) {
  const auto nx = x.size();
  objective_gradient.resize(nx);
  inequality_jacobian.resize(problem.num_inequalities(), nx);
  equality_jacobian.resize(problem.num_equalities(), nx);
  Eigen::VectorXd xp = x;
  for (Eigen::Index i = 0; i < nx; ++i) {
    const double hi = step * std::max(1.0, std::abs(x[i]));
    xp[i] = x[i] + hi;
    const GaitProblem::Evaluation plus = problem.evaluate(xp);
    xp[i] = x[i] - hi;
    const GaitProblem::Evaluation minus = problem.evaluate(xp);
    xp[i] = x[i];
    const double d = (x[i] + hi) - (x[i] - hi);  // the step actually taken, after rounding
    objective_gradient[i] = (plus.objective - minus.objective) / d;
    inequality_jacobian.col(i) = (plus.inequalities - minus.inequalities) / d;
    equality_jacobian.col(i) = (plus.equalities - minus.equalities) / d;
  }
}

}  // namespace bipedlqr::gait_design
