// bench_faults: how long fault-tolerant walking takes on the default model (leines2010):
//   - the fault study `faults --scenarios 1000 --steps 4` (five strategies each: 5000 walks) on one
//     thread and on two: scenarios/s, the speed-up, and the share of the walks' time in design,
//     simulation and detection (target: ≤ 10 s on both cores);
//   - one 4-step walk with a fault under the supervisor beside the same walk without one (the
//     plain walk of the same spec, the fault given to the step): the supervisor's overhead;
//   - one design: a per-mode LQR (a free joint's reduced design, a locked joint's at a new angle)
//     and the MJLS gains of a phase (9 modes, with and without brakes), beside the walk's own LQR.
// Median wall time of repeated runs; prints figures and ratios, asserts nothing.
//
//   bench_faults [--quick]   (--quick: 100 scenarios, fewer repeats)
#include <cstdio>
#include <cstring>
#include <functional>

#include "bench/bench_timing.h"
#include "runtime/control/lqr_design.h"
#include "runtime/experiment/experiment.h"
#include "runtime/fault/fault_study.h"
#include "runtime/preset/thesis.h"

namespace {

using namespace bipedlqr;
using bench::median_time;

FaultWalkSpec walk_spec(int steps) {
  FaultWalkSpec s;
  s.walk.step = thesis::experiment();
  s.walk.step.torque = OperatingTorque::inverse_dynamics;  // bipedlqr walk's defaults
  s.walk.steps = steps;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const int repeats = quick ? 3 : 5;

  FaultStudyOptions o;
  o.scenarios = quick ? 100 : 1000;
  o.seed = 1;
  o.walk = walk_spec(4);
  for (int threads : {1, 2}) {
    o.threads = threads;
    const FaultStudyResult r = run_fault_study(o);
    const double busy = r.design_s + r.simulate_s + r.detect_s;
    std::printf(
        "faults --scenarios %d --steps 4, %d thread%s: %.2f s, %.1f scenarios/s (%zu walks); design %.1f %%, "
        "simulation %.1f %%, detection %.1f %% of the walks' time%s\n",
        o.scenarios, threads, threads == 1 ? "" : "s", r.wall_s, o.scenarios / r.wall_s,
        r.scenarios.size() * o.strategies.size(), 100 * r.design_s / busy, 100 * r.simulate_s / busy,
        100 * r.detect_s / busy, threads == 2 ? " (target ≤ 10 s on both cores)" : "");
  }

  // One supervised walk beside the plain walk of the same fault.
  FaultWalkSpec fw = walk_spec(4);
  fw.faults = {parse_walk_fault("free:left_knee@0.5")};
  fw.strategy = FaultStrategy::none;
  Walker walker(fw.walk);
  ModeControllers mc(walker, failable_joints(walker), fw.lock_bucket, fw.mjls);
  run_fault_walk(fw, walker, mc);  // designs cached
  const double supervised = median_time([&] { run_fault_walk(fw, walker, mc); }, repeats);
  WalkSpec plain_spec = fw.walk;
  plain_spec.step.faults = {{0.5, FaultKind::free, "left_knee", {}}};
  Walker plain(plain_spec);
  plain.walk();
  const double unsupervised = median_time([&] { plain.walk(); }, repeats);
  std::printf(
      "a 4-step walk, left knee free at 0.5 s: supervised (1 kHz samples, observer) %.2f ms, plain %.2f ms: "
      "%.2fx\n",
      supervised * 1e3, unsupervised * 1e3, supervised / unsupervised);

  // One design of each kind (fresh caches each time).
  const ExperimentSpec& s = fw.walk.step;
  const gait::Gait g(s.gait, s.ssp);
  const Model& m = find_model(s.model);
  const double own = median_time([&] { design_lqr(m, "right_ssp", g, design_options(s, 0.0)); }, repeats * 4);
  // The time of designing with a fresh cache (a new walker's and controllers').
  auto fresh_design = [&](const std::function<void(ModeControllers&)>& design, int n) {
    return median_time(
        [&] {
          Walker w(fw.walk);
          ModeControllers c(w, failable_joints(w), fw.lock_bucket, fw.mjls);
          design(c);
        },
        n);
  };
  const double free_lqr = fresh_design(
      [](ModeControllers& c) {
        c.lqr(0, FaultMode{ModeKind::free, "left_knee", 0});
      },
      repeats * 4);
  const double locked_lqr = fresh_design(
      [](ModeControllers& c) {
        c.lqr(0, FaultMode{ModeKind::locked, "left_knee", 0.3});
      },
      repeats * 4);
  for (bool brakes : {false, true}) {
    int sweeps = 0;
    const double mjls = fresh_design(
        [&](ModeControllers& c) {
          c.mjls(0, FaultMode{}, brakes);
          sweeps = c.mjls_reports().front().iterations;
        },
        repeats);
    std::printf("MJLS gains of right_ssp (9 modes%s): %.2f ms, %d sweeps: %.1fx the walk's own LQR design\n",
                brakes ? ", with brakes" : "", mjls * 1e3, sweeps, mjls / own);
  }
  std::printf(
      "one design: the walk's own LQR %.3f ms; a free knee's reduced LQR %.3f ms (%.2fx); a locked knee's "
      "LQR at a new angle %.3f ms (%.2fx)\n",
      own * 1e3, free_lqr * 1e3, free_lqr / own, locked_lqr * 1e3, locked_lqr / own);
  return 0;
}
