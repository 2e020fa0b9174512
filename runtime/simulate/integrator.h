// Integrators for x' = f(t, x) over one smooth stretch [t0, t1]: fixed-step RK4, adaptive
// Dormand–Prince 5(4) (the method of MATLAB's ode45) with error control, and CVODE's variable-order
// BDF (SUNDIALS) with the caller's analytic Jacobian, for the stiff closed loops of small γ.
// Failures (a non-finite state, too many steps, CVODE's own errors) come back as a status with a
// message, never as an exception from inside the stepping loop.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace bipedlqr {

enum class IntegratorKind { rk4, dopri5, bdf };
const char* integrator_name(IntegratorKind k);
/// "rk4", "dopri5" or "bdf"; throws InvalidArgument otherwise.
IntegratorKind parse_integrator(const std::string& name);

struct OdeSystem {
  int n = 0;
  /// f(t, x) into dx (n values).
  std::function<void(double t, const double* x, double* dx)> rhs;
  /// ∂f/∂x, row-major n×n (required by bdf, unused otherwise).
  std::function<void(double t, const double* x, double* J)> jacobian;
};

struct IntegratorOptions {
  IntegratorKind kind = IntegratorKind::bdf;
  double rtol = 1e-8;          ///< dopri5, bdf: relative tolerance
  double atol = 1e-10;         ///< dopri5, bdf: absolute tolerance (rad, rad/s)
  double step = 1e-4;          ///< rk4: step (the last step of a stretch is shortened), s
  double initial_step = 0;     ///< dopri5: first step; 0 chooses one
  long max_steps = 2'000'000;  ///< per stretch
};

struct IntegrateResult {
  bool ok = true;
  double t = 0;          ///< time reached
  long steps = 0;        ///< accepted steps
  long rhs_calls = 0;
  std::string message;   ///< why it stopped early
};

/// Integrates x from t0 to t1 in place. observer(t, x) is called after every accepted step (the last
/// at t1); returning false stops the integration there (ok stays true, t is that time).
///
/// `stops` (increasing, strictly inside (t0, t1); others are ignored) are times the integrator lands
/// on exactly — the observer sees each — without restarting: the step size, and for bdf the order
/// and history, carry across. f must be continuous across a stop (a jump in its time derivative,
/// like the kinks of an interpolated reference, is fine: the error control sees it); where f jumps,
/// end the stretch there and call integrate() again instead.
IntegrateResult integrate(const OdeSystem& sys, double t0, double t1, double* x, const IntegratorOptions& options,
                          const std::function<bool(double, const double*)>& observer,
                          const std::vector<double>& stops = {});

}  // namespace bipedlqr
