// The regulator's reference r(t) = [q_ref(t); q̇_ref(t)] (Leines 2010, Fig. 17–18 and chapter 4: a
// new regulator trajectory at each step instant t_k = kΔ, from the samples of Table 6).
#pragma once

#include <string_view>

#include <Eigen/Core>

#include "runtime/gait/gait.h"
#include "runtime/gait/gait_samples.h"

namespace bipedlqr::gait {

/// How the reference is presented between the step instants.
enum class ReferenceMode {
  /// Linear interpolation between the samples (t_k, q(t_k)) and (t_k, backward_velocity(t_k)):
  /// positions AND velocities are both interpolated from the sampled table, as Simulink's From
  /// Workspace block does. What the thesis' results were computed with; the default.
  interpolated,
  /// Sample k (position and backward-difference velocity) held over [t_k, t_k + Δ).
  held,
  /// The smooth polynomial q(t) and its analytic derivative q̇(t).
  polynomial,
};

/// "interpolated", "held", "polynomial".
const char* to_string(ReferenceMode mode);
/// The inverse of to_string; throws InvalidArgument naming `what` (e.g. the option) and the mode.
ReferenceMode parse_reference_mode(std::string_view name, std::string_view what = "reference mode");

/// Times within kInstantTolerance·Δ below a step instant t_k count as t_k in the held mode, so that
/// t = 3·0.1 (= 0.30000000000000004) and t = 0.3 both select sample 3.
inline constexpr double kInstantTolerance = 1e-9;

/// r(t) for one SSP. Outside [0, t_f] every mode presents its value at the nearer end (clamped
/// time), so an integrator stage slightly past t_f is harmless.
class Reference {
 public:
  /// Samples the gait at step Δ (sample_gait). Throws InvalidArgument if Δ is not finite, ≤ 0 or
  /// does not divide gait.duration().
  Reference(Gait gait, double step, ReferenceMode mode = ReferenceMode::interpolated);

  /// Writes r(t) = [q_ref; q̇_ref] (rad, rad/s) into r, of size 2·num_joints(). Does not allocate.
  /// Throws InvalidArgument if t is not finite or r has the wrong size.
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> r) const;
  Eigen::VectorXd evaluate(double t) const;

  /// The step instant index k that the held mode presents at t: floor(t/Δ + kInstantTolerance)
  /// clamped to [0, N]. Throws InvalidArgument if t is not finite.
  int held_index(double t) const;

  ReferenceMode mode() const { return mode_; }
  int num_joints() const { return gait_.num_joints(); }
  double duration() const { return gait_.duration(); }
  double step() const { return samples_.grid.step; }
  const Gait& gait() const { return gait_; }
  const GaitSamples& samples() const { return samples_; }

 private:
  Gait gait_;
  GaitSamples samples_;
  ReferenceMode mode_;
};

}  // namespace bipedlqr::gait
