// Evaluations per second of the tuner's objective (design + 0.9 s closed-loop simulation + PI) on
// one thread and on every core, the wall time of 1000 evaluations, and what a tuning run finds
// against the thesis' γ = 1e-7 (Q = I, R = γI), unconstrained and under a 300 N·m torque limit.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "runtime/preset/thesis.h"
#include "runtime/tune/tuner.h"

using namespace bipedlqr;
using namespace bipedlqr::tune;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A fixed-budget run (tolerances off) so that every start spends exactly `evals` evaluations.
double run_evals(const std::vector<Scenario>& scenarios, const WeightSpace& space, int evals, int starts, int threads,
                 long* done) {
  TuneOptions o;
  o.algorithm = "GN_CRS2_LM";  // keeps evaluating until the budget: no convergence stop
  o.max_evals = evals;
  o.ftol_rel = o.xtol_rel = 0;
  o.starts = starts;
  o.threads = threads;
  const auto t0 = std::chrono::steady_clock::now();
  const TuneResult r = tune_weights(scenarios, space, ObjectiveOptions{}, o);
  *done = static_cast<long>(r.history.size());
  return seconds_since(t0);
}

void side_by_side(const char* title, const TuneResult& r) {
  std::printf("\n%s: %s, %ld evaluations, %.2f s, %s\n", title, r.algorithm.c_str(), r.evaluations, r.wall_time_s,
              r.result.c_str());
  std::printf("  %-22s %14s %14s\n", "", "thesis γ=1e-7", "tuned");
  std::printf("  %-22s %14.4g %14.4g\n", "gamma", r.weights_start.gamma, r.weights_best.gamma);
  std::printf("  %-22s %14.6g %14.6g\n", "objective", r.objective_start, r.objective_best);
  const ScenarioOutcome &a = r.start.scenarios[0], &b = r.best.scenarios[0];
  std::printf("  %-22s %14s %14s\n", "status", a.status.c_str(), b.status.c_str());
  std::printf("  %-22s %14.6g %14.6g\n", "PI position (deg²)", a.pi_position, b.pi_position);
  std::printf("  %-22s %14.6g %14.6g\n", "PI velocity ((deg/s)²)", a.pi_velocity, b.pi_velocity);
  for (const auto& [joint, u] : a.peak_torque)
    std::printf("  %-22s %14.5g %14.5g\n", ("peak |u| " + joint).c_str(), u, b.peak_torque.at(joint));
  std::printf("  best log10 weights:");
  for (std::size_t i = 0; i < r.parameter_names.size(); ++i)
    std::printf(" %s=%.3f", r.parameter_names[i].c_str(), r.x_best[i]);
  std::printf("\n");
}

// `evals` evaluations of the thesis' weights on each of `threads` threads; returns the wall time.
double repeat_evaluate(const std::vector<Scenario>& scenarios, const Weights& w, int evals, int threads) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&] {
      for (int i = 0; i < evals; ++i) evaluate(scenarios, w, ObjectiveOptions{});
    });
  for (std::thread& th : pool) th.join();
  return seconds_since(t0);
}

}  // namespace

int main(int argc, char** argv) {
  int evals = 1000, tune_evals = 500;
  for (int i = 1; i + 1 < argc; ++i) {
    if (!std::strcmp(argv[i], "--evals"))
      evals = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--tune-evals"))
      tune_evals = std::atoi(argv[++i]);
  }
  Scenario s;
  s.label = "right_ssp 0.9 s";
  s.spec = thesis::experiment();  // ExperimentSpec has no defaults of its own: the thesis' right SSP
  const std::vector<Scenario> scenarios{s};
  const Variant& v = find_variant(find_model("leines2010"), "right_ssp");
  const std::vector<std::string> joints(v.coordinate_names, v.coordinate_names + v.num_q);
  WeightSpaceOptions from_thesis;  // γ (from the thesis' 1e-7) and a position and velocity weight per joint
  from_thesis.gamma_start = std::log10(thesis::kGamma);
  const WeightSpace space(joints, joints, from_thesis);
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

  std::printf("objective evaluations (design + 0.9 s closed-loop simulation + PI), %d cores\n", cores);
  {
    const Weights thesis = space.weights_at(space.start());
    const double t1 = repeat_evaluate(scenarios, thesis, evals, 1),
                 tc = repeat_evaluate(scenarios, thesis, evals, cores);
    std::printf("at the thesis' weights (γ = 1e-7, Q = I):\n");
    std::printf("  1 thread : %d evaluations in %.3f s = %.0f evals/s\n", evals, t1, evals / t1);
    std::printf("  %d threads: %d evaluations in %.3f s = %.0f evals/s (%.2fx one thread)\n", cores, cores * evals, tc,
                cores * evals / tc, (cores * evals / tc) / (evals / t1));
    std::printf("  1000 evaluations: %.2f s on one thread, %.2f s on %d (target ≤ 5 s)\n", 1000 * t1 / evals,
                1000 * tc / (cores * evals), cores);
  }
  {
    long n1 = 0, nc = 0;
    const double t1 = run_evals(scenarios, space, evals, 1, 1, &n1);
    const double tc = run_evals(scenarios, space, evals, cores, cores, &nc);
    std::printf("GN_CRS2_LM over the whole box (γ 1e-12…1, Q 1e-3…1e3; falls and stiff runs included):\n");
    std::printf("  1 thread : %ld evaluations in %.3f s = %.0f evals/s\n", n1, t1, n1 / t1);
    std::printf("  %d threads: %ld evaluations in %.3f s = %.0f evals/s (%.2fx one thread)\n", cores, nc, tc, nc / tc,
                (nc / tc) / (n1 / t1));
    std::printf("  1000 evaluations: %.2f s on one thread, %.2f s on %d (target ≤ 5 s)\n", 1000 * t1 / n1,
                1000 * tc / nc, cores);
  }

  TuneOptions o;
  o.max_evals = tune_evals;
  side_by_side("unconstrained, LN_BOBYQA over γ and diag Q", tune_weights(scenarios, space, ObjectiveOptions{}, o));
  ObjectiveOptions limited;
  for (const std::string& j : joints) limited.torque_limits[j] = 300;
  o.algorithm = "LN_COBYLA";
  side_by_side("peak |u| ≤ 300 N·m, LN_COBYLA over γ and diag Q", tune_weights(scenarios, space, limited, o));
  return 0;
}
