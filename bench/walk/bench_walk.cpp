// bench_walk: how long walking takes on the default model (leines2010) with the thesis' gait and
// its γ = 1e-7 controller (physical operating torque), touchdown by event, the impact map:
//   - a 20-step walk end to end (Walker::walk: two designs, 20 steps, the ground checks), beside
//     its peer in the same run: 20 independent single-SSP runs of simulate() to t_f, no events;
//   - its pieces: the two designs, the steps' simulation, the per-sample ground checks;
//   - the impact map alone (impact_map on a pre-impact state), beside one generated
//     forward-dynamics call;
//   - the Poincaré analysis (Newton with finite differences, then the multipliers).
// Median wall time of repeated runs; prints figures and ratios, asserts nothing.
//
//   bench_walk [--quick]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <vector>

#include "bench/bench_timing.h"
#include "runtime/preset/thesis.h"
#include "runtime/walk/impact.h"
#include "runtime/walk/poincare.h"
#include "runtime/walk/walk.h"

namespace {

using namespace bipedlqr;

using bench::median_time;

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const int repeats = quick ? 3 : 11;
  WalkSpec spec;
  spec.step = thesis::experiment();
  spec.step.torque = OperatingTorque::inverse_dynamics;
  spec.steps = 20;
  spec.dsp = DoubleSupportMode::impact;

  WalkResult last;
  const double walk_s = median_time([&] { last = Walker(spec).walk(); }, repeats);
  std::printf("20-step walk (impact, event touchdown, gamma = 1e-7): %s after %d steps, %d designs\n",
              last.completed ? "completed" : "failed", last.steps_completed, last.designs);
  std::printf("  end to end                         %9.3f ms (median of %d; target ≤ 50 ms)\n", walk_s * 1e3, repeats);

  // The pieces: the designs once, then the steps with the designs cached.
  Walker warm(spec);
  const double design_s = median_time(
      [&] {
        Walker w(spec);
        (void)w.run_step(0, std::nullopt);
        (void)w.run_step(1, std::nullopt);
      },
      repeats);
  (void)warm.run_step(0, std::nullopt), (void)warm.run_step(1, std::nullopt);
  const double steps_s = median_time(
      [&] {
        std::optional<Eigen::VectorXd> x0;
        for (int k = 0; k < spec.steps; ++k) {
          WalkStep st = warm.run_step(k, x0);
          if (!st.touched_down) break;
          const auto& tr = st.run.trajectory;
          x0 = warm.transition(k, tr.state.row(tr.num_samples() - 1).transpose());
        }
      },
      repeats);
  double sim_s = 0;
  for (const WalkStep& s : last.steps) sim_s += s.run.wall_time_s;
  std::printf("  two designs + two steps (cold)     %9.3f ms\n", design_s * 1e3);
  std::printf(
      "  20 steps, designs cached           %9.3f ms (of which simulate() %.3f ms in the last walk;\n"
      "                                                  the rest: ground checks, transitions, scoring)\n",
      steps_s * 1e3, sim_s * 1e3);

  // Peer: 20 independent SSPs to t_f, no events, no checks.
  const ExperimentSpec one = spec.step;
  const double peer_s = median_time(
      [&] {
        for (int k = 0; k < spec.steps; ++k) (void)run_experiment(one);
      },
      quick ? 1 : 3);
  std::printf("  peer: 20 × run_experiment (design + one SSP each) %9.3f ms; walk / peer = %.2f\n", peer_s * 1e3,
              walk_s / peer_s);

  // The impact map alone.
  const Variant& v = find_variant(find_model(spec.step.model), "right_ssp");
  const auto& tr = last.steps.front().run.trajectory;
  const Eigen::VectorXd x = tr.state.row(tr.num_samples() - 1).transpose();
  const Eigen::VectorXd q = x.head(v.num_q), qd = x.tail(v.num_q);
  const int calls = quick ? 20000 : 200000;
  double sink = 0;
  const double impact_s = median_time(
      [&] {
        for (int i = 0; i < calls; ++i) sink += impact_map(v, q, qd).kinetic_energy_after;
      },
      3);
  std::vector<double> u(static_cast<std::size_t>(v.num_u), 1.0), qdd(static_cast<std::size_t>(v.num_q));
  const double fd_s = median_time(
      [&] {
        for (int i = 0; i < calls; ++i)
          v.forward_dynamics(x.data(), x.data() + v.num_q, u.data(), nullptr, qdd.data()), sink += qdd[0];
      },
      3);
  std::printf(
      "impact map                           %9.3f µs per call (target ≤ 1 µs); forward dynamics %.3f µs;"
      " ratio %.1f\n",
      impact_s / calls * 1e6, fd_s / calls * 1e6, impact_s / fd_s);

  const double poincare_s = median_time(
      [&] {
        const PoincareResult p = analyze_poincare(spec, x);
        sink += p.spectral_radius;
        std::printf("  Poincaré: %s, %d iterations, %d map evaluations, spectral radius %.4f\n",
                    p.fixed_point_found ? "fixed point" : "no fixed point", p.iterations, p.map_evaluations,
                    p.spectral_radius);
      },
      quick ? 1 : 3);
  std::printf("Poincaré analysis                    %9.3f s (target ≤ 2 s)\n", poincare_s);
  return sink == 12345.678 ? 1 : 0;
}
