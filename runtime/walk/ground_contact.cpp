#include "runtime/walk/ground_contact.h"

#include <array>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "runtime/common/error.h"

namespace bipedlqr {

namespace {

// Working storage of a call: on the stack, on the heap only for a model too large for it.
class Scratch {
 public:
  explicit Scratch(int n) {
    if (n > kStack) heap_.resize(static_cast<size_t>(n));
  }
  double* data() { return heap_.empty() ? stack_.data() : heap_.data(); }

 private:
  static constexpr int kStack = 256;
  std::array<double, kStack> stack_;  // not initialized: every call writes before it reads
  std::vector<double> heap_;
};

using Row2 = Eigen::Map<Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::RowMajor>>;
using Vec = Eigen::Map<Eigen::VectorXd>;
using ConstVec = Eigen::Map<const Eigen::VectorXd>;

void check_array(const char* fn, const char* what, const Variant& v, const double* a, int n) {
  if (!a) throw InvalidArgument(std::string(fn) + ": " + what + " is null (variant " + v.name + ")");
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(a[i]))
      throw InvalidArgument(std::string(fn) + ": " + what + "[" + std::to_string(i) + "] is not finite (" +
                            std::to_string(a[i]) + ")");
}

void check_params(const char* fn, const Variant& v, const double* p) {
  if (v.num_p == 0) return;
  if (!p)
    throw InvalidArgument(std::string(fn) + ": variant " + v.name + " needs its " + std::to_string(v.num_p) +
                          " run-time parameters p");
  check_array(fn, "p", v, p, v.num_p);
}

double checked_mass(const char* fn, const Variant& v, const double* p) {
  if (!v.com_jacobian || !v.total_mass)
    throw InvalidArgument(std::string(fn) + ": variant " + v.name + " has no centre-of-mass Jacobian");
  const double m = v.total_mass(p);
  if (!(m > 0) || !std::isfinite(m))
    throw InvalidArgument(std::string(fn) + ": the total mass of variant " + v.name + " is " + std::to_string(m) +
                          " (check p)");
  return m;
}

}  // namespace

double gravity_acceleration(const Variant& v, const double* p) {
  const char* fn = "gravity_acceleration";
  check_params(fn, v, p);
  const double m = checked_mass(fn, v, p);
  if (!v.gravity) throw InvalidArgument(std::string(fn) + ": variant " + v.name + " has no gravity kernel");
  const int n = v.num_q;
  Scratch buf(4 * n);
  Vec q(buf.data(), n), g(buf.data() + n, n);
  Row2 J(buf.data() + 2 * n, 2, n);
  // Fixed poses away from the home pose (where every link is vertical and J_c,y = 0); the one with
  // the largest |J_c,y| conditions g = (g(q)·J_c,y) / (m |J_c,y|²) best.
  double best_norm = -1;
  int best = 0;
  auto set_pose = [&](int k) {
    for (int i = 0; i < n; ++i)
      q[i] = k == 0 ? 0.4 : k == 1 ? ((i % 2) ? -0.4 : 0.4) : 0.25 * (i + 1) * ((i % 2) ? -1 : 1);
  };
  constexpr int kPoses = 3;
  for (int k = 0; k < kPoses; ++k) {
    set_pose(k);
    v.com_jacobian(q.data(), p, J.data());
    const double norm = J.row(1).norm();
    if (norm > best_norm) {
      best_norm = norm;
      best = k;
    }
  }
  set_pose(best);
  v.com_jacobian(q.data(), p, J.data());
  v.gravity(q.data(), p, g.data());
  if (!(best_norm > 0))
    throw NoSolution(std::string(fn) + ": the centre of mass of " + v.name +
                     " does not move vertically at any reference pose; g cannot be derived");
  const double grav = g.dot(J.row(1)) / (m * J.row(1).squaredNorm());
  const double residual = (g - m * grav * J.row(1).transpose()).norm();
  if (!(residual <= 1e-9 * g.norm()))
    throw NoSolution(std::string(fn) + ": the gravity vector of " + v.name +
                     " is not m g ∂y_com/∂q (relative residual " + std::to_string(residual / g.norm()) + ")");
  return grav;
}

StanceReaction stance_reaction(const Variant& v, const double* q_in, const double* qd_in, const double* qdd_in,
                               const double* p, double gravity) {
  const char* fn = "stance_reaction";
  const int n = v.num_q;
  check_array(fn, "q", v, q_in, n);
  check_array(fn, "qd", v, qd_in, n);
  check_array(fn, "qdd", v, qdd_in, n);
  check_params(fn, v, p);
  if (!std::isfinite(gravity)) throw InvalidArgument(std::string(fn) + ": gravity is not finite");
  const double m = checked_mass(fn, v, p);

  const ConstVec q(q_in, n), qd(qd_in, n), qdd(qdd_in, n);
  Scratch buf(7 * n);
  Row2 J(buf.data(), 2, n), Jp(buf.data() + 2 * n, 2, n), Jm(buf.data() + 4 * n, 2, n);
  Vec qs(buf.data() + 6 * n, n);
  v.com_jacobian(q.data(), p, J.data());
  Eigen::Vector2d acc = J * qdd;  // the centre of mass's acceleration, m/s²
  // J̇_c q̇ = s² (∂J_c/∂e) e with s = |q̇|, e = q̇/s: a fourth-order central difference of J_c along
  // the unit direction e, [8(J(h) − J(−h)) − (J(2h) − J(−2h))] / (12 h) with h = 1e-3 rad.
  // Truncation h⁴/30 |∂⁵J_c/∂e⁵| ≈ 3e-14 L k⁵ (L the model's size, k ≤ √num_q the rate of an angle
  // sum along e) and rounding 1.5 ε |J_c| / h ≈ 3e-13 L, so J̇_c q̇ is accurate to ~1e-12 of s² L, the
  // scale of the centripetal accelerations: smooth enough in q and q̇ to be differenced again (the gait
  // design's gradients, runtime/gait_design).
  const double s = qd.norm();
  if (s > 0) {
    constexpr double kStep = 1e-3;
    Eigen::Vector2d d = Eigen::Vector2d::Zero();
    for (const auto& [multiple, weight] : {std::pair{1.0, 8.0}, std::pair{2.0, -1.0}}) {
      qs = q + (multiple * kStep / s) * qd;
      v.com_jacobian(qs.data(), p, Jp.data());
      qs = q - (multiple * kStep / s) * qd;
      v.com_jacobian(qs.data(), p, Jm.data());
      d += weight * ((Jp - Jm) * qd);
    }
    acc += (s / (12 * kStep)) * d;
  }
  StanceReaction r;
  r.force = m * acc + Eigen::Vector2d(0, m * gravity);
  r.lifts = !(r.force.y() > 0);
  r.friction_ratio = r.lifts ? std::numeric_limits<double>::infinity() : std::abs(r.force.x()) / r.force.y();
  return r;
}

StanceReaction stance_reaction(const Variant& v, const double* q, const double* qd, const double* qdd,
                               const double* p) {
  // Check the state first, so that its errors name stance_reaction.
  check_array("stance_reaction", "q", v, q, v.num_q);
  check_array("stance_reaction", "qd", v, qd, v.num_q);
  check_array("stance_reaction", "qdd", v, qdd, v.num_q);
  return stance_reaction(v, q, qd, qdd, p, gravity_acceleration(v, p));
}

GroundPenetration ground_penetration(const Variant& v, const double* q, const double* p) {
  const char* fn = "ground_penetration";
  check_array(fn, "q", v, q, v.num_q);
  check_params(fn, v, p);
  if (!v.joint_positions || !v.link_endpoints)
    throw InvalidArgument(std::string(fn) + ": variant " + v.name + " has no joint positions or link ends");
  Scratch buf(2 * v.num_points + 4 * v.num_links);
  double* P = buf.data();
  double* E = P + 2 * v.num_points;
  v.joint_positions(q, p, P);
  v.link_endpoints(q, p, E);
  // The deepest more than kOnGround below y = 0 (a foot put on the ground by the impact's
  // relabelling sits there up to rounding, ~1e-13 m), skipping the stance foot (the kernels put it
  // exactly at the origin). A link end within 1e-12 m of a joint position is that point (the two kernels may round
  // it differently), so it is not considered again under the link's name.
  constexpr double kOnGround = 1e-9;  // m
  double lowest = -kOnGround;
  const char* name = nullptr;
  const char* end = "";
  auto consider = [&](const double* xy, const char* point, const char* which) {
    if (xy[0] == 0 && xy[1] == 0) return;
    if (xy[1] < lowest) {
      lowest = xy[1];
      name = point;
      end = which;
    }
  };
  auto is_point = [&](const double* xy) {
    for (int i = 0; i < v.num_points; ++i)
      if (std::abs(P[2 * i] - xy[0]) <= 1e-12 && std::abs(P[2 * i + 1] - xy[1]) <= 1e-12) return true;
    return false;
  };
  for (int i = 0; i < v.num_points; ++i) consider(P + 2 * i, v.point_names[i], "");
  for (int l = 0; l < v.num_links; ++l) {
    if (!is_point(E + 4 * l)) consider(E + 4 * l, v.link_names[l], " upper end");
    if (!is_point(E + 4 * l + 2)) consider(E + 4 * l + 2, v.link_names[l], " lower end");
  }
  GroundPenetration r;
  if (name) {
    r.point = std::string(name) + end;
    r.depth = -lowest;
  }
  return r;
}

}  // namespace bipedlqr
