// Integrators for x' = f(t, x) over one smooth stretch [t0, t1]: fixed-step RK4, adaptive
// Dormand–Prince 5(4) (the method of MATLAB's ode45) with error control, and, for the stiff closed
// loops of small γ, CVODE's variable-order BDF (SUNDIALS) and RODAS, an L-stable Rosenbrock method of
// order 4(3) (Hairer & Wanner, Solving ODE II, §VI.4), both with the caller's analytic Jacobian.
// RODAS restarts at no cost (one step, no history), so it suits a loop cut at every step instant;
// bench/simulate compares them at equal final-state accuracy.
// Failures (a non-finite state, too many steps, CVODE's own errors) come back as a status with a
// message, never as an exception from inside the stepping loop.
#pragma once

#include <functional>
#include <string>
#include <string_view>

namespace bipedlqr {

enum class IntegratorKind { rk4, dopri5, bdf, rodas };
/// "rk4", "dopri5", "bdf", "rodas".
const char* to_string(IntegratorKind kind);
/// The inverse of to_string; throws InvalidArgument naming `what` (e.g. the option) otherwise.
IntegratorKind parse_integrator(std::string_view name, std::string_view what = "integrator");

struct OdeSystem {
  int n = 0;
  /// f(t, x) into dx (n values).
  std::function<void(double t, const double* x, double* dx)> rhs;
  /// ∂f/∂x, row-major n×n into J, and ∂f/∂t into dfdt (n values) unless dfdt is null. Required by
  /// bdf (which passes dfdt = null) and rodas; unused otherwise.
  std::function<void(double t, const double* x, double* J, double* dfdt)> jacobian;
};

struct IntegratorOptions {
  IntegratorKind kind = IntegratorKind::rodas;  // see README, "Runtime notes"
  double rtol = 1e-6;                           ///< dopri5, bdf, rodas: relative tolerance
  double atol = 1e-8;                           ///< dopri5, bdf, rodas: absolute tolerance (rad, rad/s)
  double step = 1e-4;                           ///< rk4: step (the last step of a stretch is shortened), s
  double initial_step = 0;                      ///< dopri5, rodas: first step; 0 chooses one
  long max_steps = 2'000'000;                   ///< accepted steps per call of integrate() (rk4: refused up front)
};

struct IntegrateResult {
  bool ok = true;
  double t = 0;    ///< time reached
  long steps = 0;  ///< accepted steps
  long rhs_calls = 0;
  std::string message;        ///< why it stopped early
  bool out_of_steps = false;  ///< it stopped because it would need more than max_steps steps
};

/// Integrates x from t0 to t1 in place. observer(t, x) is called after every accepted step (the last
/// at t1); returning false stops the integration there (ok stays true, t is that time).
IntegrateResult integrate(const OdeSystem& sys, double t0, double t1, double* x, const IntegratorOptions& options,
                          const std::function<bool(double, const double*)>& observer);

}  // namespace bipedlqr
