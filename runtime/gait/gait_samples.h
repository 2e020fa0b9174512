// The gait sampled at the regulator's step instants t_k = kΔ, k = 0…N, N = t_f/Δ (Leines 2010,
// section 2.4.1, Tables 6 and 7), and the step grid shared by the regulator and the metrics.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "runtime/gait/gait.h"

namespace bipedlqr::gait {

/// Relative tolerance on "Δ divides t_f": accepted when |N·Δ − t_f| ≤ kStepDivisionTolerance·t_f
/// with N = round(t_f/Δ) ≥ 1 (so 0.9/0.1, whose floating-point quotient is 8.999…, is accepted).
inline constexpr double kStepDivisionTolerance = 1e-9;

/// The most steps N = t_f/Δ an SSP may have. Each step instant is an integration stretch (the
/// integrator restarts there), a row of reference samples, a term of the PI and a frame of the stick
/// sequence. 10⁴ instants (a thousand times the thesis' 9 and 18) simulate in a fraction of a second
/// but already draw a 16 MB stick sequence; 10⁶ would draw 1.6 GB, and 10⁹ exhausted memory.
inline constexpr int kMaxStepCount = 10'000;

/// The step instants of an SSP: t_k = k·step for 0 ≤ k < count and t_count = duration exactly,
/// where step = duration/count (equal to the requested Δ within kStepDivisionTolerance).
struct StepGrid {
  int count = 0;          ///< N, the number of steps; there are N + 1 instants
  double step = 0.0;      ///< Δ, s
  double duration = 0.0;  ///< t_f, s

  /// t_k: k·step, or the 15-significant-digit decimal within 2 ulps of it (6·0.1 is 0.6, not
  /// 0.6000000000000001: the instant the user means, and what every report prints); t_count is
  /// duration exactly.
  double time(int k) const;
};

/// Throws InvalidArgument (message starts with `caller`) if duration or step is not finite or ≤ 0,
/// step does not divide duration within kStepDivisionTolerance, or t_f/Δ exceeds kMaxStepCount (the
/// message gives the count).
StepGrid make_step_grid(double duration, double step, std::string_view caller);

/// The gait at the step instants, (N + 1) rows × n joint columns, rows k = 0…N at t_k = kΔ.
///
/// Two kinds of derivative are kept, and they differ:
///  - `backward_velocity` is what the thesis tabulates as θ̇ in Table 6: the backward difference
///    (q(t_k) − q(t_{k−1}))/Δ of the positions, with row 0 set to zero ("the software still assumes
///    that at exactly time = 0, velocities are zero"). The regulator presents these.
///  - `analytic_velocity` is the polynomial's derivative q̇(t_k); its row 0 is q̇0 of Table 4.
/// Likewise `backward_acceleration` is the backward difference of backward_velocity over Δ (row 0
/// zero; row 1 is backward_velocity(1)/Δ since row 0 of the velocities is zero) — the acceleration
/// consistent with the tabulated samples, for a "thesis" operating torque — and
/// `analytic_acceleration` is q̈(t_k).
struct GaitSamples {
  std::vector<std::string> joint_names;  ///< n, the column order
  StepGrid grid;
  Eigen::VectorXd times;                  ///< N + 1, s
  Eigen::MatrixXd position;               ///< q(t_k), rad (Table 6, left half, unrounded)
  Eigen::MatrixXd backward_velocity;      ///< rad/s (Table 6, right half, unrounded)
  Eigen::MatrixXd backward_acceleration;  ///< rad/s²
  Eigen::MatrixXd analytic_velocity;      ///< q̇(t_k), rad/s
  Eigen::MatrixXd analytic_acceleration;  ///< q̈(t_k), rad/s²

  int num_steps() const { return grid.count; }
  int num_joints() const { return static_cast<int>(joint_names.size()); }
};

/// Samples `gait` at t_k = kΔ over [0, gait.duration()]. Throws InvalidArgument if step Δ is not
/// finite, is ≤ 0 or does not divide the gait's duration (see make_step_grid).
GaitSamples sample_gait(const Gait& gait, double step);

}  // namespace bipedlqr::gait
