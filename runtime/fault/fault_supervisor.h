// The fault-tolerant walk's supervisor: it detects a fault from the sensors (runtime/fault/
// fault_detection.h) or is told it after a delay, switches to the fault mode's controller, and, with
// brakes, locks a free joint when it swings near its reference angle and lets it go when the locked
// angle's error grows too large or when its leg lifts off: the mode goes free → locked → free (the
// thesis' "dragging limp", its section 4.3).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/fault/fault_detection.h"
#include "runtime/fault/mode_controllers.h"
#include "runtime/simulate/supervisor.h"

namespace bipedlqr {

enum class FaultStrategy {
  none,              ///< no reaction: the walk's controller keeps running (detection is still reported)
  switching,         ///< "switch": per-mode LQR
  mjls,              ///< the Markov-jump gains, before and after the fault
  switching_brakes,  ///< "switch+brakes"
  mjls_brakes,       ///< "mjls+brakes"
};
/// "none", "switch", "mjls", "switch+brakes", "mjls+brakes".
const char* to_string(FaultStrategy strategy);
/// The inverse of to_string; throws InvalidArgument naming `what` otherwise.
FaultStrategy parse_fault_strategy(std::string_view name, std::string_view what = "strategy");
/// The name in a file name: "switch-brakes" for "switch+brakes".
std::string file_stem(FaultStrategy strategy);
inline bool uses_brakes(FaultStrategy s) {
  return s == FaultStrategy::switching_brakes || s == FaultStrategy::mjls_brakes;
}
inline bool uses_mjls(FaultStrategy s) { return s == FaultStrategy::mjls || s == FaultStrategy::mjls_brakes; }

struct BrakeOptions {
  double lock_window = 0.05;    ///< rad: brake a free joint when |q_j − r_j(t)| is below this, > 0
  double release_error = 0.25;  ///< rad: release when |θ_lock − r_j(t)| exceeds this, > 0
  /// A joint of the swing leg is braked only before (1 − this)·t_f, so that it is locked before
  /// touchdown or not at all; in [0, 1).
  double touchdown_guard = 0.1;
};
/// Throws InvalidArgument (starting with `who`) for values outside the ranges above.
void check_brake_options(const BrakeOptions& options, std::string_view who);

/// A change of the controller's mode, or of a brake, at a walk time.
struct ModeChange {
  double time = 0;    ///< s, walk time
  std::string mode;   ///< to_string(FaultMode)
  std::string cause;  ///< "detected free:<joint>", "brake", "release", "lift-off", "repair", …
  /// The controller that acts from then on: "nominal lqr|tvlqr|mpc" (the walk's own), or the mode's
  /// "<mode> LQR" or "<mode> MJLS".
  std::string controller;
};

/// A fault the detector declared.
struct DetectedFault {
  double time = 0;  ///< s, walk time
  std::string joint;
  FaultKind kind = FaultKind::free;
};

/// A true fault as the walk resolved it: its walk time (for delay detection).
struct TrueFault {
  double time = 0;
  FaultKind kind = FaultKind::free;
  std::string joint;
};

/// The controller of each believed mode: without a reaction (`none`) always the walk's own
/// (nominal) controller; otherwise the mode's per-mode LQR or MJLS gains, except that in full mode
/// a TV-LQR or MPC walk's nominal controller acts (before a detection and after a repair) where an
/// LQR walk's MJLS strategy runs the full mode's MJLS gain. The nominal is the walk's LQR or TV-LQR
/// schedule, or the MPC, which samples beside this supervisor (composed_supervisor.h).
class FaultSupervisor : public Supervisor {
 public:
  /// `watched`: the joints the detector watches (those that can fail in the walk).
  FaultSupervisor(FaultStrategy strategy, const DetectionOptions& detection, const BrakeOptions& brakes,
                  double bumpless_time, ModeControllers& controllers, Walker& walker, std::vector<std::string> watched);

  /// Before step k (walk time `start`): the phase's observer, a brake whose joint now lifts off
  /// released. `truth`: the faults' walk times known so far (delay detection reads them).
  void begin_step(int k, double start, const std::vector<TrueFault>& truth);
  /// The controller schedule step k starts with (the believed mode's in its phase), or null where
  /// the nominal controller is itself a supervisor (the MPC) and in control: its own schedule.
  const std::vector<ScheduledController>* schedule() const { return schedule_; }
  /// Whether the walk's nominal controller acts (the full mode of a TV-LQR or MPC walk, or no
  /// reaction) through the nominal supervisor, the MPC (runtime/fault/composed_supervisor.h).
  bool nominal_in_control() const { return schedule_ == nullptr; }
  double bumpless_time() const { return bumpless_; }

  double period() const override { return detection_.period; }
  bool record_samples() const override { return record_samples_; }
  void set_record_samples(bool on) { record_samples_ = on; }
  SupervisorAction sample(const SupervisorView& view) override;

  const std::vector<ModeChange>& modes() const { return modes_; }
  const std::vector<DetectedFault>& detections() const { return detections_; }
  double seconds() const { return seconds_; }  ///< wall time in sample(): sensing, observer, policy
  const FaultMode& mode() const { return mode_; }
  /// Forgets the mode changes and detections after walk time t (the walk ended there).
  void discard_after(double t);
  bool braked() const { return braked_; }

 private:
  bool nominal_acts(const FaultMode& mode) const;  // in that mode the walk's own controller acts
  std::string controller_name(const FaultMode& mode) const;
  const std::vector<ScheduledController>* schedule_for(const FaultMode& mode);
  void set_mode(const FaultMode& mode, double walk_time, const std::string& cause, SupervisorAction& act);

  FaultStrategy strategy_;
  DetectionOptions detection_;
  BrakeOptions brakes_;
  double bumpless_;
  ModeControllers& controllers_;
  Walker& walker_;
  NoisySensor sensor_;
  ResidualDecision decision_;
  std::optional<MomentumObserver> observer_;
  int step_ = 0;
  double start_ = 0;
  std::vector<std::string> watchable_;
  std::vector<TrueFault> truth_;
  std::size_t truth_seen_ = 0;
  const Variant* phase_ = nullptr;
  std::vector<char> swing_;  // per phase coordinate: a joint of the swing leg (it does not move the hip)
  bool rebrake_ = false;
  double blank_until_ = 0;  // s, step time: the observer restarts at the first sample from it
  bool observing_ = false;
  FaultMode mode_;
  bool braked_ = false;
  std::string declared_joint_;
  const std::vector<ScheduledController>* schedule_ = nullptr;
  std::vector<ModeChange> modes_;
  std::vector<DetectedFault> detections_;
  double seconds_ = 0;
  bool record_samples_ = false;
  Eigen::VectorXd y_;                       // the measured state
  std::vector<char> watched_, watch_mask_;  // watch_mask_: the phase's coordinates that can fail
  std::vector<double> thresholds_;
};

}  // namespace bipedlqr
