#include "runtime/simulate/integrator.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "runtime/common/enum_names.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"

namespace bipedlqr {

namespace {
constexpr EnumName<IntegratorKind> kIntegratorNames[] = {{IntegratorKind::rk4, "rk4"},
                                                         {IntegratorKind::dopri5, "dopri5"},
                                                         {IntegratorKind::bdf, "bdf"},
                                                         {IntegratorKind::rodas, "rodas"}};
}  // namespace

const char* to_string(IntegratorKind kind) { return enum_to_string(kIntegratorNames, kind); }

IntegratorKind parse_integrator(std::string_view name, std::string_view what) {
  return parse_enum(kIntegratorNames, name, what);
}

namespace {

bool finite(const double* x, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(x[i])) return false;
  return true;
}

IntegrateResult rk4(const OdeSystem& s, double t0, double t1, double* x, const IntegratorOptions& o,
                    const std::function<bool(double, const double*)>& obs) {
  IntegrateResult r;
  const int n = s.n;
  std::vector<double> k1(n), k2(n), k3(n), k4(n), y(n);
  double t = t0;
  // Compared as a double before the cast: a tiny step's count need not fit a long.
  const double needed = std::max(1.0, std::ceil((t1 - t0) / o.step - 1e-9));
  if (!(needed <= static_cast<double>(o.max_steps))) {
    r.ok = false, r.t = t0, r.out_of_steps = true;
    r.message = "rk4: " + format_number(needed) + " steps of " + format_number(o.step) +
                " s to t = " + format_number(t1) + " s exceed max_steps = " + std::to_string(o.max_steps);
    return r;
  }
  const long nsteps = static_cast<long>(needed);
  const double h = (t1 - t0) / static_cast<double>(nsteps);
  for (long k = 0; k < nsteps; ++k) {
    s.rhs(t, x, k1.data());
    for (int i = 0; i < n; ++i) y[i] = x[i] + 0.5 * h * k1[i];
    s.rhs(t + 0.5 * h, y.data(), k2.data());
    for (int i = 0; i < n; ++i) y[i] = x[i] + 0.5 * h * k2[i];
    s.rhs(t + 0.5 * h, y.data(), k3.data());
    for (int i = 0; i < n; ++i) y[i] = x[i] + h * k3[i];
    s.rhs(t + h, y.data(), k4.data());
    for (int i = 0; i < n; ++i) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    r.rhs_calls += 4;
    t = (k + 1 == nsteps) ? t1 : t0 + (k + 1) * h;
    ++r.steps;
    r.t = t;
    if (!finite(x, n)) {
      r.ok = false, r.message = "rk4: the state became non-finite";
      return r;
    }
    if (!obs(t, x)) return r;
  }
  return r;
}

// Dormand & Prince (1980) 5(4) with FSAL and the standard step-size controller (Hairer, Nørsett &
// Wanner, Solving ODE I, II.4).
IntegrateResult dopri5(const OdeSystem& s, double t0, double t1, double* x, const IntegratorOptions& o,
                       const std::function<bool(double, const double*)>& obs) {
  static constexpr double c2 = 1. / 5, c3 = 3. / 10, c4 = 4. / 5, c5 = 8. / 9;
  static constexpr double a21 = 1. / 5, a31 = 3. / 40, a32 = 9. / 40, a41 = 44. / 45, a42 = -56. / 15, a43 = 32. / 9,
                          a51 = 19372. / 6561, a52 = -25360. / 2187, a53 = 64448. / 6561, a54 = -212. / 729,
                          a61 = 9017. / 3168, a62 = -355. / 33, a63 = 46732. / 5247, a64 = 49. / 176,
                          a65 = -5103. / 18656, a71 = 35. / 384, a73 = 500. / 1113, a74 = 125. / 192,
                          a75 = -2187. / 6784, a76 = 11. / 84;
  static constexpr double e1 = 71. / 57600, e3 = -71. / 16695, e4 = 71. / 1920, e5 = -17253. / 339200, e6 = 22. / 525,
                          e7 = -1. / 40;
  IntegrateResult r;
  const int n = s.n;
  std::vector<double> k1(n), k2(n), k3(n), k4(n), k5(n), k6(n), k7(n), y(n), xn(n);
  double t = t0;
  s.rhs(t, x, k1.data());
  ++r.rhs_calls;
  double h = o.initial_step;
  if (h <= 0) {  // Hairer's starting-step heuristic, simplified
    double d0 = 0, d1 = 0;
    for (int i = 0; i < n; ++i) {
      double sc = o.atol + o.rtol * std::abs(x[i]);
      d0 += (x[i] / sc) * (x[i] / sc);
      d1 += (k1[i] / sc) * (k1[i] / sc);
    }
    d0 = std::sqrt(d0 / n), d1 = std::sqrt(d1 / n);
    h = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  }
  h = std::min(h, t1 - t0);
  double err_prev = 1e-4;
  while (t < t1) {
    if (r.steps + 1 > o.max_steps) {
      r.ok = false, r.t = t, r.out_of_steps = true, r.message = "dopri5: more than max_steps steps";
      return r;
    }
    if (t + h > t1 || t + 1.01 * h >= t1) h = t1 - t;
    for (int i = 0; i < n; ++i) y[i] = x[i] + h * a21 * k1[i];
    s.rhs(t + c2 * h, y.data(), k2.data());
    for (int i = 0; i < n; ++i) y[i] = x[i] + h * (a31 * k1[i] + a32 * k2[i]);
    s.rhs(t + c3 * h, y.data(), k3.data());
    for (int i = 0; i < n; ++i) y[i] = x[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
    s.rhs(t + c4 * h, y.data(), k4.data());
    for (int i = 0; i < n; ++i) y[i] = x[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
    s.rhs(t + c5 * h, y.data(), k5.data());
    for (int i = 0; i < n; ++i) y[i] = x[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
    s.rhs(t + h, y.data(), k6.data());
    for (int i = 0; i < n; ++i)
      xn[i] = x[i] + h * (a71 * k1[i] + a73 * k3[i] + a74 * k4[i] + a75 * k5[i] + a76 * k6[i]);
    s.rhs(t + h, xn.data(), k7.data());
    r.rhs_calls += 6;
    double err = 0;
    for (int i = 0; i < n; ++i) {
      double ei = h * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i]);
      double sc = o.atol + o.rtol * std::max(std::abs(x[i]), std::abs(xn[i]));
      err += (ei / sc) * (ei / sc);
    }
    err = std::sqrt(err / n);
    if (!std::isfinite(err)) {
      if (!finite(xn.data(), n) && h < 1e-14 * std::max(1.0, std::abs(t))) {
        r.ok = false, r.t = t, r.message = "dopri5: the state became non-finite";
        return r;
      }
      h *= 0.1;
      continue;
    }
    if (err <= 1.0) {
      t = (h == t1 - t) ? t1 : t + h;
      std::copy(xn.begin(), xn.end(), x);
      k1.swap(k7);
      ++r.steps;
      r.t = t;
      if (!obs(t, x)) return r;
      // PI controller (β = 0.04).
      double fac = 0.9 * std::pow(err, -0.7 / 5) * std::pow(err_prev, 0.4 / 5);
      err_prev = std::max(err, 1e-4);
      h *= std::clamp(fac, 0.2, 10.0);
    } else {
      h *= std::max(0.2, 0.9 * std::pow(err, -0.2));
    }
    if (h < 1e-14 * std::max(1.0, std::abs(t))) {
      r.ok = false, r.t = t, r.message = "dopri5: step size underflow";
      return r;
    }
  }
  return r;
}

struct CvodeUser {
  const OdeSystem* sys;
  long rhs_calls = 0;
};

int cvode_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
  auto* u = static_cast<CvodeUser*>(user);
  u->sys->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  ++u->rhs_calls;
  return finite(N_VGetArrayPointer(ydot), u->sys->n) ? 0 : 1;  // recoverable: CVODE retries smaller
}

int cvode_jac(sunrealtype t, N_Vector y, N_Vector, SUNMatrix J, void* user, N_Vector, N_Vector, N_Vector) {
  auto* u = static_cast<CvodeUser*>(user);
  const int n = u->sys->n;
  thread_local std::vector<double> rowmajor;
  rowmajor.resize(static_cast<size_t>(n) * n);
  u->sys->jacobian(t, N_VGetArrayPointer(y), rowmajor.data(), nullptr);
  double* col = SUNDenseMatrix_Data(J);  // column-major
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) col[j * n + i] = rowmajor[i * n + j];
  return finite(rowmajor.data(), n * n) ? 0 : 1;
}

IntegrateResult bdf(const OdeSystem& s, double t0, double t1, double* x, const IntegratorOptions& o,
                    const std::function<bool(double, const double*)>& obs) {
  IntegrateResult r;
  if (!s.jacobian) {
    r.ok = false, r.message = "bdf: the system has no Jacobian";
    return r;
  }
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0) {
    r.ok = false, r.message = "bdf: SUNContext_Create failed";
    return r;
  }
  N_Vector y = N_VMake_Serial(s.n, x, ctx);
  SUNMatrix A = SUNDenseMatrix(s.n, s.n, ctx);
  SUNLinearSolver LS = SUNLinSol_Dense(y, A, ctx);
  void* mem = CVodeCreate(CV_BDF, ctx);
  CvodeUser user{&s};
  auto cleanup = [&]() {
    CVodeFree(&mem);
    SUNLinSolFree(LS);
    SUNMatDestroy(A);
    N_VDestroy(y);
    SUNContext_Free(&ctx);
  };
  int flag = CVodeInit(mem, cvode_rhs, t0, y);
  if (flag == 0) flag = CVodeSStolerances(mem, o.rtol, o.atol);
  if (flag == 0) flag = CVodeSetUserData(mem, &user);
  if (flag == 0) flag = CVodeSetLinearSolver(mem, LS, A);
  if (flag == 0) flag = CVodeSetJacFn(mem, cvode_jac);
  if (flag == 0) flag = CVodeSetMaxNumSteps(mem, o.max_steps);
  if (flag == 0) flag = CVodeSetStopTime(mem, t1);
  if (flag == 0)
    flag = CVodeSetErrHandlerFn(
        mem, [](int, const char*, const char*, char*, void*) {}, nullptr);
  if (flag != 0) {
    cleanup();
    r.ok = false, r.message = "bdf: CVODE setup failed (flag " + std::to_string(flag) + ")";
    return r;
  }
  double t = t0;
  r.t = t0;
  while (t < t1) {
    // CVodeSetMaxNumSteps bounds the steps of one CVode call, and each call here takes one step.
    if (r.steps + 1 > o.max_steps) {
      r.ok = false, r.out_of_steps = true, r.message = "bdf: more than max_steps steps";
      break;
    }
    flag = CVode(mem, t1, y, &t, CV_ONE_STEP);
    if (flag < 0) {
      r.ok = false;
      r.message = std::string("bdf: CVODE stopped: ") + CVodeGetReturnFlagName(flag);
      break;
    }
    ++r.steps;
    r.t = t;
    if (!finite(x, s.n)) {
      r.ok = false, r.message = "bdf: the state became non-finite";
      break;
    }
    if (!obs(t, x)) break;
  }
  r.rhs_calls = user.rhs_calls;
  cleanup();
  return r;
}

// LU factorization with partial pivoting of a small dense n×n matrix stored column-major, in place
// (L unit lower, U upper, the reciprocals of U's diagonal in dinv); false if a pivot is zero or not
// finite. Plain loops, column-oriented so that every inner loop runs down a contiguous column, and
// the substitutions are axpy updates (no division, and no reload of a just-stored scalar in their
// dependency chains): at n ≈ 10 that is several times faster than a general library routine.
template <int N>
bool lu_factor(int n_runtime, double* A, int* piv, double* dinv) {
  const int n = N > 0 ? N : n_runtime;
  for (int k = 0; k < n; ++k) {
    double* Ak = A + static_cast<size_t>(k) * n;  // column k
    int p = k;
    double best = std::abs(Ak[k]);
    for (int i = k + 1; i < n; ++i)
      if (std::abs(Ak[i]) > best) best = std::abs(Ak[i]), p = i;
    piv[k] = p;
    if (!(best > 0) || !std::isfinite(best)) return false;
    if (p != k)
      for (int j = 0; j < n; ++j) std::swap(A[static_cast<size_t>(j) * n + k], A[static_cast<size_t>(j) * n + p]);
    const double inv = dinv[k] = 1.0 / Ak[k];
    for (int i = k + 1; i < n; ++i) Ak[i] *= inv;
    for (int j = k + 1; j < n; ++j) {
      double* Aj = A + static_cast<size_t>(j) * n;
      const double u = Aj[k];
      for (int i = k + 1; i < n; ++i) Aj[i] -= Ak[i] * u;
    }
  }
  return true;
}

template <int N>
void lu_solve(int n_runtime, const double* LU, const int* piv, const double* dinv, double* b) {
  const int n = N > 0 ? N : n_runtime;
  for (int k = 0; k < n; ++k) std::swap(b[k], b[piv[k]]);
  for (int j = 0; j < n; ++j) {
    const double* Lj = LU + static_cast<size_t>(j) * n;
    const double bj = b[j];
    for (int i = j + 1; i < n; ++i) b[i] -= Lj[i] * bj;
  }
  for (int j = n - 1; j >= 0; --j) {
    const double* Uj = LU + static_cast<size_t>(j) * n;
    const double bj = b[j] *= dinv[j];
    for (int i = 0; i < j; ++i) b[i] -= Uj[i] * bj;
  }
}

// The same for a size known at compile time, fully unrolled so that b stays in registers (the
// substitutions are chains of dependent updates; through memory each link costs a store-to-load
// round trip).
template <int N>
void lu_solve_fixed(const double* LU, const int* piv, const double* dinv, double* b_io) {
  double b[N];
#pragma GCC unroll 16
  for (int k = 0; k < N; ++k) b[k] = b_io[k];
  for (int k = 0; k < N; ++k) std::swap(b[k], b[piv[k]]);
#pragma GCC unroll 16
  for (int j = 0; j < N; ++j) {
#pragma GCC unroll 16
    for (int i = j + 1; i < N; ++i) b[i] -= LU[j * N + i] * b[j];
  }
#pragma GCC unroll 16
  for (int j = N - 1; j >= 0; --j) {
    b[j] *= dinv[j];
#pragma GCC unroll 16
    for (int i = 0; i < j; ++i) b[i] -= LU[j * N + i] * b[j];
  }
#pragma GCC unroll 16
  for (int k = 0; k < N; ++k) b_io[k] = b[k];
}

// RODAS, the stiffly accurate, L-stable Rosenbrock method of order 4(3) with 6 stages of Hairer &
// Wanner (Solving ODE II, 2nd ed., §VI.4; their rodas.f, method 1), in the form with the stage
// increments K_i as unknowns (as in KPP, Sandu et al., Atmos. Environ. 31, 1997):
//   (I/(hγ) − J) K_i = f(t + α_i h, x + Σ_j a_ij K_j) + Σ_j (c_ij/h) K_j + h γ_i ∂f/∂t,
//   x_new = x + Σ m_i K_i,  error estimate K_6.
// One Jacobian (with ∂f/∂t) and one LU per step, no Newton iteration.
// N > 0: the state size fixed at compile time (loops of known length; the plants have 10 or 8 states).
template <int N>
IntegrateResult rodas_impl(const OdeSystem& s, double t0, double t1, double* x, const IntegratorOptions& o,
                           const std::function<bool(double, const double*)>& obs) {
  static constexpr double gamma = 0.25;
  static constexpr double alpha[6] = {0.0, 0.386, 0.21, 0.63, 1.0, 1.0};
  static constexpr double gam[6] = {0.25, -0.1043, 0.1035, -0.3620000000000023e-01, 0.0, 0.0};
  static constexpr double a[15] = {0.1544e+01,
                                   0.9466785280815826e+00,
                                   0.2557011698983284e+00,
                                   0.3314825187068521e+01,
                                   0.2896124015972201e+01,
                                   0.9986419139977817e+00,
                                   0.1221224509226641e+01,
                                   0.6019134481288629e+01,
                                   0.1253708332932087e+02,
                                   -0.6878860361058950e+00,
                                   0.1221224509226641e+01,
                                   0.6019134481288629e+01,
                                   0.1253708332932087e+02,
                                   -0.6878860361058950e+00,
                                   1.0};
  static constexpr double c[15] = {-0.56688e+01,
                                   -0.2430093356833875e+01,
                                   -0.2063599157091915e+00,
                                   -0.1073529058151375e+00,
                                   -0.9594562251023355e+01,
                                   -0.2047028614809616e+02,
                                   0.7496443313967647e+01,
                                   -0.1024680431464352e+02,
                                   -0.3399990352819905e+02,
                                   0.1170890893206160e+02,
                                   0.8083246795921522e+01,
                                   -0.7981132988064893e+01,
                                   -0.3152159432874371e+02,
                                   0.1631930543123136e+02,
                                   -0.6058818238834054e+01};
  static constexpr double m[6] = {
      0.1221224509226641e+01, 0.6019134481288629e+01, 0.1253708332932087e+02, -0.6878860361058950e+00, 1.0, 1.0};
  IntegrateResult r;
  if (!s.jacobian) {
    r.ok = false, r.message = "rodas: the system has no Jacobian";
    return r;
  }
  const int n = N > 0 ? N : s.n;
  std::vector<double> J(static_cast<size_t>(n) * n), G(J.size()), f0(n), ft(n), fs(n), ys(n), yn(n),
      K(6 * static_cast<size_t>(n));
  std::vector<int> piv(n);
  std::vector<double> dinv(n);
  double t = t0;
  s.rhs(t, x, f0.data());
  ++r.rhs_calls;
  double h = o.initial_step;
  if (h <= 0) {  // as dopri5
    double d0 = 0, d1 = 0;
    for (int i = 0; i < n; ++i) {
      const double sc = o.atol + o.rtol * std::abs(x[i]);
      d0 += (x[i] / sc) * (x[i] / sc), d1 += (f0[i] / sc) * (f0[i] / sc);
    }
    d0 = std::sqrt(d0 / n), d1 = std::sqrt(d1 / n);
    h = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  }
  bool fresh = false;  // J, f0, ft belong to (t, x)
  bool rejected = false;
  while (t < t1) {
    if (r.steps + 1 > o.max_steps) {
      r.ok = false, r.t = t, r.out_of_steps = true, r.message = "rodas: more than max_steps steps";
      return r;
    }
    if (t + h > t1 || t + 1.01 * h >= t1) h = t1 - t;
    if (!fresh) {
      if (r.steps > 0) s.rhs(t, x, f0.data()), ++r.rhs_calls;
      s.jacobian(t, x, J.data(), ft.data());
      fresh = true;
    }
    for (int i = 0; i < n; ++i)  // G = I/(hγ) − J, column-major (J is row-major)
      for (int j = 0; j < n; ++j) G[static_cast<size_t>(j) * n + i] = -J[static_cast<size_t>(i) * n + j];
    for (int i = 0; i < n; ++i) G[static_cast<size_t>(i) * n + i] += 1.0 / (h * gamma);
    if (!lu_factor<N>(n, G.data(), piv.data(), dinv.data())) {
      h *= 0.5;  // I/(hγ) − J singular: a smaller step moves away from the eigenvalue
      rejected = true;
      if (h < 1e-14 * std::max(1.0, std::abs(t))) {
        r.ok = false, r.t = t, r.message = "rodas: I/(hγ) − J is singular (or the Jacobian is not finite)";
        return r;
      }
      continue;
    }
    for (int i = 0; i < 6; ++i) {
      double* Ki = K.data() + static_cast<size_t>(i) * n;
      if (i == 0) {
        std::copy(f0.begin(), f0.end(), fs.begin());
      } else {
        for (int e = 0; e < n; ++e) {
          double v = x[e];
          for (int j = 0; j < i; ++j) v += a[i * (i - 1) / 2 + j] * K[static_cast<size_t>(j) * n + e];
          ys[e] = v;
        }
        s.rhs(t + alpha[i] * h, ys.data(), fs.data());
        ++r.rhs_calls;
      }
      for (int e = 0; e < n; ++e) {
        double v = fs[e] + h * gam[i] * ft[e];
        for (int j = 0; j < i; ++j) v += (c[i * (i - 1) / 2 + j] / h) * K[static_cast<size_t>(j) * n + e];
        Ki[e] = v;
      }
      if constexpr (N > 0) {
        lu_solve_fixed<N>(G.data(), piv.data(), dinv.data(), Ki);
      } else {
        lu_solve<N>(n, G.data(), piv.data(), dinv.data(), Ki);
      }
    }
    double err = 0;
    for (int e = 0; e < n; ++e) {
      double v = x[e];
      for (int i = 0; i < 6; ++i) v += m[i] * K[static_cast<size_t>(i) * n + e];
      yn[e] = v;
      const double sc = o.atol + o.rtol * std::max(std::abs(x[e]), std::abs(v));
      const double ee = K[5 * static_cast<size_t>(n) + e] / sc;
      err += ee * ee;
    }
    err = std::sqrt(err / n);
    if (!std::isfinite(err)) {
      h *= 0.1;
      rejected = true;
      if (h < 1e-14 * std::max(1.0, std::abs(t))) {
        r.ok = false, r.t = t, r.message = "rodas: the state became non-finite";
        return r;
      }
      continue;
    }
    const double fac = 0.9 * std::pow(std::max(err, 1e-10), -0.25);
    if (err <= 1.0) {
      t = (h == t1 - t) ? t1 : t + h;
      std::copy(yn.begin(), yn.end(), x);
      fresh = false;
      ++r.steps;
      r.t = t;
      if (!obs(t, x)) return r;
      h *= std::clamp(fac, 0.2, rejected ? 1.0 : 6.0);
      rejected = false;
    } else {
      h *= std::max(0.2, fac);
      rejected = true;
    }
    if (h < 1e-14 * std::max(1.0, std::abs(t))) {
      r.ok = false, r.t = t, r.message = "rodas: step size underflow";
      return r;
    }
  }
  return r;
}

IntegrateResult rodas(const OdeSystem& s, double t0, double t1, double* x, const IntegratorOptions& o,
                      const std::function<bool(double, const double*)>& obs) {
  switch (s.n) {
    case 10:
      return rodas_impl<10>(s, t0, t1, x, o, obs);
    case 8:
      return rodas_impl<8>(s, t0, t1, x, o, obs);
    default:
      return rodas_impl<0>(s, t0, t1, x, o, obs);
  }
}

}  // namespace

IntegrateResult integrate(const OdeSystem& sys, double t0, double t1, double* x, const IntegratorOptions& o,
                          const std::function<bool(double, const double*)>& obs) {
  if (!(t1 > t0)) {
    IntegrateResult r;
    r.t = t0;
    return r;
  }
  switch (o.kind) {
    case IntegratorKind::rk4:
      return rk4(sys, t0, t1, x, o, obs);
    case IntegratorKind::dopri5:
      return dopri5(sys, t0, t1, x, o, obs);
    case IntegratorKind::bdf:
      return bdf(sys, t0, t1, x, o, obs);
    case IntegratorKind::rodas:
      return rodas(sys, t0, t1, x, o, obs);
  }
  return {};
}

}  // namespace bipedlqr
