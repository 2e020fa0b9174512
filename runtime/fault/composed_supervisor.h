// The supervisor of a fault walk whose nominal controller is itself a supervisor (the MPC,
// runtime/tvlqr/mpc_controller.h): it samples the nominal one and the fault supervisor at their own
// periods and merges their actions. simulate() takes one supervisor at one period, so this one is
// sampled at the finer period (the coarser must be a whole multiple of it) and passes each sample
// on to whichever is due; both see the same view, so the observer reads the command the nominal
// controller actually gave over the last period.
//
// While the fault supervisor believes the nominal controller is in control (the full mode, or no
// reaction) the nominal's schedules go to the plant; once it switches to a fault mode's controller
// its schedule wins and the nominal is not sampled (the MPC does not solve for a controller that
// does not act). When it hands control back (a repair), the nominal's next action takes over, with
// the fault supervisor's bumpless transfer: until then, at most one nominal period, the per-mode
// controller stays. Brakes and releases are the fault supervisor's.
#pragma once

#include "runtime/fault/fault_supervisor.h"
#include "runtime/simulate/supervisor.h"

namespace bipedlqr {

class ComposedSupervisor : public Supervisor {
 public:
  /// Both must outlive this. Throws InvalidArgument when neither period is a whole multiple of the
  /// other (to 1e-9 relative), naming both.
  ComposedSupervisor(Supervisor& nominal, FaultSupervisor& fault);
  /// The check the constructor makes, on the two periods (s), for a walk's checks up front.
  static void check_periods(double nominal, double fault);

  double period() const override { return period_; }
  bool record_samples() const override { return fault_.record_samples(); }
  SupervisorAction sample(const SupervisorView& view) override;

 private:
  Supervisor& nominal_;
  FaultSupervisor& fault_;
  double period_ = 0;
  bool handing_back_ = false;  // the fault supervisor returned control: the nominal's next schedule takes over
};

}  // namespace bipedlqr
