// bench_ground: what the compliant ground (runtime/simulate/ground_model.h, default parameters)
// costs on the default model (leines2010) with the thesis' gait and its γ = 1e-7 controller
// (physical operating torque): one 0.9 s right SSP of the full plant (its swing foot dragged along
// the ground) and of the free left knee (its shank resting on it), rigid and compliant, with every
// integrator at its default tolerances (rk4 at 2e-5 s: its default 1e-4 s is unstable for this
// controller on any ground); then a 10-step walk (event touchdown, the impact map) both ways. Per
// run: the median wall time, the accepted steps, the right-hand sides, the deepest point below the
// ground. Prints figures and ratios; asserts nothing.
//
//   bench_ground [--quick]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <vector>

#include "bench/bench_timing.h"
#include "runtime/preset/thesis.h"
#include "runtime/walk/ground_contact.h"
#include "runtime/walk/walk.h"

namespace {

using namespace bipedlqr;

using bench::median_time;

double deepest(const Variant& v, const metrics::Trajectory& tr) {
  double d = 0;
  for (int k = 0; k < tr.num_samples(); ++k) {
    const Eigen::VectorXd x = tr.state.row(k).transpose();
    d = std::max(d, ground_penetration(v, x.data()).depth);
  }
  return d;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const int repeats = quick ? 3 : 9;
  const Variant& v = find_variant(find_model(thesis::kModel), "right_ssp");
  const CompliantGround ground;
  std::printf(
      "bench_ground: the compliant ground (k = %.3g N/m, c = %.3g N·s/m, μ = %.2g, v_s = %.2g m/s) on one 0.9 s\n"
      "right SSP of leines2010, γ = 1e-7, physical operating torque; simulate() only (the designs are done\n"
      "once), median of %d runs.\n\n",
      ground.stiffness, ground.damping, ground.friction, ground.slip_velocity, repeats);
  std::printf("%-11s %-7s %-10s %10s %8s %9s %11s %10s\n", "plant", "integr.", "ground", "wall (ms)", "steps", "rhs",
              "below (mm)", "× rigid");
  for (bool free_knee : {false, true}) {
    for (IntegratorKind kind :
         {IntegratorKind::rodas, IntegratorKind::bdf, IntegratorKind::dopri5, IntegratorKind::rk4}) {
      double rigid_s = 0;
      for (bool compliant : {false, true}) {
        ExperimentSpec s = thesis::experiment();
        s.torque = OperatingTorque::inverse_dynamics;
        if (free_knee) s.faults.push_back({0.0, FaultKind::free, "left_knee", {}});
        s.integrator.kind = kind;
        if (kind == IntegratorKind::rk4) s.integrator.step = 2e-5;
        if (compliant) s.ground = ground;
        const ExperimentResult first = run_experiment(s);
        const gait::Gait g(s.gait, s.ssp);
        std::vector<ScheduledController> schedule{{0.0, first.designs.front().controller}};
        SimulationOptions so = thesis::simulation_options();
        so.integrator = s.integrator;
        so.ground = s.ground;
        SimulationResult r;
        const double t = median_time([&] { r = simulate(find_model(s.model), s.phase, g, schedule, s.faults, so); },
                                     kind == IntegratorKind::rk4 || kind == IntegratorKind::dopri5 ? 3 : repeats);
        if (!compliant) rigid_s = t;
        std::printf("%-11s %-7s %-10s %10.3f %8ld %9ld %11.3f %10s%s\n", free_knee ? "free knee" : "full",
                    to_string(kind), compliant ? "compliant" : "rigid", t * 1e3, r.steps, r.rhs_calls,
                    deepest(v, r.trajectory) * 1e3, compliant ? std::to_string(t / rigid_s).substr(0, 5).c_str() : "",
                    r.completed ? "" : "  (failed)");
      }
    }
  }

  std::printf("\n10-step walk (event touchdown, impact map, designs included):\n");
  double rigid_s = 0;
  for (bool compliant : {false, true}) {
    WalkSpec w;
    w.step = thesis::experiment();
    w.step.torque = OperatingTorque::inverse_dynamics;
    w.steps = 10;
    if (compliant) w.step.ground = ground;
    WalkResult res;
    const double t = median_time([&] { res = Walker(w).walk(); }, quick ? 1 : 3);
    if (!compliant) rigid_s = t;
    long steps = 0;
    double below = 0, length = 0;
    for (const WalkStep& st : res.steps) {
      steps += st.run.steps;
      length += st.step_length;
      if (st.deepest_penetration) below = std::max(below, st.deepest_penetration->depth);
    }
    std::printf("  %-9s %9.3f ms, %s after %d steps, %ld integrator steps, mean step %.3f m, deepest %.2f mm below%s\n",
                compliant ? "compliant" : "rigid", t * 1e3, res.completed ? "completed" : "failed", res.steps_completed,
                steps, res.steps.empty() ? 0.0 : length / static_cast<double>(res.steps.size()), below * 1e3,
                compliant ? (" (× " + std::to_string(t / rigid_s).substr(0, 5) + ")").c_str() : "");
  }
  return 0;
}
