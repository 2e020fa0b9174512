#include "runtime/fault/composed_supervisor.h"

#include <algorithm>
#include <cmath>

#include "runtime/common/error.h"
#include "runtime/common/format.h"

namespace bipedlqr {

namespace {

// Whether `t` (a multiple of the composed period) is a sample of a supervisor of period `p`.
bool due(double t, double p) {
  const double k = std::round(t / p);
  return std::abs(t - k * p) <= 1e-9 * p;
}

}  // namespace

void ComposedSupervisor::check_periods(double a, double b) {
  const double ratio = std::max(a, b) / std::min(a, b);
  if (!(std::abs(ratio - std::round(ratio)) <= 1e-9 * ratio))
    throw InvalidArgument("fault walk: the MPC's control period " + format_number(a) +
                          " s and the detection's sampling period " + format_number(b) +
                          " s: one must be a whole multiple of the other (both are sampled in one run)");
}

ComposedSupervisor::ComposedSupervisor(Supervisor& nominal, FaultSupervisor& fault) : nominal_(nominal), fault_(fault) {
  check_periods(nominal.period(), fault.period());
  period_ = std::min(nominal.period(), fault.period());
}

SupervisorAction ComposedSupervisor::sample(const SupervisorView& view) {
  SupervisorAction act;
  if (due(view.time, fault_.period())) {
    const bool had_control = !fault_.nominal_in_control();
    act = fault_.sample(view);
    if (had_control && fault_.nominal_in_control()) handing_back_ = true;
    if (!fault_.nominal_in_control()) handing_back_ = false;
  }
  if (fault_.nominal_in_control() && due(view.time, nominal_.period())) {
    const SupervisorAction n = nominal_.sample(view);
    if (n.schedule) {
      act.schedule = n.schedule;
      act.bumpless_time = handing_back_ ? fault_.bumpless_time() : n.bumpless_time;
      handing_back_ = false;
    }
    // The nominal controller (the MPC) asks for no brake; if one did, the fault supervisor's own
    // request at the same sample comes first.
    if (act.brake.empty()) act.brake = n.brake;
    if (act.release.empty()) act.release = n.release;
  }
  return act;
}

}  // namespace bipedlqr
