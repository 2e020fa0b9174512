#include "runtime/gait_design/gait_verification.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/gait_design/limping_gait.h"
#include "runtime/simulate/integrator.h"
#include "runtime/walk/ground_contact.h"
#include "runtime/walk/impact.h"

namespace bipedlqr::gait_design {

using Eigen::VectorXd;

OpenLoopCheck replay_open_loop(const GaitDesignOptions& options, const gait::GaitConditions& conditions, int samples) {
  if (samples < 4) throw InvalidArgument("replay_open_loop: samples " + std::to_string(samples) + " < 4");
  const GaitProblem problem(options);
  const Model& model = find_model(options.model);
  const Variant& v = problem.variant();
  const int n = v.num_q;
  const double T = options.duration;
  const std::vector<std::string> coords(v.coordinate_names, v.coordinate_names + n);
  const gait::Gait g(gait::reorder(conditions, coords), T);
  // The feed-forward torque at time t: the inverse dynamics of the gait.
  VectorXd gq(n), gqd(n), gqdd(n);
  auto feedforward = [&](double t, double* u) {
    g.evaluate(t, gq, gqd, gqdd);
    v.inverse_dynamics(gq.data(), gqd.data(), gqdd.data(), nullptr, u);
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
  m = GaitProblem::empty_margins();
  VectorXd x(2 * n);
  x << g.position(0), g.velocity(0);
  const VectorXd x0 = x;
  VectorXd qdd(n);
  for (int k = 0; k <= samples; ++k) {
    const double t = T * k / samples;
    if (k > 0) {
      const IntegrateResult ir =
          integrate(sys, T * (k - 1) / samples, t, x.data(), io, [](double, const double*) { return true; });
      if (!ir.ok) {
        r.message = "the open-loop run stopped at t = " + format_number(ir.t) + " s: " + ir.message;
        return r;
      }
    }
    VectorXd ref(2 * n);
    ref << g.position(t), g.velocity(t);
    r.max_deviation = std::max(r.max_deviation, (x - ref).cwiseAbs().maxCoeff());
    feedforward(t, u.data());
    v.forward_dynamics(x.data(), x.data() + n, u.data(), nullptr, qdd.data());
    problem.accumulate(x.head(n), x.tail(n), qdd, static_cast<double>(k) / samples, m);
  }
  // The landing, and through the impact: the run's end, mapped and mirrored, against the gait's start.
  std::vector<double> points(2 * static_cast<std::size_t>(v.num_points)), J(2 * static_cast<std::size_t>(n));
  v.joint_positions(x.data(), nullptr, points.data());
  m.touchdown_error_m =
      (Eigen::Vector2d(points[points.size() - 2], points.back()) - Eigen::Vector2d(options.step_length, 0.0)).norm();
  v.swing_foot_jacobian(x.data(), nullptr, J.data());
  m.landing_velocity_m_s = 0;
  for (int i = 0; i < n; ++i) m.landing_velocity_m_s += J[static_cast<std::size_t>(n + i)] * x[n + i];
  const ImpactResult impact = impact_map(v, x.head(n), x.tail(n));
  m.impulse = impact.impulse;
  m.liftoff_velocity_m_s = impact.qd_e_plus[n + 1];
  const Variant& other = find_variant(model, v.touchdown_phase);
  for (int i = 0; i < n; ++i) {
    const std::string mirrored = gait::mirror_joint_name(other.coordinate_names[i]);
    const auto j = static_cast<Eigen::Index>(std::find(coords.begin(), coords.end(), mirrored) - coords.begin());
    m.periodicity_error =
        std::max({m.periodicity_error, std::abs(x0[j] - impact.q_plus[i]), std::abs(x0[n + j] - impact.qd_plus[i])});
  }
  r.completed = true;
  return r;
}

OpenLoopCheck replay_limping(const LimpingGaitProblem& problem, const VectorXd& x, int refine) {
  const GaitDesignOptions& o = problem.options();
  const LimpingGaitProblem::Motion mo = problem.motion(x);
  const Model& model = find_model(o.model);
  const int N = o.samples, M = o.degree;
  const double T = o.duration;
  OpenLoopCheck r;
  r.samples = 2 * (N * refine + 1);
  GaitMargins& m = r.margins;
  m = GaitProblem::empty_margins();
  VectorXd start_a;
  for (int k = 0; k < 2; ++k) {
    const GaitProblem& ph = problem.phase(k);
    const Variant& full = ph.variant();
    const Variant& fv = find_variant(model, std::string(full.name) + "_free_" + o.free_joint);
    const int n = full.num_q, p = problem.passive_index(k);
    std::vector<gait::BezierPath> paths(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) {
      if (j == p) continue;
      const VectorXd a = mo.alpha[static_cast<std::size_t>(k)].row(j).transpose();
      paths[static_cast<std::size_t>(j)] = gait::make_bezier_path(a.data(), M + 1, T);
    }
    // The torques that realize the actuated motion at the run's passive state.
    VectorXd q(n), qd(n), qdd(n), tau(n), b(n);
    Eigen::MatrixXd D(n, n);
    std::vector<double> u(static_cast<std::size_t>(fv.num_u));
    auto drive = [&](double t, const double* xs) {
      zero_dynamics_state(full, paths, p, t, xs[p], xs[n + p], q, qd, qdd, D, b);
      full.inverse_dynamics(q.data(), qd.data(), qdd.data(), nullptr, tau.data());
      for (int i = 0; i < fv.num_u; ++i) u[static_cast<std::size_t>(i)] = tau[fv.input_coordinates[i]];
    };
    OdeSystem sys;
    sys.n = 2 * n;
    sys.rhs = [&](double t, const double* xs, double* dx) {
      drive(t, xs);
      std::copy(xs + n, xs + 2 * n, dx);
      fv.forward_dynamics(xs, xs + n, u.data(), nullptr, dx + n);
    };
    IntegratorOptions io;
    io.kind = IntegratorKind::dopri5;
    io.rtol = 1e-11;
    io.atol = 1e-13;
    VectorXd xs(2 * n);
    xs << mo.q[static_cast<std::size_t>(k)].row(0).transpose(), mo.qd[static_cast<std::size_t>(k)].row(0).transpose();
    if (k == 0) start_a = xs;
    const int fine = N * refine;
    VectorXd acc(n);
    for (int i = 0; i <= fine; ++i) {
      const double t = T * i / fine;
      if (i > 0) {
        const IntegrateResult ir =
            integrate(sys, T * (i - 1) / fine, t, xs.data(), io, [](double, const double*) { return true; });
        if (!ir.ok) {
          r.message = std::string(full.name) + ": the re-simulation stopped at t = " + format_number(ir.t) +
                      " s: " + ir.message;
          return r;
        }
      }
      if (i % refine == 0) {
        const int row = i / refine;
        VectorXd design(2 * n);
        design << mo.q[static_cast<std::size_t>(k)].row(row).transpose(),
            mo.qd[static_cast<std::size_t>(k)].row(row).transpose();
        r.max_deviation = std::max(r.max_deviation, (xs - design).cwiseAbs().maxCoeff());
      }
      drive(t, xs.data());
      fv.forward_dynamics(xs.data(), xs.data() + n, u.data(), nullptr, acc.data());
      ph.accumulate(xs.head(n), xs.tail(n), acc, static_cast<double>(i) / fine, m);
    }
    const ImpactResult impact = impact_map(full, xs.head(n), xs.tail(n));
    // The landing: the slower (less downward) of the two, the larger miss of (L, 0).
    std::vector<double> J(2 * static_cast<std::size_t>(n)), P(2 * static_cast<std::size_t>(full.num_points));
    full.swing_foot_jacobian(xs.data(), nullptr, J.data());
    full.joint_positions(xs.data(), nullptr, P.data());
    double vy = 0;
    for (int j = 0; j < n; ++j) vy += J[static_cast<std::size_t>(n + j)] * xs[n + j];
    m.landing_velocity_m_s = k == 0 ? vy : std::max(m.landing_velocity_m_s, vy);
    m.touchdown_error_m = std::max(
        m.touchdown_error_m, (Eigen::Vector2d(P[P.size() - 2], P.back()) - Eigen::Vector2d(o.step_length, 0)).norm());
    m.impulse = impact.impulse;
    m.liftoff_velocity_m_s =
        k == 0 ? impact.qd_e_plus[n + 1] : std::min(m.liftoff_velocity_m_s, impact.qd_e_plus[n + 1]);
    if (k == 1) {
      for (int i = 0; i < n; ++i)
        m.periodicity_error = std::max({m.periodicity_error, std::abs(start_a[i] - impact.q_plus[i]),
                                        std::abs(start_a[n + i] - impact.qd_plus[i])});
    }
  }
  r.completed = true;
  return r;
}

std::string check_failures(const GaitDesignOptions& o, const GaitProblem& problem, const OpenLoopCheck& c) {
  if (!c.completed) return c.message;
  const GaitMargins& m = c.margins;
  const double rel = kCheckTolerance;
  const double min_normal = o.min_normal_force ? *o.min_normal_force : 0.1 * problem.weight();
  std::string f;
  auto fail = [&](bool bad, const std::string& what) {
    if (bad) f += (f.empty() ? "" : "; ") + what;
  };
  fail(!(c.max_deviation <= 1e-3), "the run leaves the gait by " + format_number(c.max_deviation, 3) + " (rad, rad/s)");
  fail(!(m.min_clearance_m >= -1e-3),
       "the swing foot dips " + format_number(-1e3 * m.min_clearance_m, 3) + " mm below the clearance profile");
  fail(!(m.min_normal_force_n >= min_normal * (1 - rel) - 1e-9),
       "the normal force falls to " + format_number(m.min_normal_force_n, 4) + " N");
  fail(!(m.max_friction_ratio <= o.friction * (1 + rel)),
       "the friction ratio reaches " + format_number(m.max_friction_ratio, 4));
  fail(!(m.max_torque_ratio <= 1 + rel),
       "a torque reaches " + format_number(100 * m.max_torque_ratio, 4) + " % of its limit");
  fail(!(m.min_body_height_m >= -1e-3),
       "a link end goes " + format_number(-1e3 * m.min_body_height_m, 3) + " mm below the ground");
  fail(!(m.max_trunk_tilt_rad <= o.max_trunk_tilt * (1 + rel)),
       "the trunk tilts " + format_number(m.max_trunk_tilt_rad, 4) + " rad");
  fail(!(m.periodicity_error <= 1e-3),
       "the mirrored post-impact state misses the start by " + format_number(m.periodicity_error, 3));
  fail(!(m.landing_velocity_m_s < 0), "the swing foot does not come down at touchdown");
  return f;
}

}  // namespace bipedlqr::gait_design
