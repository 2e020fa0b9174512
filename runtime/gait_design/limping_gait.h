// A limping gait: the walk of a biped whose joint `free_joint` has lost its actuator (the thesis'
// type II fault, the joint swinging free), designed so that the fault-tolerant controller has a
// gait to switch to.
//
// The failed joint is one physical joint: in one support phase it belongs to the swing leg, in the
// other to the stance leg, so the walk is no longer the same step mirrored but a cycle of two steps,
// phase A (options.phase) then phase B (its touchdown phase), each with its own Bézier gait.
//
// The passive joint's motion is not prescribed: it follows the zero dynamics the prescribed motion
// of the others leaves it (the hybrid-zero-dynamics way, Westervelt, Grizzle & Koditschek 2003, with
// time as the phase variable). With D(q) q̈ + b(q, q̇) = τ and τ_p = 0,
//     q̈_p = −(Σ_{j≠p} D_pj q̈_j + b_p) / D_pp,
// integrated along each step by fixed-step RK4 (kSubsteps steps per sampling interval: a fixed
// grid keeps the evaluation a smooth function of the variables, which the finite-difference
// gradients need) from the passive joint's state at the step's start. Then every torque is the
// inverse dynamics along the motion, the passive joint's zero up to rounding.
//
// Variables: phase A's coefficients α_0 … α_M of every actuated joint and the passive joint's state
// at A's start; phase B's α_2 … α_M (its α_0, α_1 and passive state from the impact at A's end).
// Equalities: each step's swing foot lands at (L, 0), and the impact at B's end gives A's start —
// periodicity over the two-step cycle. Inequalities: each phase's (gait_problem.h). Objective: the
// sum over both steps. The start: the fully actuated design (its optimum for phase A, its mirror for
// B), from which the passive joint is then let go.
//
// The designed gait, as a gait file needs it, gives the passive joint a Bézier row too: the least-
// squares fit to its integrated motion at the highest degree (kMaxBezierDegree; the actuated rows
// are elevated to it, exactly), passive_fit_error says how close — a reference for the
// controller's state, never a motion the joint is driven along.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "runtime/gait_design/gait_problem.h"

namespace bipedlqr::gait_design {

/// The state at time t of a step whose actuated coordinates follow `paths` (one per coordinate;
/// the passive one's entry unused) and whose passive coordinate p is at (qp, qdp): q, q̇ and q̈ into
/// q, qd, qdd (num_q each), q̈_p by the zero dynamics above. D (num_q × num_q) and b (num_q) are
/// scratch. Does not allocate.
void zero_dynamics_state(const Variant& v, const std::vector<gait::BezierPath>& paths, int p, double t, double qp,
                         double qdp, Eigen::VectorXd& q, Eigen::VectorXd& qd, Eigen::VectorXd& qdd, Eigen::MatrixXd& D,
                         Eigen::VectorXd& b);

class LimpingGaitProblem {
 public:
  static constexpr int kSubsteps = 4;  ///< RK4 steps per sampling interval

  /// options.free_joint must be a coordinate of both phases; otherwise as GaitProblem. Throws
  /// InvalidArgument naming the option.
  explicit LimpingGaitProblem(GaitDesignOptions options);

  const GaitDesignOptions& options() const { return options_; }
  /// Phase 0 (A, options.phase) or 1 (B, its touchdown phase): the phase's constraints.
  const GaitProblem& phase(int k) const { return *phases_[static_cast<std::size_t>(k)]; }
  int passive_index(int k) const { return passive_[static_cast<std::size_t>(k)]; }
  int num_variables() const;
  int num_inequalities() const { return phase(0).num_inequalities() + phase(1).num_inequalities(); }
  int num_equalities() const { return 4 + 2 * n_; }
  double cost_scale() const { return phase(0).cost_scale(); }

  /// The two steps' sampled motions (rows: the N + 1 instants; the phases' coordinates).
  struct Motion {
    std::array<Eigen::MatrixXd, 2> q, qd, qdd;
    std::array<Eigen::MatrixXd, 2> alpha;  ///< the actuated rows' coefficients (the passive row unused)
  };
  Motion motion(const Eigen::VectorXd& x) const;
  GaitProblem::Evaluation evaluate(const Eigen::VectorXd& x) const;
  void gradients(const Eigen::VectorXd& x, Eigen::VectorXd& objective_gradient, Eigen::MatrixXd& inequality_jacobian,
                 Eigen::MatrixXd& equality_jacobian, double step = GaitProblem::kDefaultStep) const;

  /// Phase k's gait at degree kMaxBezierDegree: the actuated rows' Bézier polynomials (elevated) and
  /// the passive row's least-squares fit, at duration T. *fit_error (rad, unless null): the fit's largest miss at the
  /// instants.
  gait::GaitConditions conditions(const Eigen::VectorXd& x, int k, double* fit_error = nullptr) const;

  Eigen::VectorXd initial_guess() const;
  Eigen::VectorXd perturbed_guess(std::mt19937_64& rng, double spread) const;

 private:
  void integrate(int k, const Eigen::MatrixXd& alpha, double qp0, double qdp0, Eigen::MatrixXd& Q, Eigen::MatrixXd& QD,
                 Eigen::MatrixXd& QDD) const;

  GaitDesignOptions options_;
  std::array<std::unique_ptr<GaitProblem>, 2> phases_;
  std::array<int, 2> passive_{};
  int n_ = 0;
  std::vector<int> b_from_a_;  // phase B's coordinate i is phase A's coordinate b_from_a_[i] mirrored (the start)
  mutable std::optional<Eigen::VectorXd> guess_;
};

}  // namespace bipedlqr::gait_design
