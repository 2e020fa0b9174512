// Benchmark of the CARE solver against its peers, called from this one binary on the same
// matrices: bare LAPACK dgees on the Hamiltonian (the floor of any Schur method), SLICOT SB02MD
// (Laub's Hamiltonian Schur method) and SB02OD (extended pencil), when SLICOT is available.
//
// Usage: bench_riccati [--system NAME=FILE.json]... [substring]
//   --system  adds a linear system (A, B as nested row-major lists, e.g. the output of
//             `bipedlqr linearize --json`), benchmarked with Q = I, R = γI at γ = 1, 1e-7, 1e-10;
//   substring runs only the problems whose name contains it.
// Run with OPENBLAS_NUM_THREADS=1 from a Release build.
//
// Problems: the systems given with --system; the 10-state/5-input biped stand-in
// (tests/riccati/test_systems.h) and its 8-state/4-input sub-system with Q = I, R = γI at
// γ = 1, 1e-7, 1e-10; random stabilizable systems of 100, 200 and 500 states with 20 inputs, where
// only the direct and the refined solve are timed (the refinement's cost); all CAREX cases. From code,
// bench_problem("name", A, B, Q, R) benchmarks any CARE.
//
// Times are per solve in microseconds of thread CPU time: the median over interleaved rounds. nres
// is evaluated for every peer's X by the same long-double CareResidual. Ratios are against dgees in
// this process ("direct/dgees": ours without refinement) and against SB02MD
// ("refined/SB02MD": ours with refinement, the default).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <lapacke.h>
#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "runtime/riccati/care.h"
#include "runtime/riccati/care_residual.h"
#include "tests/riccati/carex.h"
#include "tests/riccati/test_systems.h"

extern "C" void openblas_set_num_threads(int) __attribute__((weak));

#ifdef BIPEDLQR_HAVE_SLICOT
extern "C" {
// SLICOT 5.0 (Debian libslicot), gfortran ABI: every argument by reference, 4-byte INTEGER and
// LOGICAL, hidden character lengths appended.
void sb02md_(const char* dico, const char* hinv, const char* uplo, const char* scal, const char* sort, const int* n,
             double* a, const int* lda, double* g, const int* ldg, double* q, const int* ldq, double* rcond, double* wr,
             double* wi, double* s, const int* lds, double* u, const int* ldu, int* iwork, double* dwork,
             const int* ldwork, int* bwork, int* info, size_t, size_t, size_t, size_t, size_t);
void sb02od_(const char* dico, const char* jobb, const char* fact, const char* uplo, const char* jobl, const char* sort,
             const int* n, const int* m, const int* p, double* a, const int* lda, double* b, const int* ldb, double* q,
             const int* ldq, double* r, const int* ldr, double* l, const int* ldl, double* rcond, double* x,
             const int* ldx, double* alfar, double* alfai, double* beta, double* s, const int* lds, double* t,
             const int* ldt, double* u, const int* ldu, const double* tol, int* iwork, double* dwork, const int* ldwork,
             int* bwork, int* info, size_t, size_t, size_t, size_t, size_t, size_t);
}
#endif

namespace {

using bipedlqr::CareMethod;
using bipedlqr::CareOptions;
using bipedlqr::CareSolver;
using bipedlqr::CareStatus;
using Eigen::MatrixXd;

lapack_logical select_stable(const double* re, const double* /*im*/) { return *re < 0; }

// Peers are timed in interleaved rounds (each round runs one batch of every peer), so that a
// changing machine load affects them alike; times are medians over rounds and ratios are medians
// of the per-round ratios.
struct Timed {
  std::function<void()> run;
  int reps = 1;
  std::vector<double> us;  // per-call time of each round
};

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// CPU time of this thread, in seconds: unlike the wall clock it does not count the time the
// thread waits for a core, which dominates on a loaded machine.
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void time_interleaved(std::vector<Timed*>& peers, double batch_seconds = 0.003) {
  double slowest = 0;
  for (Timed* p : peers) {
    if (!p->run) continue;
    p->run();  // warm-up
    const double t0 = cpu_seconds();
    p->run();
    const double once = cpu_seconds() - t0;
    p->reps = std::max(1, static_cast<int>(batch_seconds / std::max(once, 1e-9)));
    slowest = std::max(slowest, once);
  }
  const int rounds = slowest > 0.1 ? 3 : 31;
  for (int r = 0; r < rounds; ++r) {
    for (Timed* p : peers) {
      if (!p->run) continue;
      const double start = cpu_seconds();
      for (int k = 0; k < p->reps; ++k) p->run();
      p->us.push_back(1e6 * (cpu_seconds() - start) / p->reps);
    }
  }
}

double paired_ratio(const Timed& a, const Timed& b) {
  std::vector<double> ratios;
  for (size_t r = 0; r < a.us.size() && r < b.us.size(); ++r) ratios.push_back(a.us[r] / b.us[r]);
  return ratios.empty() ? NAN : median(ratios);
}

struct Row {
  double us = NAN, nres = NAN;
  int steps = 0;
  bool ok = false;
};

void print_cell(const Row& r) {
  if (r.ok) {
    std::printf(" %9.1f %8.1e |", r.us, r.nres);
  } else {
    std::printf(" %9s %8s |", "fail", "");
  }
}

// G = BR⁻¹Bᵀ by a Cholesky factorization of R, as the Hamiltonian peers need it.
MatrixXd form_g(const MatrixXd& B, const MatrixXd& R) {
  const Eigen::LLT<MatrixXd> llt(R);
  const MatrixXd Bh = llt.matrixL().solve(B.transpose());  // L⁻¹Bᵀ
  return Bh.transpose() * Bh;
}

}  // namespace

// Benchmarks one CARE (A n×n, B n×m, Q n×n, R m×m, N = 0) with every peer and prints a row.
void bench_problem(const std::string& name, const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                   const MatrixXd& R) {
  const int n = static_cast<int>(A.rows()), m = static_cast<int>(B.cols()), n2 = 2 * n;
  bipedlqr::CareResidual residual(n, m);
  const MatrixXd none;
  const MatrixXd G = form_g(B, R);

  // Bare dgees on the Hamiltonian [A −G; −Q −Aᵀ], sorted (stable first), with Schur vectors.
  Timed floor_t;
  Row floor;
  MatrixXd H(n2, n2), S(n2, n2), U(n2, n2);
  H << A, -G, -Q, -A.transpose();
  Eigen::VectorXd wr(n2), wi(n2);
  Eigen::Matrix<lapack_logical, Eigen::Dynamic, 1> bwork(n2);
  int sdim = 0, gees_info = 0;
  double query = 0;
  LAPACKE_dgees_work(LAPACK_COL_MAJOR, 'V', 'S', select_stable, n2, S.data(), n2, &sdim, wr.data(), wi.data(), U.data(),
                     n2, &query, -1, bwork.data());
  std::vector<double> gees_work(static_cast<size_t>(query) + 1);
  floor_t.run = [&] {
    S = H;
    gees_info =
        LAPACKE_dgees_work(LAPACK_COL_MAJOR, 'V', 'S', select_stable, n2, S.data(), n2, &sdim, wr.data(), wi.data(),
                           U.data(), n2, gees_work.data(), static_cast<int>(gees_work.size()), bwork.data());
  };

  Timed md_t, od_t;
  Row md, od;
#ifdef BIPEDLQR_HAVE_SLICOT
  // SB02MD: the time includes forming G = BR⁻¹Bᵀ (it takes G, not B and R).
  MatrixXd md_A = A, md_G(n, n), md_X(n, n), md_S(n2, n2), md_U(n2, n2);
  Eigen::VectorXd md_wr(n2), md_wi(n2);
  std::vector<int> md_iwork(n2), md_bwork(n2);
  const int md_ldwork = std::max(64 * n2, 6 * n);
  std::vector<double> md_dwork(md_ldwork);
  double md_rcond = 0;
  int md_info = 0;
  md_t.run = [&] {
    md_G = form_g(B, R);
    md_X = Q;
    sb02md_("C", "D", "U", "G", "S", &n, md_A.data(), &n, md_G.data(), &n, md_X.data(), &n, &md_rcond, md_wr.data(),
            md_wi.data(), md_S.data(), &n2, md_U.data(), &n2, md_iwork.data(), md_dwork.data(), &md_ldwork,
            md_bwork.data(), &md_info, 1, 1, 1, 1, 1);
  };
  // SB02OD on the extended pencil with B and R (JOBB = 'B'), L = 0, TOL = 0.
  MatrixXd od_A = A, od_B = B, od_Q = Q, od_R = R, od_L = MatrixXd::Zero(n, m), od_X(n, n);
  const int np = 2 * n + m, p = n;
  MatrixXd od_S(np, np), od_T(np, n2), od_U(n2, n2);
  Eigen::VectorXd alfar(n2), alfai(n2), beta(n2);
  std::vector<int> od_iwork(std::max({1, m, n2})), od_bwork(n2);
  const int od_ldwork = std::max({7 * (2 * n + 1) + 16, 16 * n, 2 * n + m, 3 * m}) * 8;
  std::vector<double> od_dwork(od_ldwork);
  const double tol = 0;
  double od_rcond = 0;
  int od_info = 0;
  od_t.run = [&] {
    sb02od_("C", "B", "N", "U", "Z", "S", &n, &m, &p, od_A.data(), &n, od_B.data(), &n, od_Q.data(), &n, od_R.data(),
            &m, od_L.data(), &n, &od_rcond, od_X.data(), &n, alfar.data(), alfai.data(), beta.data(), od_S.data(), &np,
            od_T.data(), &np, od_U.data(), &n2, &tol, od_iwork.data(), od_dwork.data(), &od_ldwork, od_bwork.data(),
            &od_info, 1, 1, 1, 1, 1, 1);
  };
#endif

  // Ours: solvers sized once; compute() does not allocate.
  // allow_indefinite_q: the CAREX cases 1.3, 1.4 and 2.5 have an indefinite Q, which the
  // solver refuses by default; the benchmark solves them like the peers do.
  CareOptions direct_options, refined_options, pencil_options;
  direct_options.allow_indefinite_q = refined_options.allow_indefinite_q = true;
  pencil_options.allow_indefinite_q = true;
  direct_options.refine = false;
  pencil_options.method = CareMethod::pencil;
  CareSolver direct_solver(n, m, direct_options), refined_solver(n, m, refined_options),
      pencil_solver(n, m, pencil_options);
  Timed direct_t, refined_t, pencil_t;
  direct_t.run = [&] { direct_solver.compute(A, B, Q, R); };
  refined_t.run = [&] { refined_solver.compute(A, B, Q, R); };
  pencil_t.run = [&] { pencil_solver.compute(A, B, Q, R); };

  std::vector<Timed*> peers = {&floor_t, &md_t, &od_t, &direct_t, &refined_t, &pencil_t};
  time_interleaved(peers);

  floor.ok = gees_info == 0 && sdim == n;
  if (floor.ok) {
    const MatrixXd X = U.bottomLeftCorner(n, n) * U.topLeftCorner(n, n).partialPivLu().inverse();  // for nres only
    floor.nres = residual.evaluate(A, B, Q, R, none, 0.5 * (X + X.transpose()));
  }
#ifdef BIPEDLQR_HAVE_SLICOT
  md.ok = md_info == 0;
  if (md.ok) md.nres = residual.evaluate(A, B, Q, R, none, md_X);
  od.ok = od_info == 0;
  if (od.ok) od.nres = residual.evaluate(A, B, Q, R, none, od_X);
#endif
  const auto ours = [](const CareSolver& solver) {
    Row row;
    row.ok = solver.info() == CareStatus::success;
    row.nres = solver.result().nres;
    row.steps = solver.result().refinement_steps;
    return row;
  };
  Row direct = ours(direct_solver), refined = ours(refined_solver), pencil = ours(pencil_solver);
  const std::vector<std::pair<Row*, Timed*>> rows = {{&floor, &floor_t},     {&md, &md_t},
                                                     {&od, &od_t},           {&direct, &direct_t},
                                                     {&refined, &refined_t}, {&pencil, &pencil_t}};
  for (auto& [row, timed] : rows) {
    if (!timed->us.empty()) row->us = median(timed->us);
  }

  std::printf("%-34s %3d %3d |", name.c_str(), n, m);
  print_cell(floor);
  print_cell(md);
  print_cell(od);
  print_cell(direct);
  print_cell(refined);
  std::printf(" %d |", refined.steps);
  print_cell(pencil);
  const auto ratio = [](const Row& a, const Timed& ta, const Row& b, const Timed& tb) {
    if (a.ok && b.ok) {
      std::printf(" %6.2f", paired_ratio(ta, tb));
    } else {
      std::printf(" %6s", "-");
    }
  };
  ratio(direct, direct_t, floor, floor_t);
  ratio(refined, refined_t, md, md_t);
  ratio(md, md_t, floor, floor_t);
  std::printf("\n");
  std::fflush(stdout);
}

// The cost of the refinement against the direct solve, on a random stabilizable system of n states
// and m inputs (Q = I, R = I): A with entries N(0, 1/n), so its eigenvalues fill the unit disc and
// about half are unstable, B with N(0, 1) entries (controllable with probability 1). Only ours is
// timed: at these sizes the peers would take minutes. Prints the per-solve CPU times, their ratio
// (median of the per-round ratios), nres direct and refined, the floor and the steps.
void bench_refinement_cost(int n, int m, unsigned seed) {
  std::srand(seed);
  const auto normal = [] {  // Box–Muller: reproducible without <random>'s distribution details
    const double u1 = (std::rand() + 1.0) / (RAND_MAX + 2.0), u2 = (std::rand() + 1.0) / (RAND_MAX + 2.0);
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
  };
  MatrixXd A(n, n), B(n, m);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) A(i, j) = normal() / std::sqrt(static_cast<double>(n));
  }
  for (int j = 0; j < m; ++j) {
    for (int i = 0; i < n; ++i) B(i, j) = normal();
  }
  const MatrixXd Q = MatrixXd::Identity(n, n), R = MatrixXd::Identity(m, m);
  CareOptions direct_options, refined_options;
  direct_options.refine = false;
  CareSolver direct_solver(n, m, direct_options), refined_solver(n, m, refined_options);
  Timed direct_t, refined_t;
  direct_t.run = [&] { direct_solver.compute(A, B, Q, R); };
  refined_t.run = [&] { refined_solver.compute(A, B, Q, R); };
  std::vector<Timed*> peers = {&direct_t, &refined_t};
  time_interleaved(peers);
  const auto& d = direct_solver.result();
  const auto& r = refined_solver.result();
  char name[64];
  std::snprintf(name, sizeof name, "random n=%d m=%d", n, m);
  std::printf("%-24s %4d %3d | %10.1f %10.1f %6.2f | %8.1e %8.1e %8.1e %d %s\n", name, n, m, median(direct_t.us) / 1e3,
              median(refined_t.us) / 1e3, paired_ratio(refined_t, direct_t), d.nres, r.nres, r.nres_floor,
              r.refinement_steps, to_string(r.status));
  std::fflush(stdout);
}

// A (n×n) and B (n×m) from a JSON object {"A": [[...], ...], "B": [[...], ...]}.
bool load_system(const std::string& path, MatrixXd* A, MatrixXd* B) {
  std::ifstream in(path);
  if (!in) return false;
  const nlohmann::json j = nlohmann::json::parse(in);
  const auto matrix = [](const nlohmann::json& rows) {
    MatrixXd M(rows.size(), rows.empty() ? 0 : rows[0].size());
    for (Eigen::Index i = 0; i < M.rows(); ++i) {
      for (Eigen::Index k = 0; k < M.cols(); ++k) M(i, k) = rows[i][k].get<double>();
    }
    return M;
  };
  *A = matrix(j.at("A"));
  *B = matrix(j.at("B"));
  return A->rows() == A->cols() && B->rows() == A->rows() && B->cols() > 0;
}

int main(int argc, char** argv) {
  std::string filter;
  std::vector<std::pair<std::string, std::string>> systems;  // name, file
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--system" && i + 1 < argc) {
      const std::string spec = argv[++i];
      const size_t eq = spec.find('=');
      if (eq == std::string::npos) {
        std::fprintf(stderr, "--system wants NAME=FILE.json, got %s\n", spec.c_str());
        return 2;
      }
      systems.emplace_back(spec.substr(0, eq), spec.substr(eq + 1));
    } else {
      filter = arg;
    }
  }
  if (openblas_set_num_threads != nullptr) openblas_set_num_threads(1);
#ifndef NDEBUG
  std::printf("warning: built without NDEBUG (not a Release build): times are not meaningful\n");
#endif
#ifndef BIPEDLQR_HAVE_SLICOT
  std::printf("SLICOT not found at build time: the SB02MD/SB02OD columns are empty\n");
#endif
  std::printf(
      "per-solve time in us (median) and nres (long double) | ratios: direct/dgees, "
      "refined/SB02MD, SB02MD/dgees\n");
  std::printf(
      "%-34s %3s %3s | %9s %8s | %9s %8s | %9s %8s | %9s %8s | %9s %8s %s | %9s %8s | %6s "
      "%6s %6s\n",
      "problem", "n", "m", "dgees", "nres", "SB02MD", "nres", "SB02OD", "nres", "direct", "nres", "refined", "nres",
      "k", "pencil+r", "nres", "d/dgs", "r/MD", "MD/dgs");
  const auto want = [&](const std::string& name) { return filter.empty() || name.find(filter) != std::string::npos; };

  for (const auto& [system_name, file] : systems) {
    MatrixXd A, B;
    if (!load_system(file, &A, &B)) {
      std::fprintf(stderr, "cannot read A and B from %s\n", file.c_str());
      return 2;
    }
    for (const double gamma : {1.0, 1e-7, 1e-10}) {
      char name[96];
      std::snprintf(name, sizeof name, "%s g=%.0e", system_name.c_str(), gamma);
      if (want(name)) {
        bench_problem(name, A, B, MatrixXd::Identity(A.rows(), A.rows()),
                      gamma * MatrixXd::Identity(B.cols(), B.cols()));
      }
    }
  }

  // The biped stand-in: Q = I, R = γI (thesis weights).
  const auto biped = bipedlqr::testing::biped_like_10x5();
  for (const double gamma : {1.0, 1e-7, 1e-10}) {
    char name[64];
    std::snprintf(name, sizeof name, "biped10x5 g=%.0e", gamma);
    if (want(name)) {
      bench_problem(name, biped.A, biped.B, MatrixXd::Identity(10, 10), gamma * MatrixXd::Identity(5, 5));
    }
  }
  // The reduced 8/4 stand-in: the first four links' angles and rates, the first four torques.
  {
    const std::vector<int> keep = {0, 1, 2, 3, 5, 6, 7, 8};
    MatrixXd A8(8, 8), B8(8, 4);
    for (int i = 0; i < 8; ++i) {
      for (int j = 0; j < 8; ++j) A8(i, j) = biped.A(keep[i], keep[j]);
      for (int j = 0; j < 4; ++j) B8(i, j) = biped.B(keep[i], j);
    }
    for (const double gamma : {1.0, 1e-7, 1e-10}) {
      char name[64];
      std::snprintf(name, sizeof name, "reduced8x4 g=%.0e", gamma);
      if (want(name)) {
        bench_problem(name, A8, B8, MatrixXd::Identity(8, 8), gamma * MatrixXd::Identity(4, 4));
      }
    }
  }

  // The refinement's cost against the direct solve at larger sizes (m = 20).
  const auto random_name = [](int size) { return "random n=" + std::to_string(size) + " m=20"; };
  const bool any_large = want(random_name(100)) || want(random_name(200)) || want(random_name(500));
  if (any_large) {
    std::printf("\nrefinement cost: per-solve CPU time in ms (median), refined/direct (median of paired ratios)\n");
    std::printf("%-24s %4s %3s | %10s %10s %6s | %8s %8s %8s %s %s\n", "problem", "n", "m", "direct", "refined", "r/d",
                "nres_d", "nres_r", "floor", "k", "status");
  }
  for (const int size : {100, 200, 500}) {
    if (want(random_name(size))) bench_refinement_cost(size, 20, 1234u + static_cast<unsigned>(size));
  }

  if (!bipedlqr::testing::carex_available()) {
    std::printf("CAREX data not found at %s: CAREX rows skipped\n", bipedlqr::testing::carex_directory().c_str());
    return 0;
  }
  for (const auto& name : bipedlqr::testing::carex_case_names()) {
    if (!want(name)) continue;
    const auto c = bipedlqr::testing::load_carex(name);
    bench_problem(name, c.A, c.B, c.Q, c.R);
  }
  return 0;
}
