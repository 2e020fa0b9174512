#include "runtime/simulate/ground_model.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

#include "runtime/common/enum_names.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"

namespace bipedlqr {

namespace {
constexpr EnumName<GroundKind> kGroundKindNames[] = {{GroundKind::rigid, "rigid"},
                                                     {GroundKind::compliant, "compliant"}};
// The central differences' steps: of the points' positions in q (CompliantContact), and of the
// contact's accelerations in q (ContactDynamics::add_jacobian).
constexpr double kPointStep = 1e-5;
constexpr double kAccelerationStep = 1e-5;

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
}  // namespace

const char* to_string(GroundKind kind) { return enum_to_string(kGroundKindNames, kind); }
GroundKind parse_ground_kind(std::string_view name, std::string_view what) {
  return parse_enum(kGroundKindNames, name, what);
}

void check_compliant_ground(const CompliantGround& g, std::string_view where) {
  auto check = [&](double value, const char* what, const char* unit) {
    if (!(value > 0) || !std::isfinite(value))
      throw InvalidArgument(std::string(where) + ": the compliant ground's " + what + " must be finite and > 0 (got " +
                            format_number(value) + unit + ")");
  };
  check(g.stiffness, "stiffness", " N/m");
  check(g.damping, "damping", " N·s/m");
  check(g.friction, "friction coefficient", "");
  check(g.slip_velocity, "slip velocity", " m/s");
}

PointContactForce compliant_contact_force(const CompliantGround& g, const Eigen::Vector2d& position,
                                          const Eigen::Vector2d& velocity) {
  PointContactForce r;
  if (!(position.y() < 0)) return r;
  r.in_contact = true;
  const double depth = -position.y(), rate = -velocity.y();
  const double push = g.stiffness * depth + g.damping * rate;
  if (!(push > 0)) return r;  // withdrawing faster than the spring expands: the damper lets go
  const double th = std::tanh(velocity.x() / g.slip_velocity);
  r.force = {-g.friction * push * th, push};
  // ∂F_n/∂v_y = −c; ∂F_t/∂v_x = −μ F_n (1 − tanh²) / v_s; ∂F_t/∂v_y = −μ tanh ∂F_n/∂v_y.
  r.d_velocity(1, 1) = -g.damping;
  r.d_velocity(0, 0) = -g.friction * push * (1 - th * th) / g.slip_velocity;
  r.d_velocity(0, 1) = g.friction * th * g.damping;
  return r;
}

CompliantContact::CompliantContact(const Variant& v, const CompliantGround& ground) : variant_(&v), ground_(ground) {
  check_compliant_ground(ground, "compliant ground");
  if (!v.joint_positions || !v.link_endpoints)
    throw InvalidArgument("compliant ground: variant " + std::string(v.name) + " has no joint positions or link ends");
  if (v.num_p != 0)
    throw InvalidArgument("compliant ground: variant " + std::string(v.name) + " takes " + std::to_string(v.num_p) +
                          " run-time parameters; the contact is evaluated on a support phase's own variant");
  const int n = v.num_q, candidates = v.num_points + 2 * v.num_links;
  P_.resize(2 * static_cast<std::size_t>(v.num_points));
  E_.resize(4 * static_cast<std::size_t>(v.num_links));
  qs_.resize(static_cast<std::size_t>(n));
  // Every candidate at two fixed, unremarkable poses: the stance foot is at the origin in both, a
  // point that coincides with an earlier one coincides in both.
  std::vector<double> a(2 * static_cast<std::size_t>(candidates)), b(a.size());
  index_.resize(static_cast<std::size_t>(candidates));
  for (int c = 0; c < candidates; ++c) index_[static_cast<std::size_t>(c)] = c;
  for (int i = 0; i < n; ++i) qs_[static_cast<std::size_t>(i)] = 0.31 + 0.17 * i * ((i % 2) ? -1 : 1);
  positions(qs_.data(), a.data());
  for (int i = 0; i < n; ++i) qs_[static_cast<std::size_t>(i)] = -0.23 + 0.29 * i * ((i % 2) ? 1 : -1);
  positions(qs_.data(), b.data());
  auto near = [&](int c, double x, double y, const std::vector<double>& at) {
    return std::abs(at[2 * static_cast<std::size_t>(c)] - x) <= 1e-9 &&
           std::abs(at[2 * static_cast<std::size_t>(c) + 1] - y) <= 1e-9;
  };
  std::vector<int> kept;
  for (int c = 0; c < candidates; ++c) {
    bool skip = near(c, 0, 0, a) && near(c, 0, 0, b);  // the stance foot
    for (int k : kept)
      skip = skip || (near(c, a[2 * static_cast<std::size_t>(k)], a[2 * static_cast<std::size_t>(k) + 1], a) &&
                      near(c, b[2 * static_cast<std::size_t>(k)], b[2 * static_cast<std::size_t>(k) + 1], b));
    if (skip) continue;
    kept.push_back(c);
    if (c < v.num_points) {
      names_.emplace_back(v.point_names[c]);
    } else {
      const int e = c - v.num_points;
      names_.push_back(std::string(v.link_names[e / 2]) + (e % 2 ? " lower end" : " upper end"));
    }
  }
  index_ = kept;
  xy_.resize(2 * static_cast<std::size_t>(candidates));
  xy_plus_.resize(xy_.size());
  xy_minus_.resize(xy_.size());
  J_.resize(2 * index_.size() * static_cast<std::size_t>(n));
}

void CompliantContact::positions(const double* q, double* xy) {
  const Variant& v = *variant_;
  v.joint_positions(q, nullptr, P_.data());
  v.link_endpoints(q, nullptr, E_.data());
  for (std::size_t k = 0; k < index_.size(); ++k) {
    const int c = index_[k];
    const double* src =
        c < v.num_points ? &P_[2 * static_cast<std::size_t>(c)] : &E_[2 * static_cast<std::size_t>(c - v.num_points)];
    xy[2 * k] = src[0], xy[2 * k + 1] = src[1];
  }
}

CompliantContact::Totals CompliantContact::generalized_force(const double* q, const double* qd, double* tau,
                                                             double* dtau_dqd) {
  const int n = variant_->num_q;
  const std::size_t m = index_.size();
  std::fill(tau, tau + n, 0.0);
  if (dtau_dqd) std::fill(dtau_dqd, dtau_dqd + static_cast<std::size_t>(n) * n, 0.0);
  Totals totals;
  positions(q, xy_.data());
  bool any = false;
  for (std::size_t k = 0; k < m; ++k) any = any || xy_[2 * k + 1] < 0;
  if (!any) return totals;
  // J_p by central differences, column by column (J_ row-major per point: 2 × n).
  std::copy(q, q + n, qs_.begin());
  for (int i = 0; i < n; ++i) {
    qs_[static_cast<std::size_t>(i)] = q[i] + kPointStep;
    positions(qs_.data(), xy_plus_.data());
    qs_[static_cast<std::size_t>(i)] = q[i] - kPointStep;
    positions(qs_.data(), xy_minus_.data());
    qs_[static_cast<std::size_t>(i)] = q[i];
    for (std::size_t k = 0; k < m; ++k) {
      if (!(xy_[2 * k + 1] < 0)) continue;
      for (int r = 0; r < 2; ++r)
        J_[(2 * k + r) * n + i] = (xy_plus_[2 * k + r] - xy_minus_[2 * k + r]) / (2 * kPointStep);
    }
  }
  for (std::size_t k = 0; k < m; ++k) {
    if (!(xy_[2 * k + 1] < 0)) continue;
    const double* Jx = &J_[2 * k * n];
    const double* Jy = Jx + n;
    Eigen::Vector2d vel = Eigen::Vector2d::Zero();
    for (int i = 0; i < n; ++i) vel.x() += Jx[i] * qd[i], vel.y() += Jy[i] * qd[i];
    const PointContactForce f = compliant_contact_force(ground_, {xy_[2 * k], xy_[2 * k + 1]}, vel);
    ++totals.points_in_contact;
    totals.force += f.force;
    for (int i = 0; i < n; ++i) tau[i] += Jx[i] * f.force.x() + Jy[i] * f.force.y();
    if (!dtau_dqd || f.d_velocity.isZero(0)) continue;
    // Σ J_pᵀ (∂F/∂v) J_p: G = (∂F/∂v) J_p (2 × n), then J_pᵀ G.
    for (int j = 0; j < n; ++j) {
      const double gx = f.d_velocity(0, 0) * Jx[j] + f.d_velocity(0, 1) * Jy[j];
      const double gy = f.d_velocity(1, 0) * Jx[j] + f.d_velocity(1, 1) * Jy[j];
      for (int i = 0; i < n; ++i) dtau_dqd[static_cast<std::size_t>(i) * n + j] += Jx[i] * gx + Jy[i] * gy;
    }
  }
  return totals;
}

ContactDynamics::ContactDynamics(CompliantContact& contact, const Variant& plant, double lock_angle)
    : contact_(&contact), plant_(&plant), lock_angle_(lock_angle) {
  const Variant& full = contact.variant();
  n_ = full.num_q, np_ = plant.num_q;
  std::vector<char> used(static_cast<std::size_t>(n_), 0);
  for (int k = 0; k < np_; ++k) {
    int c = -1;
    for (int i = 0; i < n_; ++i)
      if (std::string(plant.coordinate_names[k]) == full.coordinate_names[i]) c = i;
    if (c < 0)
      throw InvalidArgument("compliant ground: variant " + std::string(plant.name) + " has a coordinate '" +
                            plant.coordinate_names[k] + "' unknown to " + full.name);
    coord_.push_back(c);
    used[static_cast<std::size_t>(c)] = 1;
  }
  for (int i = 0; i < n_; ++i)
    if (!used[static_cast<std::size_t>(i)]) {
      if (locked_ >= 0 || np_ != n_ - 1)
        throw InvalidArgument("compliant ground: variant " + std::string(plant.name) +
                              " lacks more than one coordinate of " + full.name);
      locked_ = i;
    }
  x_.assign(2 * static_cast<std::size_t>(n_), 0.0);
  tau_.resize(static_cast<std::size_t>(n_));
  dtau_.resize(static_cast<std::size_t>(n_) * n_);
  D_.resize(static_cast<std::size_t>(np_) * np_);
  ac_plus_.resize(static_cast<std::size_t>(np_));
  ac_minus_.resize(static_cast<std::size_t>(np_));
  xs_.resize(2 * static_cast<std::size_t>(np_));
}

void ContactDynamics::expand(const double* xp) {
  if (locked_ >= 0)
    x_[static_cast<std::size_t>(locked_)] = lock_angle_, x_[static_cast<std::size_t>(n_ + locked_)] = 0.0;
  for (int k = 0; k < np_; ++k)
    x_[static_cast<std::size_t>(coord_[k])] = xp[k], x_[static_cast<std::size_t>(n_ + coord_[k])] = xp[np_ + k];
}

CompliantContact::Totals ContactDynamics::acceleration(const double* xp, double* ac) {
  expand(xp);
  const CompliantContact::Totals t = contact_->generalized_force(x_.data(), x_.data() + n_, tau_.data());
  std::fill(ac, ac + np_, 0.0);
  if (t.points_in_contact == 0) return t;
  const double* params = plant_->num_p > 0 ? &lock_angle_ : nullptr;
  plant_->mass_matrix(xp, params, D_.data());
  const Eigen::Map<const RowMatrix> D(D_.data(), np_, np_);
  Eigen::VectorXd tp(np_);
  for (int k = 0; k < np_; ++k) tp[k] = tau_[static_cast<std::size_t>(coord_[k])];
  Eigen::Map<Eigen::VectorXd>(ac, np_) = D.llt().solve(tp);
  return t;
}

void ContactDynamics::add_jacobian(const double* xp, double* J) {
  expand(xp);
  const CompliantContact::Totals t = contact_->generalized_force(x_.data(), x_.data() + n_, tau_.data(), dtau_.data());
  if (t.points_in_contact == 0) return;
  const int nx = 2 * np_;
  const double* params = plant_->num_p > 0 ? &lock_angle_ : nullptr;
  plant_->mass_matrix(xp, params, D_.data());
  const Eigen::LLT<RowMatrix> llt(Eigen::Map<const RowMatrix>(D_.data(), np_, np_));
  // Over q̇: D⁻¹ ∂τ_c/∂q̇ on the plant's coordinates (D does not depend on q̇).
  RowMatrix G(np_, np_);
  for (int a = 0; a < np_; ++a)
    for (int b = 0; b < np_; ++b)
      G(a, b) = dtau_[static_cast<std::size_t>(coord_[a]) * n_ + static_cast<std::size_t>(coord_[b])];
  const RowMatrix dv = llt.solve(G);
  // Over q: central differences of a_c, D's dependence on q included.
  std::copy(xp, xp + nx, xs_.begin());
  for (int j = 0; j < np_; ++j) {
    xs_[static_cast<std::size_t>(j)] = xp[j] + kAccelerationStep;
    acceleration(xs_.data(), ac_plus_.data());
    xs_[static_cast<std::size_t>(j)] = xp[j] - kAccelerationStep;
    acceleration(xs_.data(), ac_minus_.data());
    xs_[static_cast<std::size_t>(j)] = xp[j];
    for (int i = 0; i < np_; ++i)
      J[static_cast<std::size_t>(np_ + i) * nx + j] +=
          (ac_plus_[static_cast<std::size_t>(i)] - ac_minus_[static_cast<std::size_t>(i)]) / (2 * kAccelerationStep);
  }
  for (int i = 0; i < np_; ++i)
    for (int b = 0; b < np_; ++b) J[static_cast<std::size_t>(np_ + i) * nx + np_ + b] += dv(i, b);
}

}  // namespace bipedlqr
