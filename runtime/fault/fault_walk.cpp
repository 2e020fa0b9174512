#include "runtime/fault/fault_walk.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/fault/composed_supervisor.h"

namespace bipedlqr {

using Eigen::VectorXd;

std::vector<std::string> failable_joints(const Walker& walker) {
  const Model& m = find_model(walker.spec().step.model);
  const Variant& a = find_variant(m, walker.phase(0));
  const Variant& b = find_variant(m, walker.phase(1));
  std::vector<std::string> out;
  for (int i = 0; i < a.num_q; ++i)
    if (std::any_of(b.coordinate_names, b.coordinate_names + b.num_q,
                    [&](const char* c) { return std::string(c) == a.coordinate_names[i]; }))
      out.emplace_back(a.coordinate_names[i]);
  return out;
}

FaultWalkResult run_fault_walk(const FaultWalkSpec& spec) {
  Walker walker(spec.walk);
  ModeControllers controllers(walker, failable_joints(walker), spec.lock_bucket, spec.mjls);
  return run_fault_walk(spec, walker, controllers);
}

FaultWalkResult run_fault_walk(const FaultWalkSpec& spec, Walker& walker, ModeControllers& controllers) {
  const auto wall0 = std::chrono::steady_clock::now();
  const WalkSpec& ws = walker.spec();
  if (!ws.step.faults.empty())
    throw InvalidArgument("fault walk: give the faults as the fault walk's (WalkFault), not the step's");
  check_walk_faults(spec.faults, failable_joints(walker), ws.steps, ws.step.ssp, ws.max_overrun);
  check_detection_options(spec.detection, "fault walk");
  check_brake_options(spec.brakes, "fault walk");
  if (ws.step.controller_kind == ControllerKind::mpc)
    ComposedSupervisor::check_periods(ws.step.control_period, spec.detection.period);
  const double design0 = controllers.design_seconds();
  const std::size_t reports0 = controllers.mjls_reports().size();
  FaultSupervisor sup(spec.strategy, spec.detection, spec.brakes, spec.bumpless_time, controllers, walker,
                      failable_joints(walker));
  sup.set_record_samples(spec.record_samples);
  const Model& m = find_model(ws.step.model);

  FaultWalkResult res;
  WalkResult& w = res.walk;
  w.spec = ws;
  std::vector<WalkFault> pending = spec.faults;
  std::vector<TrueFault> truth;  // the faults' walk times, as far as known
  // The plant's truth carried from step to step.
  std::string failed;
  FaultKind failed_kind = FaultKind::free;
  std::optional<VectorXd> x0;
  double t = 0;
  Eigen::Vector2d foot = Eigen::Vector2d::Zero();
  double pi_sum = 0;
  int pi_count = 0;
  for (int k = 0; k < ws.steps; ++k) {
    const Variant& full = find_variant(m, walker.phase(k));
    const double t_end = ws.step.ssp * (ws.touchdown == TouchdownMode::event ? 1 + ws.max_overrun : 1.0);
    // This step's faults: the carried state at t = 0, then the pending faults that fall in it.
    std::vector<FaultEvent> faults;
    if (!failed.empty()) {
      FaultEvent f{0.0, failed_kind, failed, {}};
      if (failed_kind == FaultKind::locked && x0)
        for (int i = 0; i < full.num_q; ++i)
          if (failed == full.coordinate_names[i]) f.lock_angle = (*x0)[i];
      faults.push_back(f);
    }
    const std::size_t carried = faults.size();
    std::size_t offered = 0;
    for (const WalkFault& f : pending) {
      if (f.step >= 0 && f.step != k) break;  // a later step's (an earlier one's was dropped below)
      const double st = f.step >= 0 ? f.time : std::max(0.0, f.time - t);
      if (!(st < t_end)) break;
      faults.push_back({st, f.kind, f.joint, {}});
      truth.push_back({t + st, f.kind, f.joint});
      ++offered;
    }
    if (ws.step.controller_kind != ControllerKind::lqr) {
      // The walk's periodic TV-LQR (the MPC's model), designed once per walker: a design's time.
      const auto design_start = std::chrono::steady_clock::now();
      walker.tvlqr_design(k);
      res.design_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - design_start).count();
    }
    sup.begin_step(k, t, truth);
    const auto sim0 = std::chrono::steady_clock::now();
    const double detect0 = sup.seconds();
    // The nominal controller: the walk's LQR or TV-LQR schedule (the supervisor's), or the MPC
    // sampled beside the supervisor, its first solve the step's schedule while it is in control.
    const std::vector<ScheduledController>* schedule = sup.schedule();
    Supervisor* supervisor = &sup;
    std::optional<tvlqr::MpcController> mpc;
    std::optional<ComposedSupervisor> composed;
    if (ws.step.controller_kind == ControllerKind::mpc) {
      mpc.emplace(walker.tvlqr_design(k), mpc_options(ws.step));
      if (!schedule) schedule = &mpc->initial_schedule(x0 ? *x0 : walker.reference_start(k));
      supervisor = &composed.emplace(*mpc, sup);
    }
    WalkStep st = walker.run_step(k, x0, t, faults, schedule, supervisor);
    if (mpc) (w.mpc ? *w.mpc : w.mpc.emplace()) += mpc->stats();
    res.simulate_s +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - sim0).count() - (sup.seconds() - detect0);
    st.stance_foot = foot;
    // Which faults the plant saw: the carried ones, then the offered ones in order.
    std::size_t applied = 0;
    for (const PlantEvent& e : st.run.plant_events) {
      if (!e.is_fault()) {
        res.plant_events.push_back({t + e.time, e.what});
        continue;
      }
      if (applied++ < carried) continue;
      res.plant_events.push_back({t + e.time, e.what});
      const WalkFault& f = pending[applied - carried - 1];
      if (f.kind == FaultKind::repair)
        failed.clear();
      else
        failed = f.joint, failed_kind = f.kind;
      if (!res.fault_time && f.kind != FaultKind::repair) res.fault_time = t + e.time;
    }
    const std::size_t used = applied - std::min(applied, carried);
    truth.resize(truth.size() - (offered - used));  // those offered but not reached wait for the next step
    pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(used));
    // A step's own fault it did not reach is not reached at all.
    while (!pending.empty() && pending.front().step == k) {
      res.faults_not_reached.push_back(to_string(pending.front()));
      pending.erase(pending.begin());
    }

    if (st.failure_kind != WalkFailure::none) {
      w.failure_kind = st.failure_kind;
      w.failure = "step " + std::to_string(k + 1) + " (" + st.phase + "): " + st.failure;
      w.failed_step = k;
    }
    if (st.pi) pi_sum += st.pi->position, ++pi_count;
    if (st.touched_down)
      res.worst_touchdown_error = std::max(res.worst_touchdown_error.value_or(0.0), st.touchdown_error);
    if (st.peak_torque.size()) res.peak_torque = std::max(res.peak_torque, st.peak_torque.maxCoeff());
    if (w.failure_kind != WalkFailure::none) {
      sup.discard_after(t + st.duration);  // the supervisor ran on with the pinned model past the failure
      w.steps.push_back(std::move(st));
      break;
    }
    x0 = walker.transition(k, st.run.trajectory.state.row(st.run.trajectory.num_samples() - 1).transpose(), &st);
    t += st.duration;
    foot += st.touchdown_point;
    foot.y() = 0;
    w.steps.push_back(std::move(st));
    ++w.steps_completed;
  }
  for (const WalkFault& f : pending) res.faults_not_reached.push_back(to_string(f));
  w.completed = w.failure_kind == WalkFailure::none;
  w.designs = walker.designs() + controllers.designs();
  w.cycle_sweeps = walker.cycle_sweeps();
  res.modes = sup.modes();
  res.detections = sup.detections();
  if (pi_count) res.mean_pi_position = pi_sum / pi_count;
  // Latency and false alarms against the plant's faults.
  std::vector<PlantEvent> faults;
  for (const PlantEvent& e : res.plant_events)
    if (e.is_fault()) faults.push_back(e);
  for (const DetectedFault& d : res.detections) {
    // The plant's failed joint at the detection.
    std::string joint, kind;
    for (const PlantEvent& e : faults) {
      if (e.time > d.time + 1e-12) break;
      const std::size_t c = e.what.find(':');
      if (e.what.rfind("repair:", 0) == 0)
        joint.clear(), kind.clear();
      else
        joint = e.what.substr(c + 1), kind = e.what.substr(0, c);
    }
    if (joint.empty() || joint != d.joint) {
      ++res.false_alarms;
      continue;
    }
    if (res.fault_time && !res.detection_latency) {
      res.detection_latency = d.time - *res.fault_time;
      res.detected_correctly = kind == to_string(d.kind);
    }
  }
  res.design_s += controllers.design_seconds() - design0;
  res.mjls.assign(controllers.mjls_reports().begin() + static_cast<std::ptrdiff_t>(reports0),
                  controllers.mjls_reports().end());
  res.detect_s = sup.seconds();
  w.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace bipedlqr
