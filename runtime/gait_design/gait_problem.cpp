#include "runtime/gait_design/gait_problem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/walk/ground_contact.h"
#include "runtime/walk/impact.h"

namespace bipedlqr::gait_design {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kSmoothPower = 1.0;  // ε of the smoothed max(p, 0), W
constexpr double kCentimetre = 0.01;  // the scale of lengths in the constraints, m
constexpr double kSpeedScale = 0.1;   // of velocities, m/s

void require(bool ok, const std::string& option, const std::string& problem) {
  if (!ok) throw InvalidArgument("gait design: " + option + " " + problem);
}

bool finite_in(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

double smooth_positive(double p) { return 0.5 * (p + std::sqrt(p * p + kSmoothPower * kSmoothPower)); }

}  // namespace

const char* to_string(GaitObjective objective) {
  switch (objective) {
    case GaitObjective::torque:
      return "torque";
    case GaitObjective::energy:
      return "energy";
    case GaitObjective::cot:
      return "cot";
  }
  return "?";
}

GaitObjective parse_gait_objective(std::string_view name, std::string_view what) {
  for (GaitObjective o : {GaitObjective::torque, GaitObjective::energy, GaitObjective::cot})
    if (name == to_string(o)) return o;
  throw InvalidArgument(std::string(what) + ": '" + std::string(name) + "' is not one of torque, energy, cot");
}

const double GaitProblem::kDefaultStep = std::cbrt(std::numeric_limits<double>::epsilon());

double GaitProblem::Evaluation::max_violation() const {
  double v = 0;
  if (inequalities.size() > 0) v = std::max(v, inequalities.maxCoeff());
  if (equalities.size() > 0) v = std::max(v, equalities.cwiseAbs().maxCoeff());
  return v;
}

void validate(const GaitDesignOptions& o) {
  require(finite_in(o.step_length, 1e-6, 10), "--step-length", format_number(o.step_length) + " m must lie in (0, 10]");
  require(finite_in(o.duration, 0.01, 10), "--duration", format_number(o.duration) + " s must lie in [0.01, 10]");
  require(o.degree >= 3 && o.degree <= gait::kMaxBezierDegree, "--degree",
          std::to_string(o.degree) + " must lie in [3, " + std::to_string(gait::kMaxBezierDegree) + "]");
  if (o.torque_limit)
    require(finite_in(*o.torque_limit, 1e-300, 1e9), "--torque-limit",
            format_number(*o.torque_limit) + " N·m must lie in (0, 1e9]");
  require(finite_in(o.friction, 1e-300, 1e6), "--friction", format_number(o.friction) + " must lie in (0, 1e6]");
  if (o.min_normal_force)
    require(finite_in(*o.min_normal_force, 0, 1e9), "--min-normal-force",
            format_number(*o.min_normal_force) + " N must be finite and ≥ 0");
  require(finite_in(o.clearance, 0, 10), "--clearance", format_number(o.clearance) + " m must lie in [0, 10]");
  require(finite_in(o.max_trunk_tilt, 1e-6, 1.5707963267948966), "--max-trunk-tilt",
          format_number(o.max_trunk_tilt) + " rad must lie in (0, π/2]");
  require(finite_in(o.landing_speed, 0, 100), "--landing-speed",
          format_number(o.landing_speed) + " m/s must lie in [0, 100]");
  require(o.samples >= 4 && o.samples <= 2000 && o.samples % 2 == 0, "--samples",
          std::to_string(o.samples) + " must be even and lie in [4, 2000]");
  require(o.starts >= 1 && o.starts <= 1000, "--starts", std::to_string(o.starts) + " must lie in [1, 1000]");
  require(o.max_evaluations >= 1 && o.max_evaluations <= 1000000, "--max-evaluations",
          std::to_string(o.max_evaluations) + " must lie in [1, 10⁶]");
  require(finite_in(o.constraint_tolerance, 1e-14, 1), "constraint tolerance",
          format_number(o.constraint_tolerance) + " must lie in [1e-14, 1]");
  const Model& m = find_model(o.model);
  const Variant& v = find_variant(m, o.phase);
  require(v.kind == VariantKind::full, "--phase",
          std::string(o.phase) + " is a " + bipedlqr::to_string(v.kind) +
              " variant: a gait is designed on a support phase");
  require(v.num_p == 0, "--model", std::string(m.name) + "'s variant " + v.name + " takes run-time parameters");
  require(v.inverse_dynamics && v.joint_positions && v.swing_foot_jacobian && v.com_jacobian && v.total_mass &&
              v.touchdown_phase && v.touchdown_relabel,
          "--model", std::string(m.name) + "'s variant " + v.name + " lacks the walking kernels");
  const Variant& other = find_variant(m, v.touchdown_phase);
  if (!o.free_joint.empty()) {
    for (const Variant* ph : {&v, &other}) {
      const std::vector<std::string> coords(ph->coordinate_names, ph->coordinate_names + ph->num_q);
      require(std::find(coords.begin(), coords.end(), o.free_joint) != coords.end(), "--free",
              "'" + o.free_joint + "' is not a coordinate of " + ph->name +
                  " (a joint of both support phases: not a stance ankle)");
      find_variant(m, std::string(ph->name) + "_free_" + o.free_joint);  // the walk's plant; throws naming it
    }
  }
  require(other.num_q == v.num_q, "--phase", std::string(v.name) + " and " + other.name + " differ in size");
  for (int i = 0; i < other.num_q; ++i) {
    const std::string mirrored = gait::mirror_joint_name(other.coordinate_names[i]);
    bool found = false;
    for (int j = 0; j < v.num_q; ++j) found = found || mirrored == v.coordinate_names[j];
    require(found, "--phase",
            std::string(other.name) + "'s coordinate " + other.coordinate_names[i] + " mirrors to " + mirrored +
                ", which is not a coordinate of " + v.name + ": a designed gait walks the mirror in the other phase");
  }
}

// One sample of the gait: the state, the inverse dynamics, the swing foot and the stance reaction.
struct GaitProblem::Point {
  VectorXd q, qd, qdd, u;
  Eigen::Vector2d foot, foot_velocity;
  StanceReaction reaction;
  std::vector<double> ends;  // link_endpoints: 4 per link
};

GaitProblem::GaitProblem(GaitDesignOptions options) : options_(std::move(options)) {
  validate(options_);
  const Model& m = find_model(options_.model);
  variant_ = &find_variant(m, options_.phase);
  const Variant& v = *variant_;
  const Variant& other = find_variant(m, v.touchdown_phase);
  n_ = v.num_q;
  mirror_of_.resize(static_cast<std::size_t>(n_));
  for (int i = 0; i < n_; ++i) {
    const std::string mirrored = gait::mirror_joint_name(other.coordinate_names[i]);
    for (int j = 0; j < n_; ++j)
      if (mirrored == v.coordinate_names[j]) mirror_of_[static_cast<std::size_t>(i)] = j;
  }
  const std::map<std::string, double> table_limits = model_torque_limits(m);
  limits_.assign(static_cast<std::size_t>(n_), 0.0);
  for (int j = 0; j < n_; ++j) {
    if (options_.torque_limit) {
      limits_[static_cast<std::size_t>(j)] = *options_.torque_limit;
    } else if (const auto it = table_limits.find(v.coordinate_names[j]); it != table_limits.end()) {
      limits_[static_cast<std::size_t>(j)] = it->second;
    }
  }
  mass_ = v.total_mass(nullptr);
  gravity_ = gravity_acceleration(v);
  min_normal_ = options_.min_normal_force ? *options_.min_normal_force : 0.1 * mass_ * gravity_;
  const double w = mass_ * gravity_;
  switch (options_.objective) {
    case GaitObjective::torque:
      cost_scale_ = (0.1 * w) * (0.1 * w) * options_.duration;
      break;
    case GaitObjective::energy:
      cost_scale_ = 0.1 * w;
      break;
    case GaitObjective::cot:
      cost_scale_ = 0.1;
      break;
  }
  const int limited = static_cast<int>(std::count_if(limits_.begin(), limits_.end(), [](double l) { return l > 0; }));
  // The link ends to keep above the ground: all but the feet (the stance foot at the origin, the
  // swing foot under its profile), one per position, told apart at a generic pose.
  {
    VectorXd q(n_);
    for (int i = 0; i < n_; ++i) q[i] = 0.1 + 0.07 * i;
    std::vector<double> E(4 * static_cast<std::size_t>(v.num_links)), P(2 * static_cast<std::size_t>(v.num_points));
    v.link_endpoints(q.data(), nullptr, E.data());
    v.joint_positions(q.data(), nullptr, P.data());
    std::vector<Eigen::Vector2d> seen{Eigen::Vector2d::Zero(), {P[P.size() - 2], P[P.size() - 1]}};
    for (int e = 0; e < 2 * v.num_links; ++e) {
      const Eigen::Vector2d at(E[2 * static_cast<std::size_t>(e)], E[2 * static_cast<std::size_t>(e) + 1]);
      if (std::none_of(seen.begin(), seen.end(), [&](const Eigen::Vector2d& s) { return (s - at).norm() < 1e-9; })) {
        body_ends_.push_back(e);
        seen.push_back(at);
      }
    }
    const std::string trunk = m.trunk_link ? m.trunk_link : "";
    for (int l = 0; l < v.num_links; ++l)
      if (trunk == v.link_names[l]) trunk_ = l;
    if (trunk_ >= 0) {
      const VectorXd home = VectorXd::Zero(n_);
      v.link_endpoints(home.data(), nullptr, E.data());
      min_hip_ = 0.5 * E[4 * static_cast<std::size_t>(trunk_) + 3];
    }
  }
  const int samples = options_.samples + 1;
  const int body = static_cast<int>(body_ends_.size()) + (trunk_ >= 0 ? 3 : 0);
  num_inequalities_ = (options_.samples - 1) + 3 * samples + 2 * limited * samples + body * samples + 1 + 3 + 1;
}

MatrixXd GaitProblem::coefficients(const VectorXd& x) const {
  const int m = options_.degree;
  if (x.size() != num_variables())
    throw InvalidArgument("GaitProblem::coefficients: x has " + std::to_string(x.size()) + " values, expected " +
                          std::to_string(num_variables()));
  if (!x.allFinite()) throw InvalidArgument("GaitProblem::coefficients: x is not finite");
  const double T = options_.duration;
  MatrixXd alpha = MatrixXd::Zero(n_, m + 1);
  for (int j = 0; j < n_; ++j)
    for (int k = 2; k <= m; ++k) alpha(j, k) = x[j * (m - 1) + (k - 2)];
  const VectorXd q_end = alpha.col(m);
  const VectorXd qd_end = m * (alpha.col(m) - alpha.col(m - 1)) / T;
  const ImpactResult impact = impact_map(*variant_, q_end, qd_end);
  VectorXd qd_start(n_);
  for (int i = 0; i < n_; ++i) {
    const int j = mirror_of_[static_cast<std::size_t>(i)];
    alpha(j, 0) = impact.q_plus[i];
    qd_start[j] = impact.qd_plus[i];
  }
  alpha.col(1) = alpha.col(0) + (T / m) * qd_start;
  return alpha;
}

VectorXd GaitProblem::variables(const MatrixXd& alpha) const {
  const int m = options_.degree;
  if (alpha.rows() != n_ || alpha.cols() != m + 1)
    throw InvalidArgument("GaitProblem::variables: the coefficients must be " + std::to_string(n_) + "×" +
                          std::to_string(m + 1));
  VectorXd x(num_variables());
  for (int j = 0; j < n_; ++j)
    for (int k = 2; k <= m; ++k) x[j * (m - 1) + (k - 2)] = alpha(j, k);
  return x;
}

gait::GaitConditions GaitProblem::conditions(const VectorXd& x) const {
  const Variant& v = *variant_;
  return gait::bezier_conditions(std::vector<std::string>(v.coordinate_names, v.coordinate_names + n_), coefficients(x),
                                 options_.duration);
}

void GaitProblem::complete_point(Point& p) const {
  const Variant& v = *variant_;
  p.u.resize(n_);
  v.inverse_dynamics(p.q.data(), p.qd.data(), p.qdd.data(), nullptr, p.u.data());
  std::vector<double> points(2 * static_cast<std::size_t>(v.num_points)), J(2 * static_cast<std::size_t>(n_));
  v.joint_positions(p.q.data(), nullptr, points.data());
  p.foot = {points[points.size() - 2], points[points.size() - 1]};
  v.swing_foot_jacobian(p.q.data(), nullptr, J.data());
  p.foot_velocity.setZero();
  for (int i = 0; i < n_; ++i) {
    p.foot_velocity.x() += J[static_cast<std::size_t>(i)] * p.qd[i];
    p.foot_velocity.y() += J[static_cast<std::size_t>(n_ + i)] * p.qd[i];
  }
  p.reaction = stance_reaction(v, p.q.data(), p.qd.data(), p.qdd.data(), nullptr, gravity_);
  p.ends.resize(4 * static_cast<std::size_t>(v.num_links));
  v.link_endpoints(p.q.data(), nullptr, p.ends.data());
}

void GaitProblem::measure_body(const Point& p, GaitMargins& g) const {
  for (int e : body_ends_)
    g.min_body_height_m = std::min(g.min_body_height_m, p.ends[2 * static_cast<std::size_t>(e) + 1]);
  if (trunk_ < 0) return;
  const double* E = p.ends.data() + 4 * trunk_;
  g.min_hip_height_m = std::min(g.min_hip_height_m, E[3]);
  g.max_trunk_tilt_rad = std::max(g.max_trunk_tilt_rad, std::abs(std::atan2(E[0] - E[2], E[1] - E[3])));
}

double GaitProblem::phase_constraints(const MatrixXd& Q, const MatrixXd& QD, const MatrixXd& QDD, double* out,
                                      GaitMargins& g, ImpactResult* impact_out, Eigen::Vector2d* landing) const {
  const int N = options_.samples;
  if (Q.rows() != N + 1 || Q.cols() != n_ || QD.rows() != N + 1 || QD.cols() != n_ || QDD.rows() != N + 1 ||
      QDD.cols() != n_)
    throw InvalidArgument("GaitProblem::phase_constraints: the motion must be " + std::to_string(N + 1) + "×" +
                          std::to_string(n_));
  const double h = options_.duration / N, w = weight(), mu = options_.friction;
  g = empty_margins();
  int c = 0;
  double integral = 0;
  Point pk;
  for (int k = 0; k <= N; ++k) {
    pk.q = Q.row(k).transpose(), pk.qd = QD.row(k).transpose(), pk.qdd = QDD.row(k).transpose();
    complete_point(pk);
    double integrand = 0;
    for (int j = 0; j < n_; ++j)
      integrand +=
          options_.objective == GaitObjective::torque ? pk.u[j] * pk.u[j] : smooth_positive(pk.u[j] * pk.qd[j]);
    const double simpson = (k == 0 || k == N) ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
    integral += simpson * integrand * h / 3.0;
    // The clearance profile at the interior samples.
    if (k > 0 && k < N) {
      const double s = static_cast<double>(k) / N;
      const double above = pk.foot.y() - 4.0 * options_.clearance * s * (1.0 - s);
      g.min_clearance_m = std::min(g.min_clearance_m, above);
      g.min_swing_height_m = std::min(g.min_swing_height_m, pk.foot.y());
      out[c++] = -above / kCentimetre;
    }
    // The stance foot holds; the torques stay within the limits.
    const Eigen::Vector2d F = pk.reaction.force;
    g.min_normal_force_n = std::min(g.min_normal_force_n, F.y());
    g.max_friction_ratio = std::max(g.max_friction_ratio, pk.reaction.friction_ratio);
    out[c++] = (min_normal_ - F.y()) / w;
    out[c++] = (F.x() - mu * F.y()) / w;
    out[c++] = (-F.x() - mu * F.y()) / w;
    for (int j = 0; j < n_; ++j) {
      g.peak_torque_nm = std::max(g.peak_torque_nm, std::abs(pk.u[j]));
      const double lim = limits_[static_cast<std::size_t>(j)];
      if (lim <= 0) continue;
      g.max_torque_ratio = std::max(g.max_torque_ratio, std::abs(pk.u[j]) / lim);
      out[c++] = pk.u[j] / lim - 1.0;
      out[c++] = -pk.u[j] / lim - 1.0;
    }
    // Clear of the fall criterion.
    measure_body(pk, g);
    for (int e : body_ends_) out[c++] = -pk.ends[2 * static_cast<std::size_t>(e) + 1] / kCentimetre;
    if (trunk_ >= 0) {
      const double* E = pk.ends.data() + 4 * trunk_;
      const double tilt = std::atan2(E[0] - E[2], E[1] - E[3]);
      out[c++] = (min_hip_ - E[3]) / kCentimetre;
      out[c++] = (tilt - options_.max_trunk_tilt) / options_.max_trunk_tilt;
      out[c++] = (-tilt - options_.max_trunk_tilt) / options_.max_trunk_tilt;
    }
  }
  g.cost = options_.objective == GaitObjective::cot ? integral / (w * options_.step_length) : integral;
  // Touchdown (pk is the last instant): where and how the foot lands, and the impact.
  g.landing_velocity_m_s = pk.foot_velocity.y();
  out[c++] = (pk.foot_velocity.y() + options_.landing_speed) / kSpeedScale;
  const ImpactResult impact = impact_map(*variant_, pk.q, pk.qd);
  g.impulse = impact.impulse;
  g.liftoff_velocity_m_s = impact.qd_e_plus[n_ + 1];
  const double impulse_scale = mass_ * 1.0;
  out[c++] = -impact.impulse.y() / impulse_scale;
  out[c++] = (impact.impulse.x() - mu * impact.impulse.y()) / impulse_scale;
  out[c++] = (-impact.impulse.x() - mu * impact.impulse.y()) / impulse_scale;
  out[c++] = -g.liftoff_velocity_m_s / kSpeedScale;
  if (c != num_inequalities_) throw InvalidArgument("GaitProblem::phase_constraints: constraint count mismatch");
  g.touchdown_error_m = (pk.foot - Eigen::Vector2d(options_.step_length, 0.0)).norm();
  if (landing) *landing = pk.foot;
  if (impact_out) *impact_out = impact;
  return g.cost;
}

GaitProblem::Evaluation GaitProblem::evaluate(const VectorXd& x) const {
  const MatrixXd alpha = coefficients(x);
  const int N = options_.samples;
  const double h = options_.duration / N;
  MatrixXd Q(N + 1, n_), QD(N + 1, n_), QDD(N + 1, n_);
  std::vector<gait::BezierPath> paths;
  for (int j = 0; j < n_; ++j) {
    const VectorXd a = alpha.row(j).transpose();
    paths.push_back(gait::make_bezier_path(a.data(), static_cast<int>(a.size()), options_.duration));
  }
  for (int k = 0; k <= N; ++k)
    for (int j = 0; j < n_; ++j) {
      const gait::BezierPath& p = paths[static_cast<std::size_t>(j)];
      Q(k, j) = p.position(k * h), QD(k, j) = p.velocity(k * h), QDD(k, j) = p.acceleration(k * h);
    }
  Evaluation e;
  e.inequalities.resize(num_inequalities_);
  e.equalities.resize(2);
  ImpactResult impact;
  Eigen::Vector2d landing;
  phase_constraints(Q, QD, QDD, e.inequalities.data(), e.margins, &impact, &landing);
  e.objective = e.margins.cost / cost_scale_;
  e.equalities[0] = (landing.x() - options_.step_length) / kCentimetre;
  e.equalities[1] = landing.y() / kCentimetre;
  // The start against the mirrored post-impact state (zero up to rounding by construction).
  for (int i = 0; i < n_; ++i) {
    const int j = mirror_of_[static_cast<std::size_t>(i)];
    e.margins.periodicity_error = std::max(
        {e.margins.periodicity_error, std::abs(Q(0, j) - impact.q_plus[i]), std::abs(QD(0, j) - impact.qd_plus[i])});
  }
  return e;
}

void GaitProblem::gradients(const VectorXd& x, VectorXd& objective_gradient, MatrixXd& inequality_jacobian,
                            MatrixXd& equality_jacobian, double step) const {
  central_differences(*this, x, objective_gradient, inequality_jacobian, equality_jacobian, step);
}

GaitMargins GaitProblem::empty_margins() {
  GaitMargins g;
  g.min_clearance_m = g.min_normal_force_n = g.min_swing_height_m = std::numeric_limits<double>::infinity();
  g.min_body_height_m = g.min_hip_height_m = std::numeric_limits<double>::infinity();
  return g;
}

void GaitProblem::accumulate(const VectorXd& q, const VectorXd& qd, const VectorXd& qdd, double s,
                             GaitMargins& g) const {
  Point p;
  p.q = q, p.qd = qd, p.qdd = qdd;
  complete_point(p);
  accumulate_point(p, s, g);
}

void GaitProblem::accumulate_point(const Point& p, double s, GaitMargins& g) const {
  measure_body(p, g);
  for (int j = 0; j < n_; ++j) {
    g.peak_torque_nm = std::max(g.peak_torque_nm, std::abs(p.u[j]));
    const double lim = limits_[static_cast<std::size_t>(j)];
    if (lim > 0) g.max_torque_ratio = std::max(g.max_torque_ratio, std::abs(p.u[j]) / lim);
  }
  g.min_normal_force_n = std::min(g.min_normal_force_n, p.reaction.force.y());
  g.max_friction_ratio = std::max(g.max_friction_ratio, p.reaction.friction_ratio);
  if (s > 0 && s < 1) {
    g.min_clearance_m = std::min(g.min_clearance_m, p.foot.y() - 4.0 * options_.clearance * s * (1.0 - s));
    g.min_swing_height_m = std::min(g.min_swing_height_m, p.foot.y());
  }
}

GaitMargins GaitProblem::measure(const gait::Gait& gait) const {
  const Variant& v = *variant_;
  std::vector<int> index(static_cast<std::size_t>(n_));
  for (int i = 0; i < n_; ++i) index[static_cast<std::size_t>(i)] = gait.joint_index(v.coordinate_names[i]);
  if (gait.num_joints() != n_)
    throw InvalidArgument("GaitProblem::measure: the gait has " + std::to_string(gait.num_joints()) +
                          " joints, the phase " + std::to_string(n_) + " coordinates");
  const int N = options_.samples;
  const double T = gait.duration(), h = T / N;
  GaitMargins g = empty_margins();
  double integral = 0;
  Point p;
  p.q.resize(n_), p.qd.resize(n_), p.qdd.resize(n_);
  for (int k = 0; k <= N; ++k) {
    const double t = k * h;
    for (int i = 0; i < n_; ++i) {
      const gait::JointPath& path = gait.path(index[static_cast<std::size_t>(i)]);
      p.q[i] = path.position(t), p.qd[i] = path.velocity(t), p.qdd[i] = path.acceleration(t);
    }
    complete_point(p);
    accumulate_point(p, static_cast<double>(k) / N, g);
    double integrand = 0;
    for (int j = 0; j < n_; ++j)
      integrand += options_.objective == GaitObjective::torque ? p.u[j] * p.u[j] : smooth_positive(p.u[j] * p.qd[j]);
    const double simpson = (k == 0 || k == N) ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
    integral += simpson * integrand * h / 3.0;
    if (k == N) {
      g.landing_velocity_m_s = p.foot_velocity.y();
      g.touchdown_error_m = (p.foot - Eigen::Vector2d(options_.step_length, 0.0)).norm();
      // The cost of transport of a gait that lands elsewhere counts its own step.
      const double step = std::abs(p.foot.x());
      g.cost = options_.objective != GaitObjective::cot
                   ? integral
                   : (step > 0 ? integral / (weight() * step) : std::numeric_limits<double>::infinity());
    }
  }
  return g;
}

VectorXd GaitProblem::solve_pose(const Eigen::Vector2d& foot, const VectorXd& from) const {
  const Variant& v = *variant_;
  VectorXd q = from;
  std::vector<double> points(2 * static_cast<std::size_t>(v.num_points)), J(2 * static_cast<std::size_t>(n_));
  for (int it = 0; it < 200; ++it) {
    v.joint_positions(q.data(), nullptr, points.data());
    const Eigen::Vector2d r = foot - Eigen::Vector2d(points[points.size() - 2], points[points.size() - 1]);
    if (r.norm() < 1e-12) break;
    v.swing_foot_jacobian(q.data(), nullptr, J.data());
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> Js(J.data(), 2, n_);
    const Eigen::Matrix2d JJ = Js * Js.transpose() + 1e-4 * Eigen::Matrix2d::Identity();
    q += Js.transpose() * JJ.ldlt().solve(r);
  }
  return q;
}

VectorXd GaitProblem::initial_guess() const {
  const int m = options_.degree;
  const VectorXd end = solve_pose({options_.step_length, 0.0}, VectorXd::Constant(n_, 0.05));
  const ImpactResult at_rest = impact_map(*variant_, end, VectorXd::Zero(n_));
  VectorXd start(n_);
  for (int i = 0; i < n_; ++i) start[mirror_of_[static_cast<std::size_t>(i)]] = at_rest.q_plus[i];
  const VectorXd mid = solve_pose({0.0, 2.0 * options_.clearance + 0.05}, 0.5 * (start + end));
  MatrixXd alpha(n_, m + 1);
  alpha.col(m) = end;
  alpha.col(m - 1) = end - (end - start) / m;
  for (int k = 2; k < m - 1; ++k) alpha.col(k) = mid;
  if (m == 3) alpha.col(2) = 0.5 * (mid + alpha.col(2));
  return variables(alpha);
}

VectorXd GaitProblem::perturbed_guess(std::mt19937_64& rng, double spread) const {
  std::normal_distribution<double> noise(0.0, spread);
  VectorXd x = initial_guess();
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += noise(rng);
  return x;
}

}  // namespace bipedlqr::gait_design
