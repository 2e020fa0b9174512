#include "runtime/fault/fault_events.h"

#include <algorithm>
#include <cmath>

#include "runtime/common/error.h"
#include "runtime/common/format.h"

namespace bipedlqr {

namespace {

double parse_time(std::string_view text, const std::string& where) {
  const std::string s(text);
  // Plain decimal digits (stod would also read leading blanks, a sign, hexadecimal and "inf").
  if (s.find_first_not_of("0123456789.eE-") != std::string::npos || (!s.empty() && s[0] == '-'))
    throw InvalidArgument(where + ": the time '" + s + "' is not a number of seconds ≥ 0");
  std::size_t used = 0;
  double t = 0;
  try {
    t = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (s.empty() || used != s.size() || !std::isfinite(t) || t < 0)
    throw InvalidArgument(where + ": the time '" + s + "' is not a finite number of seconds ≥ 0");
  return t;
}

}  // namespace

WalkFault parse_walk_fault(std::string_view text, std::string_view what) {
  const std::string where = std::string(what) + " '" + std::string(text) + "'";
  const std::size_t colon = text.find(':'), at = text.find('@');
  if (colon == std::string_view::npos || at == std::string_view::npos || at < colon)
    throw InvalidArgument(where +
                          ": expected <kind>:<joint>@<t> or <kind>:<joint>@step:<k>:<t> (kind free, locked or "
                          "repair)");
  WalkFault f;
  f.kind = parse_fault_kind(text.substr(0, colon), what);
  f.joint = std::string(text.substr(colon + 1, at - colon - 1));
  if (f.joint.empty()) throw InvalidArgument(where + ": no joint");
  std::string_view when = text.substr(at + 1);
  if (when.rfind("step:", 0) == 0) {
    when.remove_prefix(5);
    const std::size_t c = when.find(':');
    if (c == std::string_view::npos) throw InvalidArgument(where + ": expected step:<k>:<t>");
    const std::string k(when.substr(0, c));
    std::size_t used = 0;
    long step = 0;
    try {
      step = std::stol(k, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (k.empty() || k.find_first_not_of("0123456789") != std::string::npos || used != k.size() || step < 1 ||
        step > 1'000'000)
      throw InvalidArgument(where + ": the step '" + k + "' is not a step number from 1");
    f.step = static_cast<int>(step - 1);
    f.time = parse_time(when.substr(c + 1), where);
  } else {
    f.time = parse_time(when, where);
  }
  return f;
}

std::string to_string(const WalkFault& f) {
  return std::string(to_string(f.kind)) + ":" + f.joint + "@" +
         (f.step >= 0 ? "step:" + std::to_string(f.step + 1) + ":" : std::string()) + format_number(f.time);
}

void check_walk_faults(const std::vector<WalkFault>& faults, const std::vector<std::string>& joints, int steps,
                       double ssp, double max_overrun) {
  std::string failed;
  double last = 0;
  for (const WalkFault& f : faults) {
    const std::string where = "fault " + to_string(f);
    if (std::find(joints.begin(), joints.end(), f.joint) == joints.end()) {
      std::string list;
      for (const std::string& j : joints) list += (list.empty() ? "" : ", ") + j;
      throw InvalidArgument(where + ": '" + f.joint + "' is not a joint that can fail in this walk (" + list + ")");
    }
    const double longest = ssp * (1 + max_overrun);
    if (f.step >= steps) throw InvalidArgument(where + ": the walk has " + std::to_string(steps) + " steps");
    if (f.step >= 0 && !(f.time < longest))
      throw InvalidArgument(where + ": a step lasts at most " + format_number(longest) + " s");
    if (f.step < 0 && !(f.time < steps * longest))
      throw InvalidArgument(where + ": the walk of " + std::to_string(steps) + " steps lasts at most " +
                            format_number(steps * longest) + " s");
    const double nominal = f.step >= 0 ? f.step * ssp + f.time : f.time;
    if (nominal < last)
      throw InvalidArgument(where + ": the faults must be given in the walk's order (at " + format_number(nominal) +
                            " s, after one at " + format_number(last) + " s)");
    last = nominal;
    if (f.kind == FaultKind::repair) {
      if (failed != f.joint) throw InvalidArgument(where + ": a repair of " + f.joint + ", which has not failed");
      failed.clear();
    } else {
      if (!failed.empty())
        throw InvalidArgument(where + ": " + failed +
                              " has failed already and the model's variants have one passive joint: repair it first");
      failed = f.joint;
    }
  }
}

}  // namespace bipedlqr
