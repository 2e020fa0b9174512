// The recorded trajectory of a run as CSV: one row per sample, named columns, every number at full
// precision (it parses back to the same double).
#pragma once

#include <string>
#include <vector>

#include "runtime/metrics/trajectory.h"
#include "runtime/simulate/simulate.h"

namespace bipedlqr::report {

/// The header: `time`, then `q:<joint>` (rad), `qd:<joint>` (rad/s) for the joints in the
/// trajectory's order, `r:<joint>` (rad) and `rd:<joint>` (rad/s) for the reference, and
/// `u:<joint>` (N·m) for its torque_names. 1 + 4n + m columns.
std::vector<std::string> trajectory_csv_columns(const metrics::Trajectory& trajectory);

/// The CSV text: the header line, then one line per sample, ',' separated, '\n' terminated. Numbers
/// are the shortest decimal form that reads back to the same double (std::to_chars), '.' as decimal
/// separator whatever the locale; a non-finite value (a failed run's last sample) is written `nan`,
/// `inf` or `-inf`. Throws InvalidArgument if the trajectory is invalid (validate_trajectory).
std::string trajectory_csv(const metrics::Trajectory& trajectory);

/// Writes trajectory_csv(result.trajectory) to `path` atomically (write_file_atomic). Throws
/// InvalidArgument (a bad trajectory or path) or IoError, naming the path.
void write_trajectory_csv(const std::string& path, const SimulationResult& result);

}  // namespace bipedlqr::report
