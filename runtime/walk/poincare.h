// Is the walk stable? The step-to-step (Poincaré) map of the closed loop, P: the pre-impact state
// of a step ↦ that of the next, its fixed point by Newton's method on P(x) − x with a
// finite-difference Jacobian, and the eigenvalues of DP there, the Floquet multipliers: all inside
// the unit circle ⇔ the periodic walk is locally exponentially stable (Westervelt, Grizzle et al.,
// Feedback Control of Dynamic Bipedal Robot Locomotion, 2007, ch. 4).
//
// When the two support phases' coordinates mirror each other (right ↔ left in every name, as the
// thesis' walker's do) and the next step is this one mirrored (no failed joint, no limping gait of
// two different steps) P maps one step to the next with the state compared coordinate by
// coordinate; otherwise P covers two steps, right to right. P is taken on the whole state: the
// states it reaches lie on the touchdown surface (an event touchdown) and DP maps every direction
// into that surface's tangent, so one multiplier is zero by construction beside the 2n − 1 of the
// map restricted to the surface. With DoubleSupportMode::reset every step starts on its reference
// and P is constant (every multiplier zero).
#pragma once

#include <complex>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "runtime/walk/walk.h"

namespace bipedlqr {

struct PoincareOptions {
  int max_iterations = 20;  ///< Newton iterations, ≥ 1
  double tolerance = 1e-8;  ///< the fixed point: ‖P(x) − x‖∞ below it (rad, rad/s), > 0
  /// The finite-difference step, relative: h_i = fd_step · max(1, |x_i|); forward differences for
  /// Newton's steps, central ones for the multipliers.
  double fd_step = 1e-5;
  /// The map's integrator tolerances: at most these (tighter than a walk's defaults, so that the
  /// differences resolve the map rather than the error control's noise).
  double rtol = 1e-10, atol = 1e-12;
};

struct PoincareResult {
  int map_steps = 1;  ///< the steps P covers: 1 (mirrored phases) or 2
  bool fixed_point_found = false;
  int iterations = 0;
  int map_evaluations = 0;
  double residual = 0;                   ///< ‖P(x) − x‖∞ at the last iterate
  Eigen::VectorXd fixed_point;           ///< the pre-impact state, the walk's first phase's coordinates
  std::vector<std::string> state_names;  ///< "q:<joint>", "qd:<joint>" of fixed_point
  /// Eigenvalues of DP at the fixed point (at the last iterate when none was found), largest
  /// modulus first.
  std::vector<std::complex<double>> multipliers;
  double spectral_radius = 0;  ///< max |λ|
  bool stable = false;         ///< a fixed point was found and spectral_radius < 1
  std::string message;         ///< why no fixed point was found; or a note (a constant map)
  double wall_time_s = 0;
};

/// Searches the fixed point of the walk `spec` from x_start (a pre-impact state of the walk's first
/// phase, e.g. a walk's step end), its steps integrated with the options' tolerances where they are
/// tighter than the spec's. A map evaluation whose steps fail (fall, no touchdown) ends the search
/// with the failure in `message`. Throws InvalidArgument for bad options, a bad spec (Walker) or
/// x_start of the wrong size or not finite; NoSolution when a design has no stabilizing solution.
PoincareResult analyze_poincare(const WalkSpec& spec, const Eigen::VectorXd& x_start,
                                const PoincareOptions& options = {});

}  // namespace bipedlqr
