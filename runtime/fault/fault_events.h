// Faults in a walk: an actuator that fails free or locked, or is repaired, at a time in the walk
// ("free:left_knee@1.3") or at a time in one of its steps ("free:left_knee@step:2:0.4").
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/simulate/simulate.h"

namespace bipedlqr {

struct WalkFault {
  FaultKind kind = FaultKind::free;
  std::string joint;
  /// s: the walk's time when `step` < 0, else the time in step `step` (0-based).
  double time = 0;
  int step = -1;
};

/// Parses "<kind>:<joint>@<t>" or "<kind>:<joint>@step:<k>:<t>" (kind free, locked or repair; k
/// from 1; t ≥ 0 and finite, s). Throws InvalidArgument naming `what` and the text otherwise.
WalkFault parse_walk_fault(std::string_view text, std::string_view what = "--fault");
/// The text parse_walk_fault reads (shortest round-trip numbers).
std::string to_string(const WalkFault& fault);

/// Checks a walk's faults against its steps, step duration t_f and joints: every joint one of
/// `joints`; a step within the walk; a step time below t_f·(1 + max_overrun), a walk time below
/// steps·t_f·(1 + max_overrun); in the walk's order (walk times and step times compare by the
/// nominal step start k·t_f), a fault only while no joint has failed and a repair only of the failed
/// joint. Throws InvalidArgument naming the fault.
void check_walk_faults(const std::vector<WalkFault>& faults, const std::vector<std::string>& joints, int steps,
                       double ssp, double max_overrun);

}  // namespace bipedlqr
