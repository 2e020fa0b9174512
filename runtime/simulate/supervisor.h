// A supervisor sampled during a run: it sees what the controller's sensors would (the state; it
// adds its own noise) and the torque the controller commands, and may switch the controller or
// put a joint's brake on or off. runtime/fault builds the fault-tolerant walk's detector, mode
// switching and brake policy on it; simulate() knows nothing of them.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace bipedlqr {

struct ScheduledController;

/// What the supervisor sees at a sample.
struct SupervisorView {
  double time = 0;                                        ///< s, the run's time
  const Eigen::VectorXd* x = nullptr;                     ///< the plant's phase state [q; q̇] (rad, rad/s)
  const Eigen::VectorXd* command = nullptr;               ///< the controller's command per phase coordinate, N·m
  const std::vector<std::string>* coordinates = nullptr;  ///< the phase's coordinate names
};

/// What the supervisor asks for at a sample. Empty strings and a null schedule ask for nothing.
struct SupervisorAction {
  /// Switch to this schedule (its entries' start times must be those of the run's schedule; the
  /// pointee must outlive the run).
  const std::vector<ScheduledController>* schedule = nullptr;
  /// Bumpless transfer: the step Δu = u_old − u_new that the switch makes in the command is added
  /// back and decays as Δu·exp(−(t − t_s)/τ), τ = this (s); 0 switches hard.
  double bumpless_time = 0;
  /// Put this joint's brake on: the plant locks it where it is (an impulse on that joint alone:
  /// the other coordinates' generalized momentum is kept). Ignored, and logged, where the plant
  /// cannot: another joint has failed (the model's variants have one passive joint), or the joint
  /// is already held.
  std::string brake;
  /// Release this joint's brake: the plant lets it go free (its motor dead) or driven (healthy); a
  /// seized joint stays locked (logged).
  std::string release;
};

class Supervisor {
 public:
  virtual ~Supervisor() = default;
  /// The sampling period, s (> 0). Samples fall at k·period of the run's time, from 0.
  virtual double period() const = 0;
  virtual SupervisorAction sample(const SupervisorView& view) = 0;
  /// Whether the run records each sample as a trajectory row (the accepted step's cubic Hermite
  /// interpolant there; a sample that acts is a row of the integrator's own state in any case).
  virtual bool record_samples() const { return false; }
};

}  // namespace bipedlqr
