#include "runtime/metrics/performance_index.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "runtime/common/error.h"
#include "runtime/common/format.h"

namespace bipedlqr::metrics {

namespace {

// The last row i with |time[i] − t| ≤ tol; throws if there is none.
Eigen::Index find_row(const Eigen::VectorXd& time, int k, double t, double tol) {
  const double* begin = time.data();
  const double* end = begin + time.size();
  const double* after = std::upper_bound(begin, end, t + tol);
  if (after != begin && *(after - 1) >= t - tol) return (after - 1) - begin;
  double nearest = *begin;
  if (after != end) nearest = *after;
  if (after != begin && (after == end || std::abs(*(after - 1) - t) < std::abs(*after - t))) {
    nearest = *(after - 1);
  }
  throw InvalidArgument("compute_metrics: the trajectory has no sample at step instant t_" + std::to_string(k) + " = " +
                        format_number(t) + " s (nearest sample at " + format_number(nearest) + " s, time_tolerance " +
                        format_number(tol) + " s)");
}

}  // namespace

Eigen::VectorXd column_peak_abs(const Eigen::MatrixXd& m) {
  Eigen::VectorXd peak(m.cols());
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    peak[c] = m.col(c).cwiseAbs().maxCoeff<Eigen::PropagateNaN>();
  }
  return peak;
}

TrajectoryMetrics compute_metrics(const Trajectory& trajectory, const MetricsOptions& options) {
  validate_trajectory(trajectory, "compute_metrics");
  if (!std::isfinite(options.time_tolerance) || options.time_tolerance < 0.0) {
    throw InvalidArgument("compute_metrics: options.time_tolerance = " + format_number(options.time_tolerance) +
                          " s must be finite and >= 0");
  }
  TrajectoryMetrics out;
  out.grid = gait::make_step_grid(options.duration, options.step, "compute_metrics");
  out.joint_names = trajectory.joint_names;
  out.torque_names = trajectory.torque_names;
  out.subset_names = options.subset.empty() ? trajectory.torque_names : options.subset;

  const Eigen::Index n = trajectory.num_joints();
  std::vector<Eigen::Index> subset_columns;
  for (const std::string& name : out.subset_names) {
    const auto it = std::find(out.joint_names.begin(), out.joint_names.end(), name);
    if (it == out.joint_names.end()) {
      throw InvalidArgument("compute_metrics: subset joint '" + name + "' is not a joint of the trajectory");
    }
    const Eigen::Index column = it - out.joint_names.begin();
    if (std::find(subset_columns.begin(), subset_columns.end(), column) != subset_columns.end()) {
      throw InvalidArgument("compute_metrics: subset repeats '" + name + "'");
    }
    subset_columns.push_back(column);
  }

  const Eigen::MatrixXd ep = position_error_deg(trajectory);
  const Eigen::MatrixXd ev = velocity_error_deg_per_s(trajectory);

  const Eigen::Index instants = out.grid.count + 1;
  out.step_rows.resize(instants);
  Eigen::MatrixXd step_ep(instants, n);
  Eigen::MatrixXd step_ev(instants, n);
  for (Eigen::Index k = 0; k < instants; ++k) {
    const int kk = static_cast<int>(k);
    const Eigen::Index row = find_row(trajectory.time, kk, out.grid.time(kk), options.time_tolerance);
    out.step_rows[k] = static_cast<int>(row);
    step_ep.row(k) = ep.row(row);
    step_ev.row(k) = ev.row(row);
  }

  out.position_pi_terms = step_ep.rowwise().squaredNorm();
  out.velocity_pi_terms = step_ev.rowwise().squaredNorm();
  out.all.position = out.position_pi_terms.sum();
  out.all.velocity = out.velocity_pi_terms.sum();
  for (Eigen::Index column : subset_columns) {
    out.subset.position += step_ep.col(column).squaredNorm();
    out.subset.velocity += step_ev.col(column).squaredNorm();
  }

  out.peak_position_error_deg = column_peak_abs(step_ep);
  out.peak_velocity_error_deg_per_s = column_peak_abs(step_ev);
  out.end_position_error_deg = step_ep.row(instants - 1).transpose();
  out.end_velocity_error_deg_per_s = step_ev.row(instants - 1).transpose();
  out.dense_peak_position_error_deg = column_peak_abs(ep);
  out.dense_peak_velocity_error_deg_per_s = column_peak_abs(ev);
  out.peak_abs_torque = column_peak_abs(trajectory.torque);
  return out;
}

}  // namespace bipedlqr::metrics
