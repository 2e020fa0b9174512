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

#include "runtime/common/error.h"

namespace bipedlqr {

const char* integrator_name(IntegratorKind k) {
  switch (k) {
    case IntegratorKind::rk4: return "rk4";
    case IntegratorKind::dopri5: return "dopri5";
    case IntegratorKind::bdf: return "bdf";
  }
  return "?";
}

IntegratorKind parse_integrator(const std::string& name) {
  for (auto k : {IntegratorKind::rk4, IntegratorKind::dopri5, IntegratorKind::bdf})
    if (name == integrator_name(k)) return k;
  throw InvalidArgument("integrator '" + name + "' is not one of rk4, dopri5, bdf");
}

namespace {

// The times to land on: the stops strictly inside (t0, t1), in order, then t1.
std::vector<double> landing_points(double t0, double t1, const std::vector<double>& stops) {
  std::vector<double> marks;
  for (double s : stops)
    if (s > t0 && s < t1 && (marks.empty() || s > marks.back())) marks.push_back(s);
  marks.push_back(t1);
  return marks;
}

bool finite(const double* x, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(x[i])) return false;
  return true;
}

IntegrateResult rk4(const OdeSystem& s, double t0, double t1, double* x, const IntegratorOptions& o,
                    const std::function<bool(double, const double*)>& obs, const std::vector<double>& marks) {
  IntegrateResult r;
  const int n = s.n;
  std::vector<double> k1(n), k2(n), k3(n), k4(n), y(n);
  // Each piece between landing points is cut into equal steps no longer than o.step.
  std::vector<long> pieces;
  long total = 0;
  double a = t0;
  for (double b : marks) {
    pieces.push_back(std::max(1L, static_cast<long>(std::ceil((b - a) / o.step - 1e-9))));
    total += pieces.back();
    a = b;
  }
  if (total > o.max_steps) {
    r.ok = false, r.t = t0, r.message = "rk4: " + std::to_string(total) + " steps exceed max_steps";
    return r;
  }
  double t = t0;
  for (size_t p = 0; p < marks.size(); ++p) {
    const double pa = t, pb = marks[p];
    const long nsteps = pieces[p];
    const double h = (pb - pa) / static_cast<double>(nsteps);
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
      t = (k + 1 == nsteps) ? pb : pa + (k + 1) * h;
      ++r.steps;
      r.t = t;
      if (!finite(x, n)) {
        r.ok = false, r.message = "rk4: the state became non-finite";
        return r;
      }
      if (!obs(t, x)) return r;
    }
  }
  return r;
}

// Dormand & Prince (1980) 5(4) with FSAL and the standard step-size controller (Hairer, Nørsett &
// Wanner, Solving ODE I, II.4).
IntegrateResult dopri5(const OdeSystem& s, double t0, double t1, double* x, const IntegratorOptions& o,
                       const std::function<bool(double, const double*)>& obs, const std::vector<double>& marks) {
  static constexpr double c2 = 1. / 5, c3 = 3. / 10, c4 = 4. / 5, c5 = 8. / 9;
  static constexpr double a21 = 1. / 5, a31 = 3. / 40, a32 = 9. / 40, a41 = 44. / 45, a42 = -56. / 15, a43 = 32. / 9,
                          a51 = 19372. / 6561, a52 = -25360. / 2187, a53 = 64448. / 6561, a54 = -212. / 729,
                          a61 = 9017. / 3168, a62 = -355. / 33, a63 = 46732. / 5247, a64 = 49. / 176,
                          a65 = -5103. / 18656, a71 = 35. / 384, a73 = 500. / 1113, a74 = 125. / 192,
                          a75 = -2187. / 6784, a76 = 11. / 84;
  static constexpr double e1 = 71. / 57600, e3 = -71. / 16695, e4 = 71. / 1920, e5 = -17253. / 339200,
                          e6 = 22. / 525, e7 = -1. / 40;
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
  h = std::min(h, marks.front() - t0);
  double err_prev = 1e-4;
  size_t mark = 0;  // the next landing point
  while (t < t1) {
    if (r.steps + 1 > o.max_steps) {
      r.ok = false, r.t = t, r.message = "dopri5: more than max_steps steps";
      return r;
    }
    const double target = marks[mark];
    if (t + h > target || t + 1.01 * h >= target) h = target - t;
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
    for (int i = 0; i < n; ++i) xn[i] = x[i] + h * (a71 * k1[i] + a73 * k3[i] + a74 * k4[i] + a75 * k5[i] + a76 * k6[i]);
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
      if (h == target - t) {
        t = target;
        ++mark;
      } else {
        t += h;
      }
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
  u->sys->jacobian(t, N_VGetArrayPointer(y), rowmajor.data());
  double* col = SUNDenseMatrix_Data(J);  // column-major
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) col[j * n + i] = rowmajor[i * n + j];
  return finite(rowmajor.data(), n * n) ? 0 : 1;
}

IntegrateResult bdf(const OdeSystem& s, double t0, double t1, double* x, const IntegratorOptions& o,
                    const std::function<bool(double, const double*)>& obs, const std::vector<double>& marks) {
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
  if (flag == 0) flag = CVodeSetErrHandlerFn(mem, [](int, const char*, const char*, char*, void*) {}, nullptr);
  // CVODE lands on each stop time exactly (interpolating at it) and carries its history past it.
  if (flag == 0) flag = CVodeSetStopTime(mem, marks.front());
  if (flag != 0) {
    cleanup();
    r.ok = false, r.message = "bdf: CVODE setup failed (flag " + std::to_string(flag) + ")";
    return r;
  }
  double t = t0;
  size_t mark = 0;
  while (t < t1) {
    flag = CVode(mem, marks[mark], y, &t, CV_ONE_STEP);
    if (flag < 0) {
      r.ok = false;
      r.message = std::string("bdf: CVODE stopped: ") + CVodeGetReturnFlagName(flag);
      break;
    }
    if (flag == CV_TSTOP_RETURN || t >= marks[mark]) {
      t = marks[mark];
      if (++mark < marks.size() && CVodeSetStopTime(mem, marks[mark]) != 0) {
        r.ok = false, r.message = "bdf: CVodeSetStopTime failed";
        break;
      }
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

}  // namespace

IntegrateResult integrate(const OdeSystem& sys, double t0, double t1, double* x, const IntegratorOptions& o,
                          const std::function<bool(double, const double*)>& obs, const std::vector<double>& stops) {
  if (!(t1 > t0)) {
    IntegrateResult r;
    r.t = t0;
    return r;
  }
  const std::vector<double> marks = landing_points(t0, t1, stops);
  switch (o.kind) {
    case IntegratorKind::rk4: return rk4(sys, t0, t1, x, o, obs, marks);
    case IntegratorKind::dopri5: return dopri5(sys, t0, t1, x, o, obs, marks);
    case IntegratorKind::bdf: return bdf(sys, t0, t1, x, o, obs, marks);
  }
  return {};
}

}  // namespace bipedlqr
