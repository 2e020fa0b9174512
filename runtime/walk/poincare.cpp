#include "runtime/walk/poincare.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/gait/gait.h"

namespace bipedlqr {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

// The map's evaluation failed: the steps from this state do not make a walk.
struct MapUndefined {
  std::string why;
};

}  // namespace

PoincareResult analyze_poincare(const WalkSpec& spec, const VectorXd& x_start, const PoincareOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  if (o.max_iterations < 1) throw InvalidArgument("analyze_poincare: max_iterations must be at least 1");
  for (double v : {o.tolerance, o.fd_step, o.rtol, o.atol})
    if (!(v > 0) || !std::isfinite(v))
      throw InvalidArgument(
          "analyze_poincare: the tolerance, finite-difference step and integrator tolerances must be "
          "finite and > 0 (got " +
          format_number(v) + ")");
  WalkSpec tight = spec;
  IntegratorOptions& io = tight.step.integrator;
  io.rtol = std::min(io.rtol, o.rtol), io.atol = std::min(io.atol, o.atol);
  Walker walker(tight);
  const Model& m = find_model(spec.step.model);
  // The map's steps start past the fault step, so that a fault is there from each step's start.
  const int k0 = 2 * (walker.spec().fault_step + 1);
  const Variant& a = find_variant(m, walker.phase(k0));
  const Variant& b = find_variant(m, walker.phase(k0 + 1));
  const int n = a.num_q, nx = 2 * n;
  if (x_start.size() != nx || !x_start.allFinite())
    throw InvalidArgument("analyze_poincare: the start state needs " + std::to_string(nx) + " finite values");

  PoincareResult res;
  // One step is the map only when the next step is this one mirrored: not with a gait of two
  // different steps (a limping gait) or a failed joint (stance in one phase, swing in the other).
  bool mirrored = b.num_q == n && !spec.step.next_gait && spec.step.faults.empty();
  for (int i = 0; mirrored && i < n; ++i)
    mirrored = gait::mirror_joint_name(a.coordinate_names[i]) == b.coordinate_names[i];
  res.map_steps = mirrored ? 1 : 2;
  for (int i = 0; i < n; ++i) res.state_names.push_back(std::string("q:") + a.coordinate_names[i]);
  for (int i = 0; i < n; ++i) res.state_names.push_back(std::string("qd:") + a.coordinate_names[i]);

  // P from the pre-impact state of step k0 (phase a).
  auto P = [&](const VectorXd& x) {
    ++res.map_evaluations;
    VectorXd end = x;
    for (int s = 0; s < res.map_steps; ++s) {
      const VectorXd start = walker.transition(k0 + s, end);
      const WalkStep st = walker.run_step(k0 + s + 1, start);
      if (!st.touched_down || st.failure_kind != WalkFailure::none)
        throw MapUndefined{"step " + std::to_string(s + 1) + " of the map (" + st.phase + "): " + st.failure};
      const metrics::Trajectory& tr = st.run.trajectory;
      end = tr.state.row(tr.num_samples() - 1).transpose();
    }
    return end;
  };
  // Newton's steps need a Jacobian only good enough to converge: forward differences from P(x),
  // already known; the multipliers get central ones.
  auto jacobian = [&](const VectorXd& x, const VectorXd* Px) {
    MatrixXd J(nx, nx);
    for (int i = 0; i < nx; ++i) {
      const double h = o.fd_step * std::max(1.0, std::abs(x[i]));
      VectorXd xp = x, xm = x;
      xp[i] += h, xm[i] -= h;
      J.col(i) = Px ? (P(xp) - *Px) / h : (P(xp) - P(xm)) / (2 * h);
    }
    return J;
  };

  VectorXd x = x_start;
  res.residual = std::numeric_limits<double>::quiet_NaN();
  try {
    VectorXd F = P(x) - x;
    res.residual = F.lpNorm<Eigen::Infinity>();
    while (res.residual > o.tolerance && res.iterations < o.max_iterations) {
      ++res.iterations;
      const VectorXd Px = F + x;
      const MatrixXd J = jacobian(x, &Px);
      const VectorXd dx = (J - MatrixXd::Identity(nx, nx)).colPivHouseholderQr().solve(-F);
      // Backtracking: the full step unless it makes the residual worse.
      double lambda = 1;
      VectorXd x_new, F_new;
      for (int back = 0; back < 6; ++back, lambda *= 0.5) {
        x_new = x + lambda * dx;
        F_new = P(x_new) - x_new;
        if (F_new.lpNorm<Eigen::Infinity>() < res.residual) break;
        if (back == 5) break;  // keep the shortest step: the iteration limit ends a search that stalls
      }
      x = x_new, F = F_new;
      res.residual = F.lpNorm<Eigen::Infinity>();
    }
    res.fixed_point_found = res.residual <= o.tolerance;
    if (!res.fixed_point_found)
      res.message = "no fixed point within " + std::to_string(o.max_iterations) +
                    " Newton iterations (‖P(x) − x‖∞ = " + format_number(res.residual, 3) + ")";
    const MatrixXd J = jacobian(x, nullptr);
    const Eigen::EigenSolver<MatrixXd> es(J, false);
    for (int i = 0; i < nx; ++i) res.multipliers.push_back(es.eigenvalues()[i]);
    std::sort(res.multipliers.begin(), res.multipliers.end(),
              [](const std::complex<double>& l, const std::complex<double>& r) {
                return std::abs(l) != std::abs(r) ? std::abs(l) > std::abs(r) : l.imag() > r.imag();
              });
    res.spectral_radius = std::abs(res.multipliers.front());
    res.stable = res.fixed_point_found && res.spectral_radius < 1;
    if (walker.spec().dsp == DoubleSupportMode::reset && res.message.empty())
      res.message = "every step starts on its reference (--dsp reset): the map is constant";
  } catch (const MapUndefined& e) {
    res.message = "the map is undefined near the iterate: " + e.why;
  }
  res.fixed_point = x;
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace bipedlqr
