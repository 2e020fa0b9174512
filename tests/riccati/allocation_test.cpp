// CareSolver::compute, CareResidual::evaluate and LyapunovSolver do not allocate once
// constructed. A separate executable: it replaces the C allocator (or, under AddressSanitizer,
// hooks ASan's) to count every malloc-family call, including Eigen's, OpenBLAS's and operator
// new's.
#include <atomic>
#include <cstddef>
#include <vector>

#include <doctest/doctest.h>
#include <Eigen/Dense>

#include "runtime/riccati/care.h"
#include "runtime/riccati/care_residual.h"
#include "runtime/riccati/lyapunov.h"
#include "tests/riccati/test_systems.h"

namespace {

std::atomic<bool> counting{false};
std::atomic<long> allocations{0};

void note_allocation() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

#if defined(__SANITIZE_ADDRESS__)
// From <sanitizer/allocator_interface.h>, which GCC does not install.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, size_t),
                                                         void (*free_hook)(const volatile void*));

namespace {
void malloc_hook(const volatile void*, size_t) { note_allocation(); }
void free_hook(const volatile void*) {}
const int installed = __sanitizer_install_malloc_and_free_hooks(malloc_hook, free_hook);
}  // namespace
#else
// glibc's allocator under the interposed names; every shared library's malloc resolves here.
extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);

void* malloc(size_t size) {
  note_allocation();
  return __libc_malloc(size);
}
void* calloc(size_t count, size_t size) {
  note_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* p, size_t size) {
  note_allocation();
  return __libc_realloc(p, size);
}
void* memalign(size_t alignment, size_t size) {
  note_allocation();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(size_t alignment, size_t size) {
  note_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** p, size_t alignment, size_t size) {
  note_allocation();
  *p = __libc_memalign(alignment, size);
  return *p != nullptr ? 0 : 12;  // ENOMEM
}
void free(void* p) { __libc_free(p); }
}
#endif

namespace bipedlqr {
namespace {

using Eigen::MatrixXd;

struct Counter {
  Counter() {
    allocations = 0;
    counting = true;
  }
  ~Counter() { counting = false; }
  long count() const { return allocations.load(); }
};

TEST_CASE("allocation counter counts (so the tests below can fail)") {
  long seen = 0;
  {
    Counter counter;
    std::vector<double> v(100);
    MatrixXd M(20, 20);
    v[0] = M.size();
    seen = counter.count();
  }
  CHECK(seen >= 2);
}

TEST_CASE("CareSolver::compute does not allocate") {
  const auto sys = testing::biped_like_10x5();
  const MatrixXd Q = MatrixXd::Identity(10, 10);
  const MatrixXd R1 = MatrixXd::Identity(5, 5), R2 = 1e-10 * MatrixXd::Identity(5, 5);
  const MatrixXd R3 = (Eigen::VectorXd(5) << 1, 1e-3, 1e-6, 1e-9, 1e-12).finished().asDiagonal();
  const MatrixXd N = 0.01 * MatrixXd::Ones(10, 5);
  for (const CareMethod method : {CareMethod::automatic, CareMethod::hamiltonian, CareMethod::pencil}) {
    for (const bool refine : {false, true}) {
      CAPTURE(static_cast<int>(method));
      CAPTURE(refine);
      CareOptions options;
      options.method = method;
      options.refine = refine;
      CareSolver solver(10, 5, options);
      solver.compute(sys.A, sys.B, Q, R1);  // warm-up: lazy initialization inside BLAS
      long count = 0;
      {
        Counter counter;
        solver.compute(sys.A, sys.B, Q, R1);
        solver.compute(sys.A, sys.B, Q, R2);
        solver.compute(sys.A, sys.B, Q, R3);
        solver.compute(sys.A, sys.B, Q, R1, N);
        count = counter.count();
      }
      CHECK(solver.info() == CareStatus::success);
      CHECK(count == 0);
    }
  }
}

TEST_CASE("CareResidual::evaluate and LyapunovSolver do not allocate") {
  const auto sys = testing::biped_like_10x5();
  const MatrixXd Q = MatrixXd::Identity(10, 10), R = MatrixXd::Identity(5, 5);
  const CareResult res = solve_care(sys.A, sys.B, Q, R);
  CareResidual residual(10, 5);
  LyapunovSolver lyapunov(10);
  MatrixXd Res(10, 10), K(5, 10), X(10, 10);
  const MatrixXd closed_loop = sys.A - sys.B * res.K;
  residual.evaluate(sys.A, sys.B, Q, R, MatrixXd(), res.P, &Res, &K);
  lyapunov.factor(closed_loop);
  long count = 0;
  {
    Counter counter;
    residual.evaluate(sys.A, sys.B, Q, R, MatrixXd(), res.P, &Res, &K);
    lyapunov.factor(closed_loop);
    lyapunov.solve(Q, &X);
    count = counter.count();
  }
  CHECK(count == 0);
}

}  // namespace
}  // namespace bipedlqr
