#include "runtime/metrics/trajectory.h"

#include <cmath>
#include <set>
#include <string>
#include <utility>

#include "runtime/common/error.h"

namespace bipedlqr::metrics {

namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

std::string shape(const Eigen::MatrixXd& m) { return std::to_string(m.rows()) + " x " + std::to_string(m.cols()); }

void require_names(const std::vector<std::string>& names, const char* what, std::string_view caller) {
  std::set<std::string_view> seen;
  for (const std::string& name : names) {
    if (name.empty()) {
      throw InvalidArgument(std::string(caller) + ": trajectory." + what + " has an empty name");
    }
    if (!seen.insert(name).second) {
      throw InvalidArgument(std::string(caller) + ": trajectory." + what + " repeats '" + name + "'");
    }
  }
}

}  // namespace

Trajectory Trajectory::zeros(std::vector<std::string> joint_names, std::vector<std::string> torque_names,
                             int num_samples) {
  if (num_samples < 0) {
    throw InvalidArgument("Trajectory::zeros: num_samples = " + std::to_string(num_samples) + " must be >= 0");
  }
  Trajectory t;
  t.joint_names = std::move(joint_names);
  t.torque_names = std::move(torque_names);
  const Eigen::Index n = static_cast<Eigen::Index>(t.joint_names.size());
  const Eigen::Index m = static_cast<Eigen::Index>(t.torque_names.size());
  t.time.setZero(num_samples);
  t.state.setZero(num_samples, 2 * n);
  t.reference.setZero(num_samples, 2 * n);
  t.torque.setZero(num_samples, m);
  return t;
}

int Trajectory::joint_index(std::string_view name) const {
  for (std::size_t j = 0; j < joint_names.size(); ++j) {
    if (joint_names[j] == name) return static_cast<int>(j);
  }
  throw InvalidArgument("Trajectory::joint_index: no joint named '" + std::string(name) + "'");
}

void validate_trajectory(const Trajectory& trajectory, std::string_view caller) {
  const std::string who(caller);
  const Eigen::Index n = trajectory.num_joints();
  const Eigen::Index m = static_cast<Eigen::Index>(trajectory.torque_names.size());
  const Eigen::Index rows = trajectory.time.size();
  if (n == 0) throw InvalidArgument(who + ": trajectory.joint_names is empty");
  require_names(trajectory.joint_names, "joint_names", caller);
  require_names(trajectory.torque_names, "torque_names", caller);
  if (rows == 0) throw InvalidArgument(who + ": trajectory has no samples");
  if (trajectory.state.rows() != rows || trajectory.state.cols() != 2 * n) {
    throw InvalidArgument(who + ": trajectory.state is " + shape(trajectory.state) + ", expected " +
                          std::to_string(rows) + " x " + std::to_string(2 * n) + " (T x 2n)");
  }
  if (trajectory.reference.rows() != rows || trajectory.reference.cols() != 2 * n) {
    throw InvalidArgument(who + ": trajectory.reference is " + shape(trajectory.reference) + ", expected " +
                          std::to_string(rows) + " x " + std::to_string(2 * n) + " (T x 2n)");
  }
  if (trajectory.torque.rows() != rows || trajectory.torque.cols() != m) {
    throw InvalidArgument(who + ": trajectory.torque is " + shape(trajectory.torque) + ", expected " +
                          std::to_string(rows) + " x " + std::to_string(m) + " (T x torque_names.size())");
  }
  for (Eigen::Index i = 0; i < rows; ++i) {
    if (!std::isfinite(trajectory.time[i])) {
      throw InvalidArgument(who + ": trajectory.time[" + std::to_string(i) + "] is not finite");
    }
    if (i > 0 && trajectory.time[i] < trajectory.time[i - 1]) {
      throw InvalidArgument(who + ": trajectory.time decreases at sample " + std::to_string(i));
    }
  }
}

Eigen::MatrixXd position_error_deg(const Trajectory& trajectory) {
  validate_trajectory(trajectory, "position_error_deg");
  const Eigen::Index n = trajectory.num_joints();
  return kDegPerRad * (trajectory.reference.leftCols(n) - trajectory.state.leftCols(n));
}

Eigen::MatrixXd velocity_error_deg_per_s(const Trajectory& trajectory) {
  validate_trajectory(trajectory, "velocity_error_deg_per_s");
  const Eigen::Index n = trajectory.num_joints();
  return kDegPerRad * (trajectory.reference.rightCols(n) - trajectory.state.rightCols(n));
}

}  // namespace bipedlqr::metrics
