#include "runtime/experiment/experiment.h"

#include <algorithm>
#include <cmath>

#include "runtime/common/enum_names.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"

namespace bipedlqr {
namespace {
constexpr EnumName<ControllerKind> kControllerKindNames[] = {
    {ControllerKind::lqr, "lqr"}, {ControllerKind::tvlqr, "tvlqr"}, {ControllerKind::mpc, "mpc"}};
}  // namespace

const char* to_string(ControllerKind kind) { return enum_to_string(kControllerKindNames, kind); }

LqrDesignOptions design_options(const ExperimentSpec& s, double at) {
  LqrDesignOptions o;
  o.gamma = s.gamma;
  o.at = at;
  o.reduced = s.reduced;
  o.linearization.torque = s.torque;
  o.linearization.step = s.step;
  o.linearization.lock_angle = s.lock_angle;
  o.q_by_state = s.q_by_state;
  o.r_by_input = s.r_by_input;
  return o;
}

SimulationOptions simulation_options(const ExperimentSpec& s) {
  SimulationOptions so;
  so.duration = s.ssp;
  so.step = s.step;
  so.reference = s.reference;
  so.feedforward = s.feedforward || s.controller_kind == ControllerKind::mpc;  // the MPC's command is its whole input
  so.torque_limit = s.torque_limit;
  so.integrator = s.integrator;
  so.detect_falls = s.detect_falls;
  so.min_hip_height = s.min_hip_height;
  so.on_failure = s.on_failure;
  so.ground = s.ground;
  return so;
}

tvlqr::MpcOptions mpc_options(const ExperimentSpec& s) {
  tvlqr::MpcOptions o;
  o.horizon = s.mpc_horizon;
  o.resolve_period = s.mpc_resolve_period;
  o.torque_limit = s.torque_limit;
  return o;
}

ExperimentResult run_experiment(const ExperimentSpec& s) {
  ExperimentResult out;
  out.spec = s;
  const Model& m = find_model(s.model);
  gait::Gait g(s.gait, s.ssp);
  const std::string cv = s.controller_variant.empty() ? s.phase : s.controller_variant;
  std::vector<ScheduledController> schedule;
  std::optional<tvlqr::MpcController> mpc;
  if (s.controller_kind != ControllerKind::lqr) {
    if (s.reduced)
      throw InvalidArgument("run_experiment: a TV-LQR is designed on the full-order model, not the reduced one");
    if (s.schedule.size() != 1 || s.schedule.front() != 0)
      throw InvalidArgument(
          "run_experiment: a TV-LQR has a gain every control period; it takes no schedule of LQR designs");
    tvlqr::TvlqrOptions o;
    o.period = s.control_period;
    o.weights = design_options(s, 0);
    o.terminal = s.terminal;
    const gait::Reference reference(g, s.step, s.reference);
    try {
      out.tvlqr = tvlqr::design_tvlqr(m, cv, reference, o);
    } catch (const NoSolution& e) {
      throw NoSolution("designing the TV-LQR for " + cv + " of " + s.model + ", gamma = " + format_number(s.gamma) +
                       ": " + e.what());
    }
    if (s.controller_kind == ControllerKind::tvlqr) {
      schedule = out.tvlqr->schedule;
      out.cpu_per_control_step_s = out.tvlqr->design_time_s / static_cast<double>(schedule.size());
    } else {
      mpc.emplace(*out.tvlqr, mpc_options(s));
      schedule = mpc->initial_schedule(out.tvlqr->x_star.front());
    }
  }
  for (double t : s.schedule) {
    if (s.controller_kind != ControllerKind::lqr) break;
    const LqrDesignOptions o = design_options(s, t);
    try {
      out.designs.push_back(design_lqr(m, cv, g, o));
    } catch (const NoSolution& e) {
      throw NoSolution("designing the controller for " + cv + (s.reduced ? " (reduced)" : "") + " of " + s.model +
                       " at t = " + format_number(t) + " s, gamma = " + format_number(s.gamma) + ": " + e.what());
    }
    schedule.push_back({t, out.designs.back().controller});
  }
  SimulationOptions so = simulation_options(s);
  if (mpc) {
    if (s.controller_kind == ControllerKind::mpc && s.phase != cv)
      throw InvalidArgument("run_experiment: the MPC reads the phase's state: design it on the phase (" + s.phase +
                            "), not " + cv);
    so.supervisor = &*mpc;
  }
  out.sim = simulate(m, s.phase, g, schedule, s.faults, so);
  if (mpc) {
    out.mpc = mpc->stats();
    out.cpu_per_control_step_s =
        (out.tvlqr->design_time_s + out.mpc->solve_time_s) / static_cast<double>(std::max(1L, out.mpc->control_steps));
  }
  if (out.sim.failure_kind == FailureKind::integrator && s.integrator.kind == IntegratorKind::rk4) {
    // RK4's stability region reaches 2.785 along the negative real axis.
    double fastest = 0;
    for (const LqrDesign& d : out.designs)
      fastest = std::max(fastest, d.care.closed_loop_eigenvalues.cwiseAbs().maxCoeff());
    if (fastest > 0)
      out.sim.failure += "; rk4 at dt = " + format_number(s.integrator.step, 3) +
                         " s, while the fastest closed-loop eigenvalue, |λ| = " + format_number(fastest, 3) +
                         " 1/s, needs dt below about " + format_number(2.785 / fastest, 2) +
                         " s (or an implicit integrator: rodas, bdf)";
  }

  // Scored over the step instants reached; the actuated PI over the joints no fault touches (also
  // when the run fell before a scheduled fault).
  report::ScoreOptions score;
  const Variant& full = find_variant(m, s.phase);
  for (int i = 0; i < full.num_q; ++i) {
    bool dead = false;
    for (const FaultEvent& f : s.faults) dead |= f.joint == full.coordinate_names[i];
    if (!dead) score.actuated.push_back(full.coordinate_names[i]);
  }
  out.score = report::score_run(m, s.phase, out.sim, score);
  return out;
}

}  // namespace bipedlqr
