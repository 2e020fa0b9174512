// The thesis' performance index (Leines 2010, eq. 35) and the per-joint error and torque figures of
// a closed-loop SSP (chapter 4; the columns of Table 13).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "runtime/gait/gait.h"
#include "runtime/gait/gait_samples.h"
#include "runtime/metrics/trajectory.h"

namespace bipedlqr::metrics {

struct MetricsOptions {
  /// t_f and Δ: the step instants are t_k = kΔ, k = 0…N, N = t_f/Δ (gait::make_step_grid). A failed
  /// run may be scored over a shorter duration that Δ divides.
  double duration = 0;  ///< s, > 0 (required)
  double step = 0;      ///< s, > 0 and dividing duration (required)
  /// Joints of the subset PI (e.g. the actuated joints, thesis Fig. 37 / Table 12). Empty: the
  /// trajectory's torque_names, i.e. the joints that have an actuator.
  std::vector<std::string> subset;
  /// A trajectory row belongs to t_k when |t_i − t_k| ≤ time_tolerance (s). When several rows do (a
  /// sample before and after an event at t_k), the last one is used: the state and reference just
  /// after the event, consistent with a reference held over [t_k, t_k + Δ).
  double time_tolerance = 1e-9;
};

/// Eq. (35) computed separately for positions and velocities:
///   PI = Σ_{k=0}^{N} Σ_j e_j(t_k)²,  e = r − x,
/// with e in deg (position, PI in deg²) and deg/s (velocity, PI in (deg/s)²).
struct PerformanceIndex {
  double position = 0.0;
  double velocity = 0.0;
};

struct TrajectoryMetrics {
  std::vector<std::string> joint_names;   ///< n, the order of every per-joint vector below
  std::vector<std::string> subset_names;  ///< the joints summed in `subset`
  gait::StepGrid grid;                    ///< the step instants used
  Eigen::VectorXi step_rows;              ///< N + 1: the trajectory row used for t_k

  PerformanceIndex all;     ///< eq. (35) over all n joints
  PerformanceIndex subset;  ///< eq. (35) over subset_names only
  /// N + 1: the k-th term Σ_j e_j(t_k)² of `all` (their running sum is the PI's growth, Fig. 26).
  Eigen::VectorXd position_pi_terms;
  Eigen::VectorXd velocity_pi_terms;

  /// n: max_k |e_j(t_k)| over the step instants, deg and deg/s.
  Eigen::VectorXd peak_position_error_deg;
  Eigen::VectorXd peak_velocity_error_deg_per_s;
  /// n: the signed error e_j(t_N) at the end of the SSP, deg and deg/s.
  Eigen::VectorXd end_position_error_deg;
  Eigen::VectorXd end_velocity_error_deg_per_s;
  /// n: max_i |e_j(t_i)| over every trajectory row (the whole integration), deg and deg/s.
  Eigen::VectorXd dense_peak_position_error_deg;
  Eigen::VectorXd dense_peak_velocity_error_deg_per_s;

  std::vector<std::string> torque_names;  ///< m
  Eigen::VectorXd peak_abs_torque;        ///< m: max_i |u_a(t_i)| over every row, N·m
};

/// Scores a trajectory. A non-finite error or torque propagates into the figures it enters (NaN).
/// Throws InvalidArgument if the trajectory is invalid (validate_trajectory); if duration/step are
/// invalid (gait::make_step_grid); if time_tolerance is negative or not finite; if a subset name is
/// not a joint of the trajectory; or if some t_k has no trajectory row within time_tolerance (the
/// message gives k, t_k and the nearest sample time).
TrajectoryMetrics compute_metrics(const Trajectory& trajectory, const MetricsOptions& options = {});

/// Per column, max_i |m(i, c)|; NaN if the column holds a NaN. m must have at least one row.
Eigen::VectorXd column_peak_abs(const Eigen::MatrixXd& m);

}  // namespace bipedlqr::metrics
