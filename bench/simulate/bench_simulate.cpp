// bench_simulate: wall time of one 0.9 s right-SSP closed-loop simulation of the default model
// (leines2010) — the thesis' controller (LQR with Q = I, R = γI on the model linearized at t = 0 with
// the `thesis` operating torque, interpolated reference, x(0) = x*(0)) — at γ = 1e-7 and 1e-10, for
// every integrator, each beside its final-state error against a tight reference run (Dormand–Prince
// at rtol 1e-12, atol 1e-14), so that speed is compared at a stated accuracy. Then the same
// simulation as a user would write it in Python (bench/simulate/scipy_peer.py: NumPy dynamics ported
// from the README's conventions and the link table, scipy.integrate.solve_ivp), run with
// /usr/bin/python3 when it can import scipy, and the ratio. Prints figures; asserts nothing.
//
// Timing: simulate() end to end (setup, integration, failure checks, the recorded trajectory), the
// median of repeated runs (at least 5, and at least 0.5 s of runs where one run is fast), wall clock.
// The targets: ≤ 1 ms at γ = 1e-7, ≤ 10 ms at γ = 1e-10, ≥ 1000× faster than Python.
//
//   bench_simulate [--quick] [--no-python] [--data FILE]
//     --quick      fewer repetitions
//     --no-python  skip the SciPy peer
//     --data FILE  where the data for the peer is written (default: a file in the temp directory)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "runtime/gait/gait.h"
#include "runtime/gait/gait_samples.h"
#include "runtime/linearize/linearize.h"
#include "runtime/preset/thesis.h"
#include "runtime/riccati/lqr.h"
#include "runtime/simulate/simulate.h"

#ifndef BIPEDLQR_SCIPY_PYTHON
#define BIPEDLQR_SCIPY_PYTHON "/usr/bin/python3"
#endif
#ifndef BIPEDLQR_SCIPY_PEER
#define BIPEDLQR_SCIPY_PEER "scipy_peer.py"
#endif
#ifndef BIPEDLQR_BENCH_MODEL
#define BIPEDLQR_BENCH_MODEL "models/leines2010.toml"
#endif

namespace {

using namespace bipedlqr;
using nlohmann::json;

constexpr double kDuration = 0.9, kStep = 0.1;
constexpr double kAccuracy = 1e-6;  // the agreement bar on the final state (rad, rad/s)

const Model& model() { return find_model("leines2010"); }
const Variant& phase() { return find_variant(model(), "right_ssp"); }
gait::Gait right_gait() { return gait::Gait(thesis::right_ssp_conditions(), kDuration); }

struct Setup {
  double gamma = 0;
  ControllerDesign design;
  double fastest_pole = 0;  // max |λ(A − BK)|, 1/s
};

Setup make_setup(double gamma) {
  LinearizationOptions lo = thesis::linearization_options();
  const LinearModel lm = linearize_at(phase(), right_gait(), 0.0, lo);
  const CareResult c = lqr_identity_weights(lm.A, lm.B, gamma);
  Setup s;
  s.gamma = gamma;
  s.design = ControllerDesign{c.K, lm.state_names, lm.input_names, lm.u_star, "thesis"};
  s.fastest_pole = Eigen::MatrixXd(lm.A - lm.B * c.K).eigenvalues().cwiseAbs().maxCoeff();
  return s;
}

SimulationResult run(const Setup& s, const IntegratorOptions& io) {
  SimulationOptions o = thesis::simulation_options();
  o.integrator = io;
  return simulate(model(), "right_ssp", right_gait(), {{0.0, s.design}}, {}, o);
}

Eigen::VectorXd final_state(const SimulationResult& r) { return r.trajectory.state.bottomRows(1).transpose(); }

struct Timing {
  double median_s = 0, min_s = 0;  // wall clock
  double min_cpu_s = 0;            // this thread's CPU time
  int runs = 0;
  SimulationResult last;
};

double thread_cpu_s() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

Timing time_runs(const Setup& s, const IntegratorOptions& io, bool quick) {
  std::vector<double> t;
  Timing out;
  out.min_cpu_s = INFINITY;
  const double budget = quick ? 0.1 : 0.5;
  double total = 0;
  const int min_runs = quick ? 3 : 5, max_runs = quick ? 50 : 400;
  while (static_cast<int>(t.size()) < min_runs || (total < budget && static_cast<int>(t.size()) < max_runs)) {
    const auto a = std::chrono::steady_clock::now();
    const double c = thread_cpu_s();
    out.last = run(s, io);
    out.min_cpu_s = std::min(out.min_cpu_s, thread_cpu_s() - c);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
    t.push_back(dt);
    total += dt;
    if (dt > 1.0 && (quick || t.size() >= 3)) break;  // a slow configuration: a few runs are enough
  }
  std::sort(t.begin(), t.end());
  out.median_s = t[t.size() / 2];
  out.min_s = t.front();
  out.runs = static_cast<int>(t.size());
  return out;
}

IntegratorOptions options(IntegratorKind kind, double rtol, double atol, double step = 1e-4) {
  IntegratorOptions io;
  io.kind = kind, io.rtol = rtol, io.atol = atol, io.step = step;
  return io;
}

std::string describe(const IntegratorOptions& io) {
  char b[96];
  if (io.kind == IntegratorKind::rk4)
    std::snprintf(b, sizeof b, "rk4    step %.0e", io.step);
  else
    std::snprintf(b, sizeof b, "%-6s rtol %.0e atol %.0e", to_string(io.kind), io.rtol, io.atol);
  return b;
}

struct Row {
  std::string label, config;
  Timing timing;
  double error = 0;
};

void print_row(const Row& r, double target_s) {
  const SimulationResult& s = r.timing.last;
  std::printf("  %-22s %-27s %10.3f %10.3f %10.3f %8ld %9ld %10.2e  %s%s\n", r.label.c_str(), r.config.c_str(),
              r.timing.median_s * 1e3, r.timing.min_s * 1e3, r.timing.min_cpu_s * 1e3, s.steps, s.rhs_calls, r.error,
              s.completed ? "" : "FAILED ", r.timing.min_s <= target_s ? "meets target" : "");
}

// The data the Python peer needs: the model's link table path, the controllers, x(0), the reference
// samples, and kernel values at a few states to check its port of D(q) and b(q, q̇) against.
json peer_data(const std::vector<Setup>& setups, const std::vector<Eigen::VectorXd>& x_ref) {
  const Variant& v = phase();
  const int n = v.num_q;
  json j;
  j["model_toml"] = BIPEDLQR_BENCH_MODEL;
  j["duration"] = kDuration;
  j["step"] = kStep;
  j["coordinates"] = std::vector<std::string>(v.coordinate_names, v.coordinate_names + n);
  j["input_coordinates"] = std::vector<int>(v.input_coordinates, v.input_coordinates + v.num_u);
  const gait::GaitSamples g = gait::sample_gait(right_gait(), kStep);  // the gait's order is the phase's
  for (int i = 0; i < n; ++i)
    if (g.joint_names[i] != v.coordinate_names[i]) {
      std::fprintf(stderr, "bench_simulate: the gait's joints are not in the phase's order\n");
      std::exit(1);
    }
  j["sample_times"] = std::vector<double>(g.times.data(), g.times.data() + g.times.size());
  json pos = json::array(), vel = json::array();
  for (int k = 0; k < g.times.size(); ++k) {
    std::vector<double> p(n), w(n);
    for (int i = 0; i < n; ++i) p[i] = g.position(k, i), w[i] = g.backward_velocity(k, i);
    pos.push_back(p), vel.push_back(w);
  }
  j["sample_position"] = pos;
  j["sample_velocity"] = vel;
  std::vector<double> x0(2 * n, 0.0);
  for (int i = 0; i < n; ++i) x0[i] = g.position(0, i);
  j["x0"] = x0;
  json cases = json::array();
  for (size_t s = 0; s < setups.size(); ++s) {
    json c;
    c["gamma"] = setups[s].gamma;
    json K = json::array();
    for (int r = 0; r < setups[s].design.K.rows(); ++r) {
      std::vector<double> row(setups[s].design.K.cols());
      for (int k = 0; k < setups[s].design.K.cols(); ++k) row[k] = setups[s].design.K(r, k);
      K.push_back(row);
    }
    c["K"] = K;
    c["x_final_reference"] = std::vector<double>(x_ref[s].data(), x_ref[s].data() + x_ref[s].size());
    cases.push_back(c);
  }
  j["cases"] = cases;
  // Kernel values at random walking states, for the peer's self-check.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uq(-0.8, 0.8), uqd(-2.0, 2.0), uu(-50.0, 50.0);
  json checks = json::array();
  for (int c = 0; c < 5; ++c) {
    std::vector<double> q(n), qd(n), u(v.num_u), D(n * n), b(n), qdd(n);
    for (int i = 0; i < n; ++i) q[i] = uq(rng), qd[i] = uqd(rng);
    for (auto& x : u) x = uu(rng);
    v.mass_matrix(q.data(), nullptr, D.data());
    v.bias(q.data(), qd.data(), nullptr, b.data());
    v.forward_dynamics(q.data(), qd.data(), u.data(), nullptr, qdd.data());
    checks.push_back({{"q", q}, {"qd", qd}, {"u", u}, {"D", D}, {"b", b}, {"qdd", qdd}});
  }
  j["checks"] = checks;
  return j;
}

bool python_has_scipy() {
  const std::string cmd = std::string(BIPEDLQR_SCIPY_PYTHON) + " -c 'import numpy, scipy.integrate' >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false, python = true;
  std::string data_path =
      (std::filesystem::temp_directory_path() / ("bench_simulate_" + std::to_string(::getpid()) + ".json")).string();
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--quick")
      quick = true;
    else if (arg == "--no-python")
      python = false;
    else if (arg == "--data" && a + 1 < argc)
      data_path = argv[++a];
    else {
      std::fprintf(stderr, "usage: bench_simulate [--quick] [--no-python] [--data FILE]\n");
      return 2;
    }
  }
  std::printf(
      "bench_simulate: one %.1f s right SSP of leines2010, thesis controller (linearized at t = 0, thesis\n"
      "operating torque, interpolated reference, Δ = %.1f s), Q = I, R = γI. Error: max |x(t_f) − x_ref(t_f)|\n"
      "over q (rad) and q̇ (rad/s) against Dormand–Prince at rtol 1e-12, atol 1e-14. Times: simulate() end\n"
      "to end, median and min wall time over the runs and min CPU time of the thread (other load on the\n"
      "machine inflates the median; the min is the figure compared with the targets and with Python).\n\n",
      kDuration, kStep);

  const std::vector<double> gammas = {1e-7, 1e-10};
  const std::vector<double> targets = {1e-3, 10e-3};
  std::vector<Setup> setups;
  std::vector<Eigen::VectorXd> x_ref;
  std::vector<std::vector<Row>> rows(gammas.size());
  for (size_t g = 0; g < gammas.size(); ++g) {
    setups.push_back(make_setup(gammas[g]));
    const Setup& s = setups.back();
    const auto a = std::chrono::steady_clock::now();
    const SimulationResult ref = run(s, options(IntegratorKind::dopri5, 1e-12, 1e-14));
    const double ref_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
    x_ref.push_back(final_state(ref));
    std::printf("γ = %.0e: max |λ(A − BK)| = %.3g 1/s; reference: %ld steps, %.2f s, %s\n", s.gamma, s.fastest_pole,
                ref.steps, ref_s, ref.completed ? "completed" : "FAILED");
    auto add = [&](const std::string& label, const IntegratorOptions& io) {
      Row r;
      r.label = label, r.config = describe(io);
      r.timing = time_runs(s, io, quick);
      r.error = r.timing.last.completed ? (final_state(r.timing.last) - x_ref.back()).cwiseAbs().maxCoeff() : NAN;
      rows[g].push_back(r);
    };
    const IntegratorOptions defaults;
    add("bdf (the default)", options(IntegratorKind::bdf, defaults.rtol, defaults.atol));
    add("bdf", options(IntegratorKind::bdf, 1e-7, 1e-9));
    add("bdf", options(IntegratorKind::bdf, 1e-6, 1e-8));
    add("rodas, default tol", options(IntegratorKind::rodas, defaults.rtol, defaults.atol));
    add("rodas", options(IntegratorKind::rodas, 1e-7, 1e-9));
    add("rodas (recommended)", options(IntegratorKind::rodas, 1e-6, 1e-8));
    add("rodas", options(IntegratorKind::rodas, 1e-6, 1e-7));
    add("rodas", options(IntegratorKind::rodas, 1e-6, 1e-6));
    add("rodas", options(IntegratorKind::rodas, 1e-5, 1e-6));
    add("rodas", options(IntegratorKind::rodas, 1e-4, 1e-5));
    add("dopri5, default tol", options(IntegratorKind::dopri5, defaults.rtol, defaults.atol));
    // RK4: the largest step (of a 1-2-5 ladder) that is stable and within kAccuracy of the reference.
    for (double h : {1e-4, 5e-5, 2e-5, 1e-5, 5e-6, 2e-6, 1e-6, 5e-7}) {
      const SimulationResult probe = run(s, options(IntegratorKind::rk4, 0, 0, h));
      if (probe.completed && (final_state(probe) - x_ref.back()).cwiseAbs().maxCoeff() <= kAccuracy) {
        add("rk4, largest accurate", options(IntegratorKind::rk4, 0, 0, h));
        break;
      }
    }
    std::printf("  %-22s %-27s %10s %10s %10s %8s %9s %10s\n", "integrator", "settings", "median ms", "min ms",
                "cpu ms", "steps", "rhs", "error");
    for (const Row& r : rows[g]) print_row(r, targets[g]);
    std::printf("  target: ≤ %.0f ms (\"meets target\": min wall time)\n\n", targets[g] * 1e3);
  }

  // The SciPy peer.
  if (!python) return 0;
  if (!python_has_scipy()) {
    std::printf("SciPy peer: skipped (`%s -c 'import numpy, scipy.integrate'` failed; apt-get install python3-scipy)\n",
                BIPEDLQR_SCIPY_PYTHON);
    return 0;
  }
  {
    std::ofstream out(data_path);
    out << peer_data(setups, x_ref).dump() << "\n";
  }
  const std::string result_path = data_path + ".result.json";
  const std::string cmd = std::string(BIPEDLQR_SCIPY_PYTHON) + " '" + BIPEDLQR_SCIPY_PEER + "' --data '" + data_path +
                          "' --out '" + result_path + "'" + (quick ? " --quick" : "");
  std::printf("SciPy peer: %s\n", cmd.c_str());
  std::fflush(stdout);
  const int rc = std::system(cmd.c_str());
  json peer;
  if (rc == 0) {
    std::ifstream in(result_path);
    in >> peer;
  }
  std::remove(result_path.c_str());
  if (data_path.find("bench_simulate_") != std::string::npos) std::remove(data_path.c_str());
  if (rc != 0 || !peer.contains("cases")) {
    std::printf("SciPy peer: FAILED (exit status %d)\n", rc);
    return 1;
  }
  std::printf("\nRatios (Python's min wall time / C++ min wall time):\n");
  for (size_t g = 0; g < gammas.size(); ++g) {
    const json& pc = peer["cases"][g];
    std::printf("  γ = %.0e\n", gammas[g]);
    for (const json& m : pc["methods"]) {
      const std::vector<double> xv = m["x_final"].get<std::vector<double>>();
      const Eigen::VectorXd xf = Eigen::Map<const Eigen::VectorXd>(xv.data(), static_cast<Eigen::Index>(xv.size()));
      const double err = (xf - x_ref[g]).cwiseAbs().maxCoeff();
      const double py = m["wall_s"].get<double>();
      std::printf("    Python solve_ivp %-5s rtol %.0e atol %.0e: %8.3f s (min of %d), %6ld rhs, error %.2e%s\n",
                  m["method"].get<std::string>().c_str(), m["rtol"].get<double>(), m["atol"].get<double>(), py,
                  m["runs"].get<int>(), m["nfev"].get<long>(), err, m["success"].get<bool>() ? "" : " (FAILED)");
      auto ratio = [&](const char* what, const Row* r) {
        if (!r) {
          std::printf("      ÷ %-44s none\n", what);
          return;
        }
        std::printf("      ÷ %-44s %-22s %-27s %8.3f ms, error %.2e: %6.0f×\n", what, r->label.c_str(),
                    r->config.c_str(), r->timing.min_s * 1e3, r->error, py / r->timing.min_s);
      };
      // The fastest C++ configuration at the same or better final-state accuracy.
      const Row* same = nullptr;
      const Row* recommended = nullptr;
      for (const Row& r : rows[g]) {
        if (r.label == "rodas (recommended)") recommended = &r;
        if (r.timing.last.completed && r.error <= err && (!same || r.timing.min_s < same->timing.min_s)) same = &r;
      }
      ratio("C++ default (bdf):", &rows[g].front());
      ratio("C++ recommended default:", recommended);
      ratio("C++ fastest at equal or better accuracy:", same);
    }
  }
  std::printf("  target: ≥ 1000×\n");
  return 0;
}
