#include "runtime/gait_design/gait_verification.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "runtime/common/error.h"
#include "runtime/simulate/integrator.h"
#include "runtime/walk/ground_contact.h"
#include "runtime/walk/impact.h"

namespace bipedlqr::gait_design {

using Eigen::VectorXd;

OpenLoopCheck replay_open_loop(const GaitDesignOptions& options, const gait::GaitConditions& conditions, int samples) {
  validate(options);
  if (samples < 4) throw InvalidArgument("replay_open_loop: samples " + std::to_string(samples) + " < 4");
  const Model& model = find_model(options.model);
  const Variant& v = find_variant(model, options.phase);
  const int n = v.num_q;
  const double T = options.duration;
  const std::vector<std::string> coords(v.coordinate_names, v.coordinate_names + n);
  const gait::Gait g(gait::reorder(conditions, coords), T);
  const double gravity = gravity_acceleration(v);
  const std::map<std::string, double> table_limits = model_torque_limits(model);
  std::vector<double> limits(static_cast<std::size_t>(n), 0.0);
  for (int j = 0; j < n; ++j) {
    if (options.torque_limit) {
      limits[static_cast<std::size_t>(j)] = *options.torque_limit;
    } else if (const auto it = table_limits.find(coords[static_cast<std::size_t>(j)]); it != table_limits.end()) {
      limits[static_cast<std::size_t>(j)] = it->second;
    }
  }
  // The feed-forward torque at time t: the inverse dynamics of the gait.
  auto feedforward = [&](double t, double* u) {
    const VectorXd q = g.position(t), qd = g.velocity(t), qdd = g.acceleration(t);
    v.inverse_dynamics(q.data(), qd.data(), qdd.data(), nullptr, u);
  };
  OdeSystem sys;
  sys.n = 2 * n;
  std::vector<double> u(static_cast<std::size_t>(n));
  sys.rhs = [&](double t, const double* x, double* dx) {
    feedforward(t, u.data());
    std::copy(x + n, x + 2 * n, dx);
    v.forward_dynamics(x, x + n, u.data(), nullptr, dx + n);
  };
  IntegratorOptions io;
  io.kind = IntegratorKind::dopri5;
  io.rtol = 1e-11;
  io.atol = 1e-13;
  OpenLoopCheck r;
  r.samples = samples + 1;
  GaitMargins& m = r.margins;
  m.min_clearance_m = std::numeric_limits<double>::infinity();
  m.min_normal_force_n = std::numeric_limits<double>::infinity();
  VectorXd x(2 * n);
  x << g.position(0), g.velocity(0);
  const VectorXd x0 = x;
  std::vector<double> points(2 * static_cast<std::size_t>(v.num_points)), J(2 * static_cast<std::size_t>(n));
  std::vector<double> qdd(static_cast<std::size_t>(n));
  for (int k = 0; k <= samples; ++k) {
    const double t = T * k / samples;
    if (k > 0) {
      const IntegrateResult ir =
          integrate(sys, T * (k - 1) / samples, t, x.data(), io, [](double, const double*) { return true; });
      if (!ir.ok) {
        r.message = "the open-loop run stopped at t = " + std::to_string(ir.t) + " s: " + ir.message;
        return r;
      }
    }
    VectorXd ref(2 * n);
    ref << g.position(t), g.velocity(t);
    r.max_deviation = std::max(r.max_deviation, (x - ref).cwiseAbs().maxCoeff());
    feedforward(t, u.data());
    v.forward_dynamics(x.data(), x.data() + n, u.data(), nullptr, qdd.data());
    const StanceReaction F = stance_reaction(v, x.data(), x.data() + n, qdd.data(), nullptr, gravity);
    m.min_normal_force_n = std::min(m.min_normal_force_n, F.force.y());
    m.max_friction_ratio = std::max(m.max_friction_ratio, F.friction_ratio);
    for (int j = 0; j < n; ++j) {
      const double a = std::abs(u[static_cast<std::size_t>(j)]);
      m.peak_torque_nm = std::max(m.peak_torque_nm, a);
      if (limits[static_cast<std::size_t>(j)] > 0)
        m.max_torque_ratio = std::max(m.max_torque_ratio, a / limits[static_cast<std::size_t>(j)]);
    }
    v.joint_positions(x.data(), nullptr, points.data());
    const double height = points.back(), s = t / T;
    if (k > 0 && k < samples)
      m.min_clearance_m = std::min(m.min_clearance_m, height - 4.0 * options.clearance * s * (1.0 - s));
    if (k == samples) {
      m.touchdown_error_m =
          (Eigen::Vector2d(points[points.size() - 2], height) - Eigen::Vector2d(options.step_length, 0.0)).norm();
      v.swing_foot_jacobian(x.data(), nullptr, J.data());
      double vy = 0;
      for (int i = 0; i < n; ++i) vy += J[static_cast<std::size_t>(n + i)] * x[n + i];
      m.landing_velocity_m_s = vy;
    }
  }
  // Through the impact: the run's end, mapped and mirrored, against the gait's start.
  const ImpactResult impact = impact_map(v, x.head(n), x.tail(n));
  m.impulse = impact.impulse;
  m.liftoff_velocity_m_s = impact.qd_e_plus[n + 1];
  const Variant& other = find_variant(model, v.touchdown_phase);
  for (int i = 0; i < n; ++i) {
    const std::string mirrored = gait::mirror_joint_name(other.coordinate_names[i]);
    const auto j = static_cast<Eigen::Index>(std::find(coords.begin(), coords.end(), mirrored) - coords.begin());
    if (j >= n) throw InvalidArgument("replay_open_loop: the phases' coordinates do not mirror each other");
    m.periodicity_error =
        std::max({m.periodicity_error, std::abs(x0[j] - impact.q_plus[i]), std::abs(x0[n + j] - impact.qd_plus[i])});
  }
  r.completed = true;
  return r;
}

}  // namespace bipedlqr::gait_design
