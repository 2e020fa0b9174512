// bench_python_peer: the C++ side of bench/python/bench_python.py, which runs it and measures the
// same work through the Python module in the same run. Prints one JSON document on stdout:
//   forward_dynamics  the default model's right_ssp variant, called through the registry's function
//                     pointer (what Variant.forward_dynamics calls) on the fixed q, qd, u printed
//                     beside it: ns per call, median over repetitions of many calls;
//   simulate          make_spec(ExperimentArgs{}) + run_experiment (what `bipedlqr simulate` and
//                     bipedlqr.simulate() run by default): µs per run, median over runs;
//   care              solve_care (default options, as bipedlqr.care) on the biped linearized as
//                     `bipedlqr linearize` does by default, Q = I, R = γI: µs per solve and nres.
// Times are this thread's CPU time (the machine is shared; the script times its side the same way):
// the median over repetitions after a warm-up run. Prints figures; asserts nothing.
//
//   bench_python_peer [--quick]
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "cli/design_args.h"
#include "cli/experiment.h"
#include "runtime/experiment/experiment.h"
#include "runtime/model/model_registry.h"
#include "runtime/riccati/care.h"

extern "C" void openblas_set_num_threads(int) __attribute__((weak));

namespace {

using namespace bipedlqr;
using nlohmann::json;

double thread_cpu_s() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The median over `repeats` runs of f's thread CPU time, s, after one untimed run (a process's
// first simulate costs about four later ones).
double median_time(const std::function<void()>& f, int repeats) {
  f();
  std::vector<double> t;
  for (int i = 0; i < repeats; ++i) {
    const double a = thread_cpu_s();
    f();
    t.push_back(thread_cpu_s() - a);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// Keeps the compiler from dropping or merging calls whose result is not otherwise read.
inline void clobber(const void* p) { asm volatile("" : : "r"(p) : "memory"); }

json time_forward_dynamics(bool quick) {
  const Variant& v = find_variant(find_model("leines2010"), "right_ssp");
  // A fixed state within walking ranges (the Python side reads these values back).
  std::vector<double> q(v.num_q), qd(v.num_q), u(v.num_u), qdd(v.num_q);
  for (int i = 0; i < v.num_q; ++i) {
    q[i] = (i % 2 ? -0.1 : 0.1) * (i + 1);
    qd[i] = (i % 2 ? 0.3 : -0.3) * (i + 1);
  }
  for (int i = 0; i < v.num_u; ++i) u[i] = (i % 2 ? -4.0 : 4.0) * (i + 1);
  const int calls = quick ? 20000 : 200000, repeats = quick ? 5 : 15;
  const double s = median_time(
      [&] {
        for (int k = 0; k < calls; ++k) {
          v.forward_dynamics(q.data(), qd.data(), u.data(), nullptr, qdd.data());
          clobber(qdd.data());
        }
      },
      repeats);
  return {{"variant", v.name}, {"q", q},         {"qd", qd},           {"u", u},
          {"qdd", qdd},        {"calls", calls}, {"repeats", repeats}, {"ns", s / calls * 1e9}};
}

json time_simulate(bool quick) {
  const cli::ExperimentArgs args;
  ExperimentResult r;
  const int repeats = quick ? 5 : 15;
  const double s = median_time([&] { r = run_experiment(cli::make_spec(args)); }, repeats);
  return {{"gamma", r.spec.gamma},
          {"completed", r.sim.completed},
          {"samples", r.sim.trajectory.num_samples()},
          {"repeats", repeats},
          {"us", s * 1e6}};
}

json time_care(bool quick) {
  const cli::DesignArgs args;
  const cli::DesignInputs d = cli::resolve_design(args);
  const gait::Gait g(d.gait, d.ssp);
  const LinearModel lm = cli::linearize_design(args, d, g);
  const Eigen::Index n = lm.A.rows(), m = lm.B.cols();
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n);
  json out = json::array();
  for (double gamma : {1.0, 1e-7, 1e-10}) {
    const Eigen::MatrixXd R = gamma * Eigen::MatrixXd::Identity(m, m);
    CareResult c;
    const int calls = quick ? 20 : 100, repeats = quick ? 5 : 15;
    const double s = median_time(
        [&] {
          for (int k = 0; k < calls; ++k) c = solve_care(lm.A, lm.B, Q, R);
        },
        repeats);
    out.push_back({{"gamma", gamma},
                   {"us", s / calls * 1e6},
                   {"nres", c.nres},
                   {"method", to_string(c.method)},
                   {"refinement_steps", c.refinement_steps},
                   {"a_norm", lm.A.norm()},
                   {"b_norm", lm.B.norm()}});
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      quick = true;
    } else {
      std::fprintf(stderr, "usage: bench_python_peer [--quick]\n");
      return 2;
    }
  }
  if (openblas_set_num_threads != nullptr) openblas_set_num_threads(1);
  json out;
#ifndef NDEBUG
  out["warning"] = "built without NDEBUG (not a Release build): times are not meaningful";
#endif
  out["forward_dynamics"] = time_forward_dynamics(quick);
  out["simulate"] = time_simulate(quick);
  out["care"] = time_care(quick);
  std::printf("%s\n", out.dump(2).c_str());
  return 0;
}
