#include "runtime/gait_design/limping_gait.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>

#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "runtime/gait_design/gait_design.h"
#include "runtime/walk/impact.h"

namespace bipedlqr::gait_design {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

int index_of(const Variant& v, const std::string& name) {
  for (int i = 0; i < v.num_q; ++i)
    if (name == v.coordinate_names[i]) return i;
  throw InvalidArgument("limping gait: " + name + " is not a coordinate of " + v.name);
}

// The same polynomial at degree `to` (degree elevation is exact):
// β_i = (i/(m+1)) α_{i−1} + (1 − i/(m+1)) α_i, one degree at a time.
VectorXd elevate(VectorXd a, int to) {
  for (int m = static_cast<int>(a.size()) - 1; m < to; ++m) {
    VectorXd b(m + 2);
    b[0] = a[0], b[m + 1] = a[m];
    for (int i = 1; i <= m; ++i) {
      const double w = static_cast<double>(i) / (m + 1);
      b[i] = w * a[i - 1] + (1 - w) * a[i];
    }
    a = std::move(b);
  }
  return a;
}

}  // namespace

void zero_dynamics_state(const Variant& v, const std::vector<gait::BezierPath>& paths, int p, double t, double qp,
                         double qdp, VectorXd& q, VectorXd& qd, VectorXd& qdd, MatrixXd& D, VectorXd& b) {
  const int n = v.num_q;
  for (int j = 0; j < n; ++j) {
    if (j == p) continue;
    const gait::BezierPath& path = paths[static_cast<std::size_t>(j)];
    q[j] = path.position(t), qd[j] = path.velocity(t), qdd[j] = path.acceleration(t);
  }
  q[p] = qp, qd[p] = qdp;
  // The kernels write D row-major; it is symmetric.
  v.mass_matrix(q.data(), nullptr, D.data());
  v.bias(q.data(), qd.data(), nullptr, b.data());
  double s = b[p];
  for (int j = 0; j < n; ++j)
    if (j != p) s += D(p, j) * qdd[j];
  qdd[p] = -s / D(p, p);
}

LimpingGaitProblem::LimpingGaitProblem(GaitDesignOptions options) : options_(std::move(options)) {
  if (options_.free_joint.empty()) throw InvalidArgument("gait design: a limping gait needs --free <joint>");
  validate(options_);
  phases_[0] = std::make_unique<GaitProblem>(options_);
  GaitDesignOptions b = options_;
  b.phase = phases_[0]->variant().touchdown_phase;
  phases_[1] = std::make_unique<GaitProblem>(b);
  n_ = phases_[0]->variant().num_q;
  for (int k = 0; k < 2; ++k) passive_[static_cast<std::size_t>(k)] = index_of(phase(k).variant(), options_.free_joint);
  b_from_a_.resize(static_cast<std::size_t>(n_));
  for (int i = 0; i < n_; ++i)
    b_from_a_[static_cast<std::size_t>(i)] =
        index_of(phase(0).variant(), gait::mirror_joint_name(phase(1).variant().coordinate_names[i]));
}

int LimpingGaitProblem::num_variables() const {
  const int m = options_.degree;
  return (n_ - 1) * (m + 1) + 2 + (n_ - 1) * (m - 1);
}

void LimpingGaitProblem::integrate(int k, const MatrixXd& alpha, double qp0, double qdp0, MatrixXd& Q, MatrixXd& QD,
                                   MatrixXd& QDD) const {
  const Variant& v = phase(k).variant();
  const int p = passive_index(k), N = options_.samples, m = options_.degree;
  const double T = options_.duration, h = T / (N * kSubsteps);
  std::vector<gait::BezierPath> paths(static_cast<std::size_t>(n_));
  for (int j = 0; j < n_; ++j) {
    if (j == p) continue;
    const VectorXd a = alpha.row(j).transpose();
    paths[static_cast<std::size_t>(j)] = gait::make_bezier_path(a.data(), m + 1, T);
  }
  VectorXd q(n_), qd(n_), qdd(n_), b(n_);
  MatrixXd D(n_, n_);
  // The state at t with the passive joint at (qp, qdp); returns q̈_p by the zero dynamics.
  auto state = [&](double t, double qp, double qdp) {
    zero_dynamics_state(v, paths, p, t, qp, qdp, q, qd, qdd, D, b);
    return qdd[p];
  };
  Q.resize(N + 1, n_), QD.resize(N + 1, n_), QDD.resize(N + 1, n_);
  double y0 = qp0, y1 = qdp0, t = 0;
  auto record = [&](int row) {
    state(row * (T / N), y0, y1);
    Q.row(row) = q.transpose(), QD.row(row) = qd.transpose(), QDD.row(row) = qdd.transpose();
  };
  record(0);
  for (int interval = 0; interval < N; ++interval) {
    for (int sub = 0; sub < kSubsteps; ++sub) {
      t = (interval * kSubsteps + sub) * h;
      const double k1v = y1, k1a = state(t, y0, y1);
      const double k2v = y1 + 0.5 * h * k1a, k2a = state(t + 0.5 * h, y0 + 0.5 * h * k1v, k2v);
      const double k3v = y1 + 0.5 * h * k2a, k3a = state(t + 0.5 * h, y0 + 0.5 * h * k2v, k3v);
      const double k4v = y1 + h * k3a, k4a = state(t + h, y0 + h * k3v, k4v);
      y0 += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
      y1 += h / 6 * (k1a + 2 * k2a + 2 * k3a + k4a);
    }
    record(interval + 1);
  }
}

LimpingGaitProblem::Motion LimpingGaitProblem::motion(const VectorXd& x) const {
  if (x.size() != num_variables() || !x.allFinite())
    throw InvalidArgument("LimpingGaitProblem: x must hold " + std::to_string(num_variables()) + " finite values");
  const int m = options_.degree;
  const double T = options_.duration;
  Motion mo;
  int c = 0;
  // Phase A: every actuated row whole, then the passive state at the start.
  MatrixXd& a = mo.alpha[0];
  a = MatrixXd::Zero(n_, m + 1);
  for (int j = 0; j < n_; ++j) {
    if (j == passive_index(0)) continue;
    for (int i = 0; i <= m; ++i) a(j, i) = x[c++];
  }
  const double qp0 = x[c++], qdp0 = x[c++];
  integrate(0, a, qp0, qdp0, mo.q[0], mo.qd[0], mo.qdd[0]);
  // Phase B from the impact at A's end.
  const ImpactResult impact = impact_map(phase(0).variant(), mo.q[0].row(options_.samples).transpose(),
                                         mo.qd[0].row(options_.samples).transpose());
  MatrixXd& bb = mo.alpha[1];
  bb = MatrixXd::Zero(n_, m + 1);
  for (int j = 0; j < n_; ++j) {
    if (j == passive_index(1)) continue;
    bb(j, 0) = impact.q_plus[j];
    bb(j, 1) = impact.q_plus[j] + (T / m) * impact.qd_plus[j];
    for (int i = 2; i <= m; ++i) bb(j, i) = x[c++];
  }
  const int pb = passive_index(1);
  integrate(1, bb, impact.q_plus[pb], impact.qd_plus[pb], mo.q[1], mo.qd[1], mo.qdd[1]);
  return mo;
}

GaitProblem::Evaluation LimpingGaitProblem::evaluate(const VectorXd& x) const {
  const Motion mo = motion(x);
  GaitProblem::Evaluation e;
  e.inequalities.resize(num_inequalities());
  e.equalities.resize(num_equalities());
  std::array<GaitMargins, 2> g;
  std::array<ImpactResult, 2> impact;
  std::array<Eigen::Vector2d, 2> landing;
  double cost = 0;
  for (int k = 0; k < 2; ++k)
    cost += phase(k).phase_constraints(
        mo.q[static_cast<std::size_t>(k)], mo.qd[static_cast<std::size_t>(k)], mo.qdd[static_cast<std::size_t>(k)],
        e.inequalities.data() + (k == 0 ? 0 : phase(0).num_inequalities()), g[static_cast<std::size_t>(k)],
        &impact[static_cast<std::size_t>(k)], &landing[static_cast<std::size_t>(k)]);
  int c = 0;
  for (int k = 0; k < 2; ++k) {
    e.equalities[c++] = (landing[static_cast<std::size_t>(k)].x() - options_.step_length) / 0.01;
    e.equalities[c++] = landing[static_cast<std::size_t>(k)].y() / 0.01;
  }
  // Periodic over the cycle: the impact at B's end (in A's coordinates) is A's start.
  double periodicity = 0;
  for (int i = 0; i < n_; ++i) {
    const double dq = mo.q[0](0, i) - impact[1].q_plus[i], dqd = mo.qd[0](0, i) - impact[1].qd_plus[i];
    e.equalities[c++] = dq, e.equalities[c++] = dqd;
    periodicity = std::max({periodicity, std::abs(dq), std::abs(dqd)});
  }
  // The margins of the cycle: the worse of the two steps.
  GaitMargins& m = e.margins;
  m = g[0];
  const GaitMargins& o = g[1];
  m.min_clearance_m = std::min(m.min_clearance_m, o.min_clearance_m);
  m.min_normal_force_n = std::min(m.min_normal_force_n, o.min_normal_force_n);
  m.max_friction_ratio = std::max(m.max_friction_ratio, o.max_friction_ratio);
  m.max_torque_ratio = std::max(m.max_torque_ratio, o.max_torque_ratio);
  m.peak_torque_nm = std::max(m.peak_torque_nm, o.peak_torque_nm);
  m.landing_velocity_m_s = std::max(m.landing_velocity_m_s, o.landing_velocity_m_s);
  m.touchdown_error_m = std::max(m.touchdown_error_m, o.touchdown_error_m);
  m.liftoff_velocity_m_s = std::min(m.liftoff_velocity_m_s, o.liftoff_velocity_m_s);
  m.min_swing_height_m = std::min(m.min_swing_height_m, o.min_swing_height_m);
  m.min_body_height_m = std::min(m.min_body_height_m, o.min_body_height_m);
  m.min_hip_height_m = std::min(m.min_hip_height_m, o.min_hip_height_m);
  m.max_trunk_tilt_rad = std::max(m.max_trunk_tilt_rad, o.max_trunk_tilt_rad);
  m.periodicity_error = periodicity;
  m.cost = cost;
  e.objective = cost / cost_scale();
  return e;
}

void LimpingGaitProblem::gradients(const VectorXd& x, VectorXd& objective_gradient, MatrixXd& inequality_jacobian,
                                   MatrixXd& equality_jacobian, double step) const {
  central_differences(*this, x, objective_gradient, inequality_jacobian, equality_jacobian, step);
}

gait::GaitConditions LimpingGaitProblem::conditions(const VectorXd& x, int k, double* fit_error) const {
  const Motion mo = motion(x);
  // Every row at the highest degree: the actuated ones elevated (exactly), the passive one fitted.
  const int m = gait::kMaxBezierDegree, N = options_.samples, p = passive_index(k);
  MatrixXd alpha(n_, m + 1);
  for (int j = 0; j < n_; ++j)
    alpha.row(j) = elevate(mo.alpha[static_cast<std::size_t>(k)].row(j).transpose(), m).transpose();
  // The passive row: a least-squares Bézier fit to its motion at the instants.
  MatrixXd B(N + 1, m + 1);
  for (int r = 0; r <= N; ++r) {
    const double s = static_cast<double>(r) / N;
    for (int i = 0; i <= m; ++i) {
      double binomial = 1;
      for (int l = 1; l <= i; ++l) binomial = binomial * (m - i + l) / l;
      B(r, i) = binomial * std::pow(s, i) * std::pow(1 - s, m - i);
    }
  }
  const VectorXd samples = mo.q[static_cast<std::size_t>(k)].col(p);
  const VectorXd fit = B.colPivHouseholderQr().solve(samples);
  alpha.row(p) = fit.transpose();
  if (fit_error) *fit_error = (B * fit - samples).cwiseAbs().maxCoeff();
  const Variant& v = phase(k).variant();
  return gait::bezier_conditions(std::vector<std::string>(v.coordinate_names, v.coordinate_names + n_), alpha,
                                 options_.duration);
}

VectorXd LimpingGaitProblem::initial_guess() const {
  if (guess_) return *guess_;
  // The fully actuated design, then the passive joint let go from its motion there.
  GaitDesignOptions full = options_;
  full.free_joint.clear();
  full.starts = 1;
  const GaitDesignResult r = design_gait(full);
  const MatrixXd& a = r.conditions.bezier;  // phase A's coordinates
  const int m = options_.degree;
  const double T = options_.duration;
  VectorXd x(num_variables());
  int c = 0;
  for (int j = 0; j < n_; ++j) {
    if (j == passive_index(0)) continue;
    for (int i = 0; i <= m; ++i) x[c++] = a(j, i);
  }
  const int p = passive_index(0);
  x[c++] = a(p, 0);
  x[c++] = m * (a(p, 1) - a(p, 0)) / T;
  for (int j = 0; j < n_; ++j) {
    if (j == passive_index(1)) continue;
    for (int i = 2; i <= m; ++i) x[c++] = a(b_from_a_[static_cast<std::size_t>(j)], i);
  }
  guess_ = x;
  return x;
}

VectorXd LimpingGaitProblem::perturbed_guess(std::mt19937_64& rng, double spread) const {
  std::normal_distribution<double> noise(0.0, spread);
  VectorXd x = initial_guess();
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += noise(rng);
  return x;
}

}  // namespace bipedlqr::gait_design
