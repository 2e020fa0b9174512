// Benchmark of the CARE solver against its peers, called from this one binary on the same
// matrices: bare LAPACK dgees on the Hamiltonian (the floor of any Schur method), SLICOT SB02MD
// (Laub's Hamiltonian Schur method) and SB02OD (extended pencil), when SLICOT is available.
//
// Usage: bench_riccati [substring]   (runs only the problems whose name contains it)
// Run with OPENBLAS_NUM_THREADS=1 on an otherwise idle machine, from a Release build.
//
// Problems: the 10-state/5-input biped stand-in (tests/riccati/test_systems.h) with Q = I,
// R = γI at γ = 1, 1e-7, 1e-10; its 8-state/4-input sub-system as the stand-in of the reduced
// model; all CAREX cases. To benchmark the real biped once its linearization exists, call
// bench_problem("name", A, B, Q, R) with its matrices (see main()).
//
// Times are per solve in microseconds: the median over batches, each batch long enough for the
// clock. nres is evaluated for every peer's X by the same long-double CareResidual. Ratios are
// against dgees in this process ("direct/dgees": ours without refinement) and against SB02MD
// ("refined/SB02MD": ours with refinement, the default).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <lapacke.h>

#include <Eigen/Dense>

#include "runtime/riccati/care.h"
#include "runtime/riccati/care_residual.h"
#include "tests/riccati/carex.h"
#include "tests/riccati/test_systems.h"

extern "C" void openblas_set_num_threads(int) __attribute__((weak));

#ifdef BIPEDLQR_HAVE_SLICOT
extern "C" {
// SLICOT 5.0 (Debian libslicot), gfortran ABI: every argument by reference, 4-byte INTEGER and
// LOGICAL, hidden character lengths appended.
void sb02md_(const char* dico, const char* hinv, const char* uplo, const char* scal,
             const char* sort, const int* n, double* a, const int* lda, double* g,
             const int* ldg, double* q, const int* ldq, double* rcond, double* wr, double* wi,
             double* s, const int* lds, double* u, const int* ldu, int* iwork, double* dwork,
             const int* ldwork, int* bwork, int* info, size_t, size_t, size_t, size_t, size_t);
void sb02od_(const char* dico, const char* jobb, const char* fact, const char* uplo,
             const char* jobl, const char* sort, const int* n, const int* m, const int* p,
             double* a, const int* lda, double* b, const int* ldb, double* q, const int* ldq,
             double* r, const int* ldr, double* l, const int* ldl, double* rcond, double* x,
             const int* ldx, double* alfar, double* alfai, double* beta, double* s,
             const int* lds, double* t, const int* ldt, double* u, const int* ldu,
             const double* tol, int* iwork, double* dwork, const int* ldwork, int* bwork,
             int* info, size_t, size_t, size_t, size_t, size_t, size_t);
}
#endif

namespace {

using Eigen::MatrixXd;
using bipedlqr::CareMethod;
using bipedlqr::CareOptions;
using bipedlqr::CareSolver;
using bipedlqr::CareStatus;

lapack_logical select_stable(const double* re, const double* /*im*/) { return *re < 0; }

// Median time per call of f, in microseconds.
template <typename F>
double time_per_call(F&& f, double seconds_per_batch = 0.02, int batches = 7) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  f();
  const double once = std::chrono::duration<double>(clock::now() - t0).count();
  const int reps = std::max(1, static_cast<int>(seconds_per_batch / std::max(once, 1e-9)));
  if (once > 0.2) batches = 3;
  std::vector<double> per_call;
  for (int b = 0; b < batches; ++b) {
    const auto start = clock::now();
    for (int r = 0; r < reps; ++r) f();
    per_call.push_back(std::chrono::duration<double>(clock::now() - start).count() / reps);
  }
  std::nth_element(per_call.begin(), per_call.begin() + batches / 2, per_call.end());
  return 1e6 * per_call[batches / 2];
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
void bench_problem(const std::string& name, const MatrixXd& A, const MatrixXd& B,
                   const MatrixXd& Q, const MatrixXd& R) {
  const int n = static_cast<int>(A.rows()), m = static_cast<int>(B.cols()), n2 = 2 * n;
  bipedlqr::CareResidual residual(n, m);
  const MatrixXd none;
  const MatrixXd G = form_g(B, R);

  // Bare dgees on the Hamiltonian [A −G; −Q −Aᵀ], sorted (stable first), with Schur vectors.
  Row floor;
  {
    MatrixXd H(n2, n2), S(n2, n2), U(n2, n2);
    H << A, -G, -Q, -A.transpose();
    Eigen::VectorXd wr(n2), wi(n2);
    Eigen::Matrix<lapack_logical, Eigen::Dynamic, 1> bwork(n2);
    double q = 0;
    int sdim = 0;
    LAPACKE_dgees_work(LAPACK_COL_MAJOR, 'V', 'S', select_stable, n2, S.data(), n2, &sdim,
                       wr.data(), wi.data(), U.data(), n2, &q, -1, bwork.data());
    std::vector<double> work(static_cast<size_t>(q) + 1);
    int info = 0;
    floor.us = time_per_call([&] {
      S = H;
      info = LAPACKE_dgees_work(LAPACK_COL_MAJOR, 'V', 'S', select_stable, n2, S.data(), n2,
                                &sdim, wr.data(), wi.data(), U.data(), n2, work.data(),
                                static_cast<int>(work.size()), bwork.data());
    });
    floor.ok = info == 0 && sdim == n;
    if (floor.ok) {
      const MatrixXd X = U.bottomLeftCorner(n, n) *
                         U.topLeftCorner(n, n).partialPivLu().inverse();  // for nres only
      floor.nres = residual.evaluate(A, B, Q, R, none, 0.5 * (X + X.transpose()));
    }
  }

  Row md, od;
#ifdef BIPEDLQR_HAVE_SLICOT
  {
    // SB02MD: the time includes forming G = BR⁻¹Bᵀ (it takes G, not B and R).
    MatrixXd Aw = A, Gw(n, n), Xw(n, n), S(n2, n2), U(n2, n2);
    Eigen::VectorXd wr(n2), wi(n2);
    std::vector<int> iwork(n2), bwork(n2);
    const int ldwork = std::max(64 * n2, 6 * n);
    std::vector<double> dwork(ldwork);
    double rcond = 0;
    int info = 0;
    md.us = time_per_call([&] {
      Gw = form_g(B, R);
      Xw = Q;
      sb02md_("C", "D", "U", "G", "S", &n, Aw.data(), &n, Gw.data(), &n, Xw.data(), &n, &rcond,
              wr.data(), wi.data(), S.data(), &n2, U.data(), &n2, iwork.data(), dwork.data(),
              &ldwork, bwork.data(), &info, 1, 1, 1, 1, 1);
    });
    md.ok = info == 0;
    if (md.ok) md.nres = residual.evaluate(A, B, Q, R, none, Xw);
  }
  {
    MatrixXd Aw = A, Bw = B, Qw = Q, Rw = R, Lw = MatrixXd::Zero(n, m), Xw(n, n);
    const int np = 2 * n + m, p = n;
    MatrixXd S(np, np), T(np, n2), U(n2, n2);
    Eigen::VectorXd alfar(n2), alfai(n2), beta(n2);
    std::vector<int> iwork(std::max({1, m, n2})), bwork(n2);
    const int ldwork = std::max({7 * (2 * n + 1) + 16, 16 * n, 2 * n + m, 3 * m}) * 8;
    std::vector<double> dwork(ldwork);
    const double tol = 0;
    double rcond = 0;
    int info = 0;
    od.us = time_per_call([&] {
      sb02od_("C", "B", "N", "U", "Z", "S", &n, &m, &p, Aw.data(), &n, Bw.data(), &n, Qw.data(),
              &n, Rw.data(), &m, Lw.data(), &n, &rcond, Xw.data(), &n, alfar.data(), alfai.data(),
              beta.data(), S.data(), &np, T.data(), &np, U.data(), &n2, &tol, iwork.data(),
              dwork.data(), &ldwork, bwork.data(), &info, 1, 1, 1, 1, 1, 1);
    });
    od.ok = info == 0;
    if (od.ok) od.nres = residual.evaluate(A, B, Q, R, none, Xw);
  }
#endif

  // Ours: a solver sized once; compute() does not allocate.
  auto ours = [&](bool refine, CareMethod method) {
    CareOptions options;
    options.refine = refine;
    options.method = method;
    CareSolver solver(n, m, options);
    Row row;
    row.us = time_per_call([&] { solver.compute(A, B, Q, R); });
    row.ok = solver.info() == CareStatus::Success;
    row.nres = solver.result().nres;
    row.steps = solver.result().refinement_steps;
    return row;
  };
  const Row direct = ours(false, CareMethod::Auto);
  const Row refined = ours(true, CareMethod::Auto);
  const Row pencil = ours(true, CareMethod::Pencil);

  std::printf("%-24s %3d %3d |", name.c_str(), n, m);
  print_cell(floor);
  print_cell(md);
  print_cell(od);
  print_cell(direct);
  print_cell(refined);
  std::printf(" %d |", refined.steps);
  print_cell(pencil);
  const auto ratio = [](const Row& a, const Row& b) {
    if (a.ok && b.ok) {
      std::printf(" %6.2f", a.us / b.us);
    } else {
      std::printf(" %6s", "-");
    }
  };
  ratio(direct, floor);
  ratio(refined, md);
  ratio(md, floor);
  std::printf("\n");
  std::fflush(stdout);
}

int main(int argc, char** argv) {
  const std::string filter = argc > 1 ? argv[1] : "";
  if (openblas_set_num_threads != nullptr) openblas_set_num_threads(1);
#ifndef NDEBUG
  std::printf("warning: built without NDEBUG (not a Release build): times are not meaningful\n");
#endif
#ifndef BIPEDLQR_HAVE_SLICOT
  std::printf("SLICOT not found at build time: the SB02MD/SB02OD columns are empty\n");
#endif
  std::printf("per-solve time in us (median) and nres (long double) | ratios: direct/dgees, "
              "refined/SB02MD, SB02MD/dgees\n");
  std::printf("%-24s %3s %3s | %9s %8s | %9s %8s | %9s %8s | %9s %8s | %9s %8s %s | %9s %8s | %6s "
              "%6s %6s\n",
              "problem", "n", "m", "dgees", "nres", "SB02MD", "nres", "SB02OD", "nres",
              "direct", "nres", "refined", "nres", "k", "pencil+r", "nres", "d/dgs", "r/MD",
              "MD/dgs");
  const auto want = [&](const std::string& name) {
    return filter.empty() || name.find(filter) != std::string::npos;
  };

  // The biped stand-in: Q = I, R = γI (thesis weights).
  const auto biped = bipedlqr::testing::biped_like_10x5();
  for (const double gamma : {1.0, 1e-7, 1e-10}) {
    char name[64];
    std::snprintf(name, sizeof name, "biped10x5 g=%.0e", gamma);
    if (want(name)) {
      bench_problem(name, biped.A, biped.B, MatrixXd::Identity(10, 10),
                    gamma * MatrixXd::Identity(5, 5));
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
  // To add the linearized biped: bench_problem("biped t=0 g=1e-7", A, B, I, 1e-7 * I);

  if (!bipedlqr::testing::carex_available()) {
    std::printf("CAREX data not found at %s: CAREX rows skipped\n",
                bipedlqr::testing::carex_directory().c_str());
    return 0;
  }
  for (const auto& name : bipedlqr::testing::carex_case_names()) {
    if (!want(name)) continue;
    const auto c = bipedlqr::testing::load_carex(name);
    bench_problem(name, c.A, c.B, c.Q, c.R);
  }
  return 0;
}
