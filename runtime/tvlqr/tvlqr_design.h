// Time-varying LQR along a gait: linearize a variant at every control instant t_k = k·h of one
// support phase, discretize exactly (discretize.h), solve the finite-horizon tracking problem
// (tracking_problem.h) and hand simulate() the gains and feed-forward as a controller schedule.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "runtime/control/lqr_design.h"
#include "runtime/gait/reference.h"
#include "runtime/riccati/dare.h"
#include "runtime/simulate/simulate.h"
#include "runtime/tvlqr/tracking_problem.h"

namespace bipedlqr::tvlqr {

/// What the tracking problem ends with.
enum class TerminalWeight {
  dare,  ///< the DARE solution of the last knot's discrete model: the infinite-horizon cost to go
  zero,  ///< none: the horizon's last state is free
};
/// "dare", "zero".
const char* to_string(TerminalWeight terminal);
/// The inverse of to_string; throws InvalidArgument naming `what`.
TerminalWeight parse_terminal_weight(const std::string& name, const std::string& what = "terminal weight");

struct TvlqrOptions {
  /// The control period h, s: the gains and the feed-forward are held over [t_k, t_k + h). Must be
  /// finite, > 0 and divide the horizon (to 1e-9 relative).
  double period = 1e-3;
  /// The horizon, s (unset: the gait's duration, one SSP). At most the gait's duration: past it the
  /// reference holds still and a tracking controller has nothing to track.
  std::optional<double> horizon;
  /// The weights and the linearization: Q, R (weights.gamma, q_diag, r_diag, q_by_state, r_by_input)
  /// act per second; the discrete problem weighs each period by h (Q·h, R·h), so that its cost
  /// approximates ∫ δxᵀQδx + δuᵀRδu dt and is comparable across periods. weights.at, weights.reduced
  /// and weights.care are not used.
  LqrDesignOptions weights;
  TerminalWeight terminal = TerminalWeight::dare;
  DareOptions dare;
};

/// The design: knots, references, the discrete problem, its policy and the schedule.
struct TvlqrDesign {
  std::vector<double> times;            ///< N + 1 knot times t_k = k·h, s
  std::vector<Eigen::VectorXd> x_star;  ///< N + 1: the reference at the knots (the variant's state)
  std::vector<Eigen::VectorXd> u_star;  ///< N: the operating torque at the knots
  std::vector<double> defect;           ///< N: ‖c_k‖∞, how far the reference is from the model's motion
  TrackingProblem problem;
  TrackingPolicy policy;
  std::optional<DareResult> terminal;  ///< with TerminalWeight::dare
  std::vector<std::string> state_names, input_names;
  /// N entries: at t_k the gain K_k and u* = u*_k − k_k (simulate applies u = u* + K(r − x), u* with
  /// SimulationOptions::feedforward).
  std::vector<ScheduledController> schedule;
  double design_time_s = 0;  ///< linearization, discretization and recursion, wall clock
};

/// Designs the TV-LQR of `variant` along `reference` (the run's r(t); its gait gives the operating
/// torque, options.weights.linearization.torque, which must not be the thesis' torque: that exists
/// only at the step instants). The deviation model: δx_{k+1} = A_k δx_k + B_k δu_k + c_k with
/// (A_k, B_k) the exact discretization of the linearization at (x*_k, u*_k) and
/// c_k = x*_k + d_k − x*_{k+1} (d_k the drift f(x*_k, u*_k) carried over one period): the
/// feed-forward k_k corrects a reference the model does not follow exactly.
/// Throws InvalidArgument for bad options (h ≤ 0, not finite or not dividing the horizon, a horizon
/// ≤ 0 or beyond the gait, bad weights, a singular R, the thesis torque), NoSolution when the
/// terminal DARE has no stabilizing solution.
TvlqrDesign design_tvlqr(const Model& model, const std::string& variant, const gait::Reference& reference,
                         const TvlqrOptions& options);

/// The design's schedule from its policy (what design_tvlqr fills; again after the policy changed).
void fill_schedule(TvlqrDesign& design, const std::string& variant);

/// A periodic walk: the designs of its steps in order (a cycle: the last step is followed by the
/// first), joined at each touchdown by the linearized transition δx⁺ = J_i δx⁻ + c_i from the end of
/// design i to the start of design i + 1. Each design's terminal cost becomes the next one's cost to
/// go carried back through the transition, P_N = J_iᵀ P_0' J_i, p_N = J_iᵀ (P_0' c_i + p_0'), and the
/// recursions are repeated until the cost to go at every step's start changes by less than
/// `tolerance` (relative) — the periodic solution of the cycle's Riccati recursion, started from each
/// design's own terminal weight. Returns the sweeps taken; throws NoSolution if `max_sweeps` do not
/// converge (the message gives the last change), InvalidArgument for sizes that do not chain.
int close_cycle(std::vector<TvlqrDesign*>& designs, const std::vector<std::string>& variants,
                const std::vector<Eigen::MatrixXd>& jumps, const std::vector<Eigen::VectorXd>& offsets,
                double tolerance = 1e-10, int max_sweeps = 200);

/// The most knots a design holds (about 20 kB each: 2 GB).
inline constexpr long kMaxKnots = 100'000;

/// The number of periods h in `duration`, if h divides it to 1e-9 relative and gives at most
/// kMaxKnots; throws InvalidArgument (the message begins with `caller` and names both) otherwise, or
/// for h or the duration ≤ 0 or non-finite.
long periods_in(double duration, double h, const std::string& caller);

}  // namespace bipedlqr::tvlqr
