// A recorded closed-loop trajectory: what a simulator fills and the metrics, CSV and plots read.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace bipedlqr::metrics {

/// One row per time sample i = 0…T−1. Columns are named by joint: column j of the position block
/// and column n + j of the velocity block belong to joint_names[j]; torque column a to
/// torque_names[a]. Units: s, rad, rad/s, N·m.
///
/// Times are non-decreasing; a repeated time is allowed (e.g. a sample just before and one just
/// after a controller switch or fault event at the same instant). State, reference and torque
/// values are not required to be finite: a failed run's last sample may be non-finite, and the
/// metrics then propagate it rather than hide it.
struct Trajectory {
  std::vector<std::string> joint_names;   ///< n: the columns of q, q̇ and of the reference
  std::vector<std::string> torque_names;  ///< m (may be 0): the actuated joints, columns of torque
  Eigen::VectorXd time;                   ///< T, s
  Eigen::MatrixXd state;                  ///< T × 2n, row i = x(t_i)ᵀ = [qᵀ q̇ᵀ]
  Eigen::MatrixXd reference;              ///< T × 2n, row i = r(t_i)ᵀ = [q_refᵀ q̇_refᵀ]
  Eigen::MatrixXd torque;                 ///< T × m, row i = u(t_i)ᵀ

  /// A zero-filled trajectory of `num_samples` rows with the given column names.
  static Trajectory zeros(std::vector<std::string> joint_names, std::vector<std::string> torque_names, int num_samples);

  int num_samples() const { return static_cast<int>(time.size()); }
  int num_joints() const { return static_cast<int>(joint_names.size()); }
  /// Index j of a joint in joint_names; throws InvalidArgument if absent.
  int joint_index(std::string_view name) const;
};

/// Throws InvalidArgument (message starts with `caller`) unless: n ≥ 1; joint and torque names
/// non-empty and unique within each list; T ≥ 1; state and reference are T × 2n; torque is T × m;
/// times finite and non-decreasing.
void validate_trajectory(const Trajectory& trajectory, std::string_view caller);

/// The error e = r − x of every sample converted to degrees (thesis eq. 34–35): T × n position
/// errors in deg and T × n velocity errors in deg/s. Throws as validate_trajectory.
Eigen::MatrixXd position_error_deg(const Trajectory& trajectory);
Eigen::MatrixXd velocity_error_deg_per_s(const Trajectory& trajectory);

}  // namespace bipedlqr::metrics
