#include "runtime/report/trajectory_csv.h"

#include <charconv>
#include <cmath>

#include "runtime/common/error.h"
#include "runtime/report/atomic_file.h"

namespace bipedlqr::report {

namespace {

void append_number(std::string& out, double v) {
  if (std::isnan(v)) {
    out += "nan";
    return;
  }
  if (std::isinf(v)) {
    out += v > 0 ? "inf" : "-inf";
    return;
  }
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);  // shortest round trip
  out.append(buffer, r.ptr);
}

}  // namespace

std::vector<std::string> trajectory_csv_columns(const metrics::Trajectory& t) {
  std::vector<std::string> columns{"time"};
  for (const char* prefix : {"q:", "qd:", "r:", "rd:"})
    for (const std::string& j : t.joint_names) columns.push_back(prefix + j);
  for (const std::string& j : t.torque_names) columns.push_back("u:" + j);
  return columns;
}

std::string trajectory_csv(const metrics::Trajectory& t) {
  metrics::validate_trajectory(t, "trajectory_csv");
  const std::vector<std::string> columns = trajectory_csv_columns(t);
  std::string out;
  out.reserve(static_cast<size_t>(t.num_samples() + 1) * columns.size() * 20);
  for (size_t c = 0; c < columns.size(); ++c) {
    if (c) out += ',';
    out += columns[c];
  }
  out += '\n';
  const Eigen::Index nx = t.state.cols(), m = t.torque.cols();
  for (Eigen::Index i = 0; i < t.num_samples(); ++i) {
    append_number(out, t.time[i]);
    for (Eigen::Index c = 0; c < nx; ++c) out += ',', append_number(out, t.state(i, c));
    for (Eigen::Index c = 0; c < nx; ++c) out += ',', append_number(out, t.reference(i, c));
    for (Eigen::Index c = 0; c < m; ++c) out += ',', append_number(out, t.torque(i, c));
    out += '\n';
  }
  return out;
}

void write_trajectory_csv(const std::string& path, const SimulationResult& result) {
  if (path.empty()) throw InvalidArgument("write_trajectory_csv: the path is empty");
  std::string text;
  try {
    text = trajectory_csv(result.trajectory);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument("write_trajectory_csv: '" + path + "': " + e.what());
  }
  write_file_atomic(path, text);
}

}  // namespace bipedlqr::report
