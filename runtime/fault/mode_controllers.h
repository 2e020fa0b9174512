// The controllers of the fault modes of a walk, designed on first use and cached per (phase, mode,
// lock-angle bucket): the per-mode LQR designs (the thesis' three controllers: the walk's own for
// "full", the reduced-model LQR for a free joint, the locked variant's LQR at the lock angle) and the
// Markov-jump (MJLS) gains of all modes at once from the coupled Riccati equations.
//
// The MJLS modes of a phase are full, free_j and locked_j for every joint j that can fail, all on
// the phase's full state x = [q; q̇] (the embedding we chose for the modes' different dimensions):
// free_j is the free variant's full-order linearization, whose input matrix is the full model's
// with joint j's column removed (equivalently zeroed); locked_j is the locked variant's model at
// the gait's angle of j, with q_j, q̇_j, which are not states of that plant, given the fictitious
// decay ẋ = −σx and no input, and its gain's columns on them set to zero. The jump rates: full →
// free_j and full → locked_j at fault_rate / (2·joints) each; with brakes free_j → locked_j at
// brake_rate and locked_j → free_j at release_rate.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "runtime/riccati/coupled_care.h"
#include "runtime/walk/walk.h"

namespace bipedlqr {

enum class ModeKind { full, free, locked };

/// A mode of the plant as the controller believes it.
struct FaultMode {
  ModeKind kind = ModeKind::full;
  std::string joint;      ///< free, locked: the failed joint
  double lock_angle = 0;  ///< locked: rad
  bool operator==(const FaultMode& o) const {
    return kind == o.kind && joint == o.joint && (kind != ModeKind::locked || lock_angle == o.lock_angle);
  }
};
/// "full", "free:<joint>", "locked:<joint>".
std::string to_string(const FaultMode& mode);

struct MjlsOptions {
  double fault_rate = 0.5;      ///< 1/s, the rate of leaving full, split evenly over the fault modes, ≥ 0
  double brake_rate = 2;        ///< 1/s, free_j → locked_j where brakes are used, ≥ 0
  double release_rate = 2;      ///< 1/s, locked_j → free_j where brakes are used, ≥ 0
  double fictitious_decay = 1;  ///< σ, 1/s, > 0
  CoupledCareOptions coupled;
};
/// Throws InvalidArgument (starting with `who`) for rates < 0 or not finite, σ ≤ 0.
void check_mjls_options(const MjlsOptions& options, std::string_view who);

/// What the MJLS designs of a phase and schedule time found.
struct MjlsReport {
  std::string phase;
  double at = 0;  ///< s, gait time
  bool brakes = false;
  std::vector<std::string> modes;
  int iterations = 0;
  double max_residual = 0;
};

class ModeControllers {
 public:
  /// `walker` (not owned) gives the phases, gaits, the step spec's design options and the walk's
  /// own controllers; `joints` the joints that can fail; lock angles are designed at the nearest
  /// multiple of lock_bucket (rad, > 0).
  ModeControllers(Walker& walker, std::vector<std::string> joints, double lock_bucket, MjlsOptions mjls);

  /// Step k's phase: the per-mode LQR schedule (the walk's own controllers for full: its LQR
  /// designs, or its TV-LQR).
  const std::vector<ScheduledController>& lqr(int k, const FaultMode& mode);
  /// Step k's phase: the MJLS gains of `mode` (rates with or without brakes).
  const std::vector<ScheduledController>& mjls(int k, const FaultMode& mode, bool brakes);
  // The schedules both return fit the runs of the walk's nominal controller: in a TV-LQR walk,
  // whose runs have a schedule entry at every knot (and a supervisor's schedule must have the run's
  // start times), every knot holds the design of the step spec's schedule active there; in an MPC
  // walk, which simulate runs with feed-forward on (the MPC's command includes its u*), a design
  // keeps its u* only with the spec's own feed-forward, as it would in an LQR walk.

  /// The lock angle a locked design uses for a joint locked at `angle`.
  double bucket(double angle) const;

  int designs() const { return designs_; }            ///< CARE designs solved (per-mode and per MJLS mode)
  double design_seconds() const { return seconds_; }  ///< wall time spent designing
  const std::vector<MjlsReport>& mjls_reports() const { return reports_; }

 private:
  Walker& walker_;
  std::vector<std::string> joints_;
  double bucket_;
  MjlsOptions mjls_;
  // A design's schedule at the step spec's schedule times, and at the nominal's run's times.
  const std::vector<ScheduledController>& on_run_times(int k, const std::string& key,
                                                       const std::vector<ScheduledController>& schedule);
  void drop_unasked_feedforward(std::vector<ScheduledController>& schedule) const;

  std::map<std::string, std::vector<ScheduledController>> cache_, on_knots_;
  std::vector<MjlsReport> reports_;
  int designs_ = 0;
  double seconds_ = 0;
};

}  // namespace bipedlqr
