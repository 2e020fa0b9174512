// bench_kernels: bipedgen's right-SSP kernels of the default model (leines2010) against the peer a
// user would otherwise write — SymPy's LagrangesMethod + codegen with cse, compiled at -O2, plus a
// hand-written 5×5 Cholesky solve (and, for a like-for-like comparison, with the same kind of solve as
// ours: a straight-line dense LDLᵀ that sympy_peer.py emits, in the same function) — timed in the same
// binary; the same kernels generated with --libm-trig (what the inline sin_cos buys, and how far it
// moves the results); and bipedgen's own wall time and operation counts. Prints figures beside the
// issue's targets; asserts nothing.
//
// Timing: Google Benchmark, one call per iteration, the state cycling through kStates precomputed
// random states (so nothing can be hoisted out of the loop), outputs consumed by DoNotOptimize +
// ClobberMemory; kRepetitions repetitions of every benchmark, randomly interleaved; the summary
// quotes the median CPU time per call.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "leines2010/right_ssp.h"
#include "leines2010/right_ssp_free_left_knee.h"
#include "leines2010/right_ssp_locked_left_knee.h"
#include "leines2010_libm_trig/right_ssp.h"

#ifdef BIPEDLQR_BENCH_HAVE_SYMPY_PEER
#include "sympy_peer.h"
#endif

namespace {

namespace k = bipedlqr::generated::leines2010::right_ssp;
// The same kernels generated with --libm-trig: sin_cos calls std::sin / std::cos (what the inline
// sin_cos buys, measured in the same run).
namespace kl = bipedlqr::generated::leines2010_libm_trig::right_ssp;
constexpr int n = k::num_q;
static_assert(n == 5, "the SymPy peer is written for the 5-link model");

constexpr int kStates = 1024;  // power of two
constexpr int kRepetitions = 20;
constexpr double kMinTime = 0.05;  // s per repetition

struct States {
  std::vector<std::array<double, n>> q, qd, u;
  std::vector<std::array<float, n>> qf, qdf, uf;
};

// Joint angles within ±0.8 rad, rates within ±2 rad/s, torques within ±50 N·m: walking ranges.
States make_states(unsigned seed, int count, double qmax, double qdmax, double umax) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uq(-qmax, qmax), uqd(-qdmax, qdmax), uu(-umax, umax);
  States s;
  s.q.resize(count), s.qd.resize(count), s.u.resize(count);
  s.qf.resize(count), s.qdf.resize(count), s.uf.resize(count);
  for (int i = 0; i < count; ++i)
    for (int j = 0; j < n; ++j) {
      s.q[i][j] = uq(rng), s.qd[i][j] = uqd(rng), s.u[i][j] = uu(rng);
      s.qf[i][j] = float(s.q[i][j]), s.qdf[i][j] = float(s.qd[i][j]), s.uf[i][j] = float(s.u[i][j]);
    }
  return s;
}

const States& bench_states() {
  static const States s = make_states(20100401u, kStates, 0.8, 2.0, 50.0);
  return s;
}

// ---- our kernels ----------------------------------------------------------------------------

void bm_forward_dynamics_double(benchmark::State& st) {
  const States& s = bench_states();
  double qdd[n];
  unsigned i = 0;
  for (auto _ : st) {
    k::forward_dynamics(s.q[i].data(), s.qd[i].data(), s.u[i].data(), qdd);
    benchmark::DoNotOptimize(qdd);
    benchmark::ClobberMemory();
    i = (i + 1) & (kStates - 1);
  }
}

void bm_forward_dynamics_libm_trig(benchmark::State& st) {
  const States& s = bench_states();
  double qdd[n];
  unsigned i = 0;
  for (auto _ : st) {
    kl::forward_dynamics(s.q[i].data(), s.qd[i].data(), s.u[i].data(), qdd);
    benchmark::DoNotOptimize(qdd);
    benchmark::ClobberMemory();
    i = (i + 1) & (kStates - 1);
  }
}

void bm_mass_matrix_libm_trig(benchmark::State& st) {
  const States& s = bench_states();
  double D[n * n];
  unsigned i = 0;
  for (auto _ : st) {
    kl::mass_matrix(s.q[i].data(), D);
    benchmark::DoNotOptimize(D);
    benchmark::ClobberMemory();
    i = (i + 1) & (kStates - 1);
  }
}

void bm_forward_dynamics_float(benchmark::State& st) {
  const States& s = bench_states();
  float qdd[n];
  unsigned i = 0;
  for (auto _ : st) {
    k::forward_dynamics(s.qf[i].data(), s.qdf[i].data(), s.uf[i].data(), qdd);
    benchmark::DoNotOptimize(qdd);
    benchmark::ClobberMemory();
    i = (i + 1) & (kStates - 1);
  }
}

// A free and a locked variant (issue: passive-joint variants): the free-knee plant takes 4 motor
// torques; the locked-knee model has 4 coordinates and the lock angle as its run-time parameter.
void bm_forward_dynamics_free_left_knee(benchmark::State& st) {
  namespace fv = bipedlqr::generated::leines2010::right_ssp_free_left_knee;
  const States& s = bench_states();
  double qdd[fv::num_q];
  unsigned i = 0;
  for (auto _ : st) {
    fv::forward_dynamics(s.q[i].data(), s.qd[i].data(), s.u[i].data(), qdd);
    benchmark::DoNotOptimize(qdd);
    benchmark::ClobberMemory();
    i = (i + 1) & (kStates - 1);
  }
}

void bm_forward_dynamics_locked_left_knee(benchmark::State& st) {
  namespace lv = bipedlqr::generated::leines2010::right_ssp_locked_left_knee;
  const States& s = bench_states();
  double qdd[lv::num_q];
  const double lock = -0.6632;
  unsigned i = 0;
  for (auto _ : st) {
    lv::forward_dynamics(s.q[i].data(), s.qd[i].data(), s.u[i].data(), &lock, qdd);
    benchmark::DoNotOptimize(qdd);
    benchmark::ClobberMemory();
    i = (i + 1) & (kStates - 1);
  }
}

void bm_dynamics_jacobian_double(benchmark::State& st) {
  const States& s = bench_states();
  double A[2 * n * 2 * n], B[2 * n * k::num_u];
  unsigned i = 0;
  for (auto _ : st) {
    k::dynamics_jacobian(s.q[i].data(), s.qd[i].data(), s.u[i].data(), A, B);
    benchmark::DoNotOptimize(A);
    benchmark::DoNotOptimize(B);
    benchmark::ClobberMemory();
    i = (i + 1) & (kStates - 1);
  }
}

void bm_mass_matrix_double(benchmark::State& st) {
  const States& s = bench_states();
  double D[n * n];
  unsigned i = 0;
  for (auto _ : st) {
    k::mass_matrix(s.q[i].data(), D);
    benchmark::DoNotOptimize(D);
    benchmark::ClobberMemory();
    i = (i + 1) & (kStates - 1);
  }
}

void bm_bias_double(benchmark::State& st) {
  const States& s = bench_states();
  double b[n];
  unsigned i = 0;
  for (auto _ : st) {
    k::bias(s.q[i].data(), s.qd[i].data(), b);
    benchmark::DoNotOptimize(b);
    benchmark::ClobberMemory();
    i = (i + 1) & (kStates - 1);
  }
}

// The same work as the peer's "M + forcing": two calls, D and b.
void bm_mass_matrix_plus_bias_double(benchmark::State& st) {
  const States& s = bench_states();
  double D[n * n], b[n];
  unsigned i = 0;
  for (auto _ : st) {
    k::mass_matrix(s.q[i].data(), D);
    k::bias(s.q[i].data(), s.qd[i].data(), b);
    benchmark::DoNotOptimize(D);
    benchmark::DoNotOptimize(b);
    benchmark::ClobberMemory();
    i = (i + 1) & (kStates - 1);
  }
}

// ---- the SymPy peer -------------------------------------------------------------------------

#ifdef BIPEDLQR_BENCH_HAVE_SYMPY_PEER
inline void peer_mass_forcing(const double* q, const double* qd, const double* u, double* M, double* F) {
  sympy_peer_mass_forcing(q[0], q[1], q[2], q[3], q[4], qd[0], qd[1], qd[2], qd[3], qd[4], u[0], u[1], u[2], u[3], u[4],
                          M, F);
}

// The peer with the same kind of solve as bipedgen's forward_dynamics (sympy_peer.py emits it): one
// function, SymPy's cse'd M and F in locals, then a straight-line dense 5×5 LDLᵀ (natural order, since
// M in relative coordinates has no zeros), at the peer's -O2.
inline void peer_forward_dynamics(const double* q, const double* qd, const double* u, double* qdd) {
  sympy_peer_forward_dynamics(q[0], q[1], q[2], q[3], q[4], qd[0], qd[1], qd[2], qd[3], qd[4], u[0], u[1], u[2], u[3],
                              u[4], qdd);
}

void bm_sympy_mass_forcing(benchmark::State& st) {
  const States& s = bench_states();
  double M[n * n], F[n];
  unsigned i = 0;
  for (auto _ : st) {
    peer_mass_forcing(s.q[i].data(), s.qd[i].data(), s.u[i].data(), M, F);
    benchmark::DoNotOptimize(M);
    benchmark::DoNotOptimize(F);
    benchmark::ClobberMemory();
    i = (i + 1) & (kStates - 1);
  }
}

void bm_sympy_mass_forcing_solve(benchmark::State& st) {
  const States& s = bench_states();
  double M[n * n], F[n], qdd[n];
  unsigned i = 0;
  for (auto _ : st) {
    peer_mass_forcing(s.q[i].data(), s.qd[i].data(), s.u[i].data(), M, F);
    sympy_peer_cholesky_solve5(M, F, qdd);
    benchmark::DoNotOptimize(qdd);
    benchmark::ClobberMemory();
    i = (i + 1) & (kStates - 1);
  }
}
// The same straight-line LDLᵀ, but as a separate call on the M and F that sympy_peer_mass_forcing stored.
void bm_sympy_mass_forcing_ldlt_call(benchmark::State& st) {
  const States& s = bench_states();
  double M[n * n], F[n], qdd[n];
  unsigned i = 0;
  for (auto _ : st) {
    peer_mass_forcing(s.q[i].data(), s.qd[i].data(), s.u[i].data(), M, F);
    sympy_peer_ldlt_solve5(M, F, qdd);
    benchmark::DoNotOptimize(qdd);
    benchmark::ClobberMemory();
    i = (i + 1) & (kStates - 1);
  }
}

void bm_sympy_forward_dynamics_same_solve(benchmark::State& st) {
  const States& s = bench_states();
  double qdd[n];
  unsigned i = 0;
  for (auto _ : st) {
    peer_forward_dynamics(s.q[i].data(), s.qd[i].data(), s.u[i].data(), qdd);
    benchmark::DoNotOptimize(qdd);
    benchmark::ClobberMemory();
    i = (i + 1) & (kStates - 1);
  }
}
#endif

// Registered in this order; the summary refers to them by these names.
const char* const kFd = "right_ssp/forward_dynamics<double>";
const char* const kFdF = "right_ssp/forward_dynamics<float>";
const char* const kJac = "right_ssp/dynamics_jacobian<double>";
const char* const kMass = "right_ssp/mass_matrix<double>";
const char* const kBias = "right_ssp/bias<double>";
const char* const kMassBias = "right_ssp/mass_matrix+bias<double>";
const char* const kFdLibm = "right_ssp/forward_dynamics<double> --libm-trig";
const char* const kMassLibm = "right_ssp/mass_matrix<double> --libm-trig";
const char* const kPeerMF = "sympy_peer/M+forcing";
const char* const kPeerMFS = "sympy_peer/M+forcing+cholesky_solve";
const char* const kPeerMFL = "sympy_peer/M+forcing+ldlt_call";
const char* const kPeerFd = "sympy_peer/forward_dynamics (same solve)";

void register_benchmarks() {
  auto reg = [](const char* name, void (*fn)(benchmark::State&)) {
    benchmark::RegisterBenchmark(name, fn)
        ->Unit(benchmark::kNanosecond)
        ->MinTime(kMinTime)
        ->Repetitions(kRepetitions)
        ->ReportAggregatesOnly(true);
  };
  reg(kFd, bm_forward_dynamics_double);
  reg(kFdF, bm_forward_dynamics_float);
  reg(kJac, bm_dynamics_jacobian_double);
  reg(kMass, bm_mass_matrix_double);
  reg(kBias, bm_bias_double);
  reg(kMassBias, bm_mass_matrix_plus_bias_double);
  reg(kFdLibm, bm_forward_dynamics_libm_trig);
  reg(kMassLibm, bm_mass_matrix_libm_trig);
  reg("right_ssp_free_left_knee/forward_dynamics<double>", bm_forward_dynamics_free_left_knee);
  reg("right_ssp_locked_left_knee/forward_dynamics<double>", bm_forward_dynamics_locked_left_knee);
#ifdef BIPEDLQR_BENCH_HAVE_SYMPY_PEER
  reg(kPeerMF, bm_sympy_mass_forcing);
  reg(kPeerMFS, bm_sympy_mass_forcing_solve);
  reg(kPeerMFL, bm_sympy_mass_forcing_ldlt_call);
  reg(kPeerFd, bm_sympy_forward_dynamics_same_solve);
#endif
}

// Keeps Google Benchmark's console table and records the median CPU time of every benchmark.
class MedianReporter : public benchmark::ConsoleReporter {
 public:
  // Colours only on a terminal (a custom reporter does not get --benchmark_color=auto).
  MedianReporter() : ConsoleReporter(isatty(STDOUT_FILENO) ? OO_Defaults : OO_None) {}
  std::map<std::string, double> median_ns;
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs)
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name == "median")
        median_ns[r.run_name.function_name] = r.GetAdjustedCPUTime();  // unit: ns (set above)
  }
};

// ---- validation of the peer -----------------------------------------------------------------

double max_abs(const double* a, int m) {
  double r = 0;
  for (int i = 0; i < m; ++i) r = std::max(r, std::abs(a[i]));
  return r;
}

// Norm-wise relative difference ‖a − b‖∞ / ‖b‖∞.
double rel_diff(const double* a, const double* b, int m) {
  double d = 0;
  for (int i = 0; i < m; ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d / std::max(max_abs(b, m), 1e-300);
}

// How far the inline sin_cos moves the kernels' results from the --libm-trig ones.
void compare_trig() {
  constexpr int count = 10000;
  const States s = make_states(11u, count, 3.141592653589793, 4.0, 100.0);
  std::vector<double> d_fd, d_D;
  for (int i = 0; i < count; ++i) {
    const double *q = s.q[i].data(), *qd = s.qd[i].data(), *u = s.u[i].data();
    double a[n], b[n], Da[n * n], Db[n * n];
    k::forward_dynamics(q, qd, u, a);
    kl::forward_dynamics(q, qd, u, b);
    d_fd.push_back(rel_diff(a, b, n));
    k::mass_matrix(q, Da);
    kl::mass_matrix(q, Db);
    d_D.push_back(rel_diff(Da, Db, n * n));
  }
  std::sort(d_fd.begin(), d_fd.end());
  std::sort(d_D.begin(), d_D.end());
  std::printf(
      "Inline sin_cos vs --libm-trig at %d random states (|q| <= pi, |qd| <= 4, |u| <= 100; "
      "|a-b|_inf / |b|_inf): forward_dynamics median %.2e, max %.2e; mass_matrix median %.2e, max %.2e\n\n",
      count, d_fd[count / 2], d_fd.back(), d_D[count / 2], d_D.back());
}

#ifdef BIPEDLQR_BENCH_HAVE_SYMPY_PEER

bool validate_peer() {
  constexpr int count = 50;
  constexpr double tol = 1e-9;
  // Wider than the timing states: any angle, faster motion.
  const States s = make_states(7u, count, 3.141592653589793, 4.0, 100.0);
  double worst_qdd0 = 0, worst_qdd_u = 0, worst_ldlt = 0, worst_ldlt_call = 0, worst_M = 0, worst_F = 0;
  const double zero[n] = {0, 0, 0, 0, 0};
  for (int i = 0; i < count; ++i) {
    const double *q = s.q[i].data(), *qd = s.qd[i].data(), *u = s.u[i].data();
    double ours[n], peer[n], M[n * n], F[n], D[n * n], b[n], rhs[n];
    // q̈ with zero torque (the brief's check), then with random torques.
    k::forward_dynamics(q, qd, zero, ours);
    peer_mass_forcing(q, qd, zero, M, F);
    sympy_peer_cholesky_solve5(M, F, peer);
    worst_qdd0 = std::max(worst_qdd0, rel_diff(peer, ours, n));
    k::forward_dynamics(q, qd, u, ours);
    peer_mass_forcing(q, qd, u, M, F);
    sympy_peer_cholesky_solve5(M, F, peer);
    worst_qdd_u = std::max(worst_qdd_u, rel_diff(peer, ours, n));
    sympy_peer_ldlt_solve5(M, F, peer);
    worst_ldlt_call = std::max(worst_ldlt_call, rel_diff(peer, ours, n));
    peer_forward_dynamics(q, qd, u, peer);
    worst_ldlt = std::max(worst_ldlt, rel_diff(peer, ours, n));
    // The pieces: M = D, F = u − b.
    k::mass_matrix(q, D);
    k::bias(q, qd, b);
    for (int j = 0; j < n; ++j) rhs[j] = u[j] - b[j];
    worst_M = std::max(worst_M, rel_diff(M, D, n * n));
    worst_F = std::max(worst_F, rel_diff(F, rhs, n));
  }
  const bool ok = worst_qdd0 <= tol && worst_qdd_u <= tol && worst_ldlt <= tol && worst_ldlt_call <= tol &&
                  worst_M <= tol && worst_F <= tol;
  std::printf(
      "Validation of the SymPy peer against bipedgen's right_ssp at %d random states "
      "(|q| <= pi, |qd| <= 4, |u| <= 100; max over states of |a-b|_inf / |b|_inf, tolerance %.0e):\n",
      count, tol);
  auto line = [&](const char* what, double e) {
    std::printf("  %-44s %9.2e  %s\n", what, e, e <= tol ? "agree" : "DISAGREE");
  };
  line("qdd after the Cholesky solve, u = 0:", worst_qdd0);
  line("qdd after the Cholesky solve, random u:", worst_qdd_u);
  line("qdd, straight-line LDLT as a call, random u:", worst_ldlt_call);
  line("qdd, peer's forward_dynamics, random u:", worst_ldlt);
  line("M vs mass_matrix:", worst_M);
  line("forcing vs u - bias:", worst_F);
  std::printf("  => %s\n\n", ok ? "PASS: the peer computes the same dynamics"
                                : "FAIL: the SymPy model differs from bipedgen's; its timings are not comparable");
  return ok;
}
#endif

// ---- bipedgen's wall time and op counts -----------------------------------------------------

struct GenRun {
  double wall_s = 0;   // fork/exec to exit, measured here
  double self_s = -1;  // what bipedgen reports ("N variants in X s")
  int status = -1;
  std::string output;
};

std::string shell_quote(const std::string& s) {
  std::string r = "'";
  for (char c : s) r += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return r + "'";
}

GenRun run_bipedgen(const std::string& out_dir, const std::string& extra) {
  namespace fs = std::filesystem;
  fs::remove_all(out_dir);
  const std::string cmd = shell_quote(BIPEDGEN_EXECUTABLE) + " --model " + shell_quote(BIPEDLQR_BENCH_MODEL) +
                          " --out " + shell_quote(out_dir) + " " + extra + " 2>&1";
  GenRun r;
  const auto t0 = std::chrono::steady_clock::now();
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t got;
  while ((got = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, got);
  r.status = pclose(p);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::smatch m;
  static const std::regex self_re(R"(variants in ([0-9.]+) s)");
  if (std::regex_search(r.output, m, self_re)) r.self_s = std::stod(m[1]);
  return r;
}

double median(std::vector<double> v) {
  if (v.empty()) return -1;
  std::sort(v.begin(), v.end());
  const size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

struct GenSummary {
  const char* label;
  std::string args;
  double wall_med = -1, wall_min = -1, self_med = -1;
  bool ok = true;
  std::string first_output{};
};

// The "Operation counts" lines of a generated file's banner.
std::vector<std::string> banner_op_counts(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::string> lines;
  std::string line;
  bool in = false;
  while (std::getline(f, line)) {
    if (line.rfind("// Operation counts", 0) == 0) {
      in = true;
      continue;
    }
    if (in) {
      if (line.rfind("//   ", 0) != 0) break;
      lines.push_back(line.substr(5));
    }
  }
  return lines;
}

// ---- the summary ----------------------------------------------------------------------------

const char* verdict(bool met) { return met ? "met" : "MISSED"; }

}  // namespace

int main(int argc, char** argv) {
  // Repetitions of all benchmarks interleaved in random order, so that a change in the machine's load
  // (it is shared) spreads over every benchmark instead of biasing the ratios; a later
  // --benchmark_enable_random_interleaving=false on the command line overrides it.
  std::vector<char*> args(argv, argv + argc);
  static char interleave[] = "--benchmark_enable_random_interleaving=true";
  args.insert(args.begin() + 1, interleave);
  int args_n = int(args.size());
  args.push_back(nullptr);
  argv = args.data();
  argc = args_n;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;

  std::printf(
      "bench_kernels: bipedgen kernels of leines2010/right_ssp (double; float for forward_dynamics) "
      "vs a SymPy peer, and bipedgen's wall time.\n\n");
  bool peer_ok = false;
#ifdef BIPEDLQR_BENCH_HAVE_SYMPY_PEER
  std::printf(
      "SymPy peer: SymPy %s, LagrangesMethod + codegen(cse=True), C at -O2; hand-written loop Cholesky "
      "solve, or straight-line LDLT (%d sin/cos calls, count_ops %d).\n",
      SYMPY_PEER_SYMPY_VERSION, SYMPY_PEER_TRIG_CALLS, SYMPY_PEER_COUNT_OPS);
  peer_ok = validate_peer();
#else
  std::printf(
      "SymPy peer: NOT BUILT (at configure time `/usr/bin/python3 -c \"import sympy\"` failed; "
      "install python3-sympy and re-run cmake). Timing bipedgen's kernels only.\n\n");
#endif

  compare_trig();
  register_benchmarks();
  MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  auto ns = [&](const char* name) {
    auto it = reporter.median_ns.find(name);
    return it == reporter.median_ns.end() ? -1.0 : it->second;
  };

  // bipedgen: a few runs per configuration into a fresh temporary directory.
  namespace fs = std::filesystem;
  std::string tmpl = (fs::temp_directory_path() / "bipedlqr-bench-gen-XXXXXX").string();
  std::vector<char> tmpl_buf(tmpl.begin(), tmpl.end());
  tmpl_buf.push_back('\0');
  const char* tmp = mkdtemp(tmpl_buf.data());
  std::vector<GenSummary> gens = {
      {"both phases, all 22 variants (default)", ""},
      {"both phases, --no-single-joint-variants", "--no-single-joint-variants"},
      {"right phase only, --no-single-joint-variants", "--phase right --no-single-joint-variants"},
  };
  std::vector<std::string> op_lines;
  constexpr int gen_runs = 5;
  if (tmp) {
    for (size_t g = 0; g < gens.size(); ++g) {
      std::vector<double> wall, self;
      for (int r = 0; r < gen_runs; ++r) {
        const std::string dir = std::string(tmp) + "/g" + std::to_string(g) + "_" + std::to_string(r);
        GenRun run = run_bipedgen(dir, gens[g].args);
        if (run.status != 0) gens[g].ok = false;
        if (r == 0) gens[g].first_output = run.output;
        wall.push_back(run.wall_s);
        if (run.self_s >= 0) self.push_back(run.self_s);
        if (g == 0 && r == 0) op_lines = banner_op_counts(dir + "/right_ssp.cpp");
      }
      gens[g].wall_med = median(wall);
      gens[g].wall_min = *std::min_element(wall.begin(), wall.end());
      gens[g].self_med = median(self);
    }
    fs::remove_all(tmp);
  }

  const double fd = ns(kFd), fdf = ns(kFdF), jac = ns(kJac), mass = ns(kMass), bias = ns(kBias),
               mass_bias = ns(kMassBias), peer_mf = ns(kPeerMF), peer_mfs = ns(kPeerMFS), peer_mfl = ns(kPeerMFL),
               peer_fd = ns(kPeerFd), fd_libm = ns(kFdLibm), mass_libm = ns(kMassLibm);
  std::printf(
      "\n================ Summary (median CPU time per call over %d interleaved repetitions of >= %.2f s; "
      "%d distinct random states cycled) ================\n",
      kRepetitions, kMinTime, kStates);
  std::printf("%-44s %10s   %s\n", "kernel", "ns/call", "target");
  std::printf("%-44s %10.1f   <= 100 ns: %s\n", kFd, fd, verdict(fd > 0 && fd <= 100));
  std::printf("%-44s %10.1f\n", kFdF, fdf);
  std::printf("%-44s %10.1f   <= 1000 ns: %s\n", kJac, jac, verdict(jac > 0 && jac <= 1000));
  std::printf("%-44s %10.1f\n", kMass, mass);
  std::printf("%-44s %10.1f\n", kBias, bias);
  std::printf("%-44s %10.1f\n", kMassBias, mass_bias);
  std::printf("%-44s %10.1f   (inline sin_cos buys %.2fx)\n", kFdLibm, fd_libm, fd_libm / fd);
  std::printf("%-44s %10.1f   (inline sin_cos buys %.2fx)\n", kMassLibm, mass_libm, mass_libm / mass);
#ifdef BIPEDLQR_BENCH_HAVE_SYMPY_PEER
  std::printf("%-44s %10.1f   (issue, same machine: 81-87 ns)\n", kPeerMF, peer_mf);
  std::printf("%-44s %10.1f   (issue, same machine: 163 ns with a Cholesky solve)\n", kPeerMFS, peer_mfs);
  std::printf("%-44s %10.1f\n", kPeerMFL, peer_mfl);
  std::printf("%-44s %10.1f   (straight-line LDLT in the same function: like ours)\n", kPeerFd, peer_fd);
  std::printf("\nRatios (SymPy peer / bipedgen, same run; > 1 means bipedgen is faster)%s:\n",
              peer_ok ? "" : "  [peer FAILED validation: not comparable]");
  std::printf("  %-72s %6.2fx   >= 1.5x: %s\n", "SAME SOLVE: sympy_peer/forward_dynamics / forward_dynamics<double>",
              peer_fd / fd, verdict(peer_ok && peer_fd / fd >= 1.5));
  std::printf("  %-72s %6.2fx\n", "same solve, --libm-trig: sympy_peer/forward_dynamics / forward_dynamics",
              peer_fd / fd_libm);
  std::printf("  %-72s %6.2fx\n", "M+forcing+ldlt_call (same LDLT, separate call) / forward_dynamics<double>",
              peer_mfl / fd);
  std::printf("  %-72s %6.2fx\n", "M+forcing+cholesky_solve (user's loop solve) / forward_dynamics<double>",
              peer_mfs / fd);
  std::printf("  %-72s %6.2fx\n", "M+forcing / (mass_matrix + bias, two calls)", peer_mf / mass_bias);
  std::printf("  %-72s %6.2fx\n", "M+forcing / forward_dynamics<double> (which also solves)", peer_mf / fd);
#else
  std::printf("\nRatios: no SymPy peer in this build (python3-sympy missing at configure time).\n");
  (void)peer_mf, (void)peer_mfs, (void)peer_mfl, (void)peer_fd, (void)peer_ok;
#endif

  std::printf(
      "\nbipedgen wall time (%s, %s; median of %d runs, process start to exit; "
      "bipedgen's self-reported time in brackets):\n",
      BIPEDGEN_EXECUTABLE, BIPEDLQR_BENCH_MODEL, gen_runs);
  for (const GenSummary& g : gens) {
    std::printf("  %-46s %7.3f s (min %.3f) [%.3f s]%s", g.label, g.wall_med, g.wall_min, g.self_med,
                g.ok ? "" : "  bipedgen FAILED");
    if (g.args.find("--phase") == std::string::npos) std::printf("   <= 2 s: %s", verdict(g.ok && g.wall_med <= 2.0));
    std::printf("\n");
  }
#ifdef BIPEDLQR_BENCH_HAVE_SYMPY_PEER
  std::printf("  %-46s %7.3f s (derivation %.3f s, cse+codegen %.3f s; at build time)\n",
              "SymPy peer, right phase, M + forcing only", SYMPY_PEER_TOTAL_SECONDS, SYMPY_PEER_DERIVE_SECONDS,
              SYMPY_PEER_CODEGEN_SECONDS);
#endif
  std::printf("\nOperation counts of right_ssp (banner of the generated right_ssp.cpp):\n");
  if (op_lines.empty()) std::printf("  (could not read them)\n");
  for (const std::string& l : op_lines) std::printf("  %s\n", l.c_str());
#ifdef BIPEDLQR_BENCH_HAVE_SYMPY_PEER
  std::printf("  SymPy peer M + forcing: count_ops %d after cse (%d sin/cos calls), plus the solve\n",
              SYMPY_PEER_COUNT_OPS, SYMPY_PEER_TRIG_CALLS);
#endif
  if (!gens.empty() && !gens[0].first_output.empty()) {
    std::printf("\nbipedgen's own report (first run, default options; first lines):\n");
    std::istringstream out(gens[0].first_output);
    std::string l;
    for (int i = 0; i < 6 && std::getline(out, l); ++i) std::printf("  %s\n", l.c_str());
  }
  return 0;
}
