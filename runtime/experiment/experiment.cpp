#include "runtime/experiment/experiment.h"

#include <cmath>

#include "runtime/common/error.h"

namespace bipedlqr {

ExperimentResult run_experiment(const ExperimentSpec& s) {
  ExperimentResult out;
  out.spec = s;
  const Model& m = find_model(s.model);
  gait::Gait g = default_gait(m, s.phase, s.ssp);
  const std::string cv = s.controller_variant.empty() ? s.phase : s.controller_variant;
  std::vector<ScheduledController> schedule;
  for (double t : s.schedule) {
    LqrDesignOptions o;
    o.gamma = s.gamma;
    o.at = t;
    o.reduced = s.reduced;
    o.linearization.torque = s.torque;
    o.linearization.step = s.step;
    o.linearization.lock_angle = s.lock_angle;
    o.q_by_state = s.q_by_state;
    o.r_by_input = s.r_by_input;
    try {
      out.designs.push_back(design_lqr(m, cv, g, o));
    } catch (const NoSolution& e) {
      throw NoSolution("designing the controller for " + cv + (s.reduced ? " (reduced)" : "") + " of " + s.model +
                       " at t = " + std::to_string(t) + " s, gamma = " + std::to_string(s.gamma) + ": " + e.what());
    }
    schedule.push_back({t, out.designs.back().controller});
  }
  SimulationOptions so;
  so.duration = s.ssp;
  so.step = s.step;
  so.reference = s.reference;
  so.feedforward = s.feedforward;
  so.torque_limit = s.torque_limit;
  so.integrator = s.integrator;
  out.sim = simulate(m, s.phase, g, schedule, s.faults, so);

  const Variant& full = find_variant(m, s.phase);
  for (int i = 0; i < full.num_q; ++i) {
    bool dead = false;
    for (const FaultEvent& f : s.faults) dead |= f.joint == full.coordinate_names[i];
    if (!dead) out.actuated.push_back(full.coordinate_names[i]);
  }
  // Score over the step instants reached.
  const double reached = out.sim.completed ? s.ssp : out.sim.failed_at;
  const int k = static_cast<int>(std::floor(reached / s.step + 1e-9));
  if (k >= 1) {
    metrics::MetricsOptions mo;
    mo.duration = out.sim.completed ? s.ssp : k * s.step;
    mo.step = s.step;
    mo.subset = out.actuated;
    out.metrics = metrics::ComputeMetrics(out.sim.trajectory, mo);
  }
  // Swing foot at the end against the reference's final pose.
  const auto& tr = out.sim.trajectory;
  const int last = tr.num_samples() - 1;
  std::vector<double> P(2 * full.num_points), Pr(2 * full.num_points);
  Eigen::VectorXd q = tr.state.row(last).head(full.num_q).transpose(), qr = tr.reference.row(last).head(full.num_q).transpose();
  full.joint_positions(q.data(), nullptr, P.data());
  full.joint_positions(qr.data(), nullptr, Pr.data());
  const int sw = full.num_points - 1;
  out.swing_foot_error_m = std::hypot(P[2 * sw] - Pr[2 * sw], P[2 * sw + 1] - Pr[2 * sw + 1]);
  return out;
}


}  // namespace bipedlqr
