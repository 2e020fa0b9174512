#include "runtime/gait/gait.h"

#include <cmath>
#include <set>
#include <string>
#include <utility>

#include "runtime/common/error.h"
#include "runtime/common/format.h"

namespace bipedlqr::gait {

namespace {

void require_size_and_finite(const Eigen::VectorXd& v, const char* name, std::size_t n, std::string_view caller) {
  if (static_cast<std::size_t>(v.size()) != n) {
    throw InvalidArgument(std::string(caller) + ": conditions." + name + " has " + std::to_string(v.size()) +
                          " entries, expected " + std::to_string(n) + " (one per joint name)");
  }
  for (Eigen::Index j = 0; j < v.size(); ++j) {
    if (!std::isfinite(v[j])) {
      throw InvalidArgument(std::string(caller) + ": conditions." + name + "[" + std::to_string(j) + "] is not finite");
    }
  }
}

}  // namespace

void validate_gait_conditions(const GaitConditions& conditions, std::string_view caller) {
  const std::size_t n = conditions.joint_names.size();
  if (n == 0) {
    throw InvalidArgument(std::string(caller) + ": conditions.joint_names is empty");
  }
  std::set<std::string_view> seen;
  for (const std::string& name : conditions.joint_names) {
    if (name.empty()) {
      throw InvalidArgument(std::string(caller) + ": conditions.joint_names has an empty name");
    }
    if (!seen.insert(name).second) {
      throw InvalidArgument(std::string(caller) + ": conditions.joint_names repeats '" + name + "'");
    }
  }
  require_size_and_finite(conditions.q0, "q0", n, caller);
  require_size_and_finite(conditions.qf, "qf", n, caller);
  require_size_and_finite(conditions.qd0, "qd0", n, caller);
  require_size_and_finite(conditions.qdf, "qdf", n, caller);
  if (!conditions.is_bezier()) return;
  const std::string where = std::string(caller) + ": conditions.bezier";
  if (static_cast<std::size_t>(conditions.bezier.rows()) != n)
    throw InvalidArgument(where + " has " + std::to_string(conditions.bezier.rows()) + " rows, expected " +
                          std::to_string(n) + " (one per joint name)");
  const Eigen::Index degree = conditions.bezier.cols() - 1;
  if (degree < 1 || degree > kMaxBezierDegree)
    throw InvalidArgument(where + " has degree " + std::to_string(degree) + ", outside [1, " +
                          std::to_string(kMaxBezierDegree) + "]");
  if (!conditions.bezier.allFinite()) throw InvalidArgument(where + " has a value that is not finite");
  if (!std::isfinite(conditions.duration) || conditions.duration <= 0.0)
    throw InvalidArgument(std::string(caller) + ": conditions.duration " + format_number(conditions.duration) +
                          " s of a Bezier gait must be finite and > 0");
}

GaitConditions bezier_conditions(std::vector<std::string> joint_names, Eigen::MatrixXd bezier, double duration) {
  GaitConditions c;
  c.joint_names = std::move(joint_names);
  c.bezier = std::move(bezier);
  c.duration = duration;
  const Eigen::Index m = c.bezier.cols() - 1;
  if (m >= 1 && duration > 0) {
    c.q0 = c.bezier.col(0);
    c.qf = c.bezier.col(m);
    c.qd0 = static_cast<double>(m) * (c.bezier.col(1) - c.bezier.col(0)) / duration;
    c.qdf = static_cast<double>(m) * (c.bezier.col(m) - c.bezier.col(m - 1)) / duration;
  }
  validate_gait_conditions(c, "bezier_conditions");
  return c;
}

std::string mirror_joint_name(std::string_view name) {
  static constexpr std::string_view kRight = "right";
  static constexpr std::string_view kLeft = "left";
  std::string out;
  out.reserve(name.size() + 1);
  std::size_t i = 0;
  while (i < name.size()) {
    if (name.substr(i, kRight.size()) == kRight) {
      out += kLeft;
      i += kRight.size();
    } else if (name.substr(i, kLeft.size()) == kLeft) {
      out += kRight;
      i += kLeft.size();
    } else {
      out += name[i];
      ++i;
    }
  }
  return out;
}

GaitConditions mirror(const GaitConditions& conditions) {
  validate_gait_conditions(conditions, "mirror");
  GaitConditions mirrored = conditions;
  for (std::string& name : mirrored.joint_names) name = mirror_joint_name(name);
  validate_gait_conditions(mirrored, "mirror (mirrored names)");
  return mirrored;
}

GaitConditions reorder(const GaitConditions& conditions, const std::vector<std::string>& joint_order) {
  validate_gait_conditions(conditions, "reorder");
  const std::size_t n = conditions.joint_names.size();
  if (joint_order.size() != n) {
    throw InvalidArgument("reorder: joint_order has " + std::to_string(joint_order.size()) +
                          " names, the conditions have " + std::to_string(n));
  }
  GaitConditions out;
  out.joint_names = joint_order;
  out.duration = conditions.duration;
  if (conditions.is_bezier()) out.bezier.resize(conditions.bezier.rows(), conditions.bezier.cols());
  out.q0.resize(static_cast<Eigen::Index>(n));
  out.qf.resizeLike(out.q0);
  out.qd0.resizeLike(out.q0);
  out.qdf.resizeLike(out.q0);
  std::set<std::string_view> used;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string& name = joint_order[i];
    if (!used.insert(name).second) {
      throw InvalidArgument("reorder: joint_order repeats '" + name + "'");
    }
    std::size_t src = n;
    for (std::size_t j = 0; j < n; ++j) {
      if (conditions.joint_names[j] == name) src = j;
    }
    if (src == n) {
      throw InvalidArgument("reorder: joint_order names '" + name + "', which the conditions do not have");
    }
    const auto d = static_cast<Eigen::Index>(i);
    const auto s = static_cast<Eigen::Index>(src);
    out.q0[d] = conditions.q0[s];
    out.qf[d] = conditions.qf[s];
    out.qd0[d] = conditions.qd0[s];
    out.qdf[d] = conditions.qdf[s];
    if (conditions.is_bezier()) out.bezier.row(d) = conditions.bezier.row(s);
  }
  return out;
}

Gait::Gait(GaitConditions conditions, double duration) : conditions_(std::move(conditions)), duration_(duration) {
  validate_gait_conditions(conditions_, "Gait");
  if (!std::isfinite(duration_) || duration_ <= 0.0) {
    throw InvalidArgument("Gait: duration t_f = " + format_number(duration_) + " s must be finite and > 0");
  }
  paths_.reserve(conditions_.joint_names.size());
  for (Eigen::Index j = 0; j < conditions_.q0.size(); ++j) {
    if (conditions_.is_bezier()) {
      const Eigen::VectorXd alpha = conditions_.bezier.row(j).transpose();
      paths_.emplace_back(make_bezier_path(alpha.data(), static_cast<int>(alpha.size()), duration_));
    } else {
      paths_.emplace_back(
          solve_cubic_path(conditions_.q0[j], conditions_.qf[j], conditions_.qd0[j], conditions_.qdf[j], duration_));
    }
  }
}

int Gait::joint_index(std::string_view name) const {
  for (std::size_t j = 0; j < conditions_.joint_names.size(); ++j) {
    if (conditions_.joint_names[j] == name) return static_cast<int>(j);
  }
  throw InvalidArgument("Gait::joint_index: no joint named '" + std::string(name) + "'");
}

void Gait::evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                    Eigen::Ref<Eigen::VectorXd> qdd) const {
  if (!std::isfinite(t)) throw InvalidArgument("Gait::evaluate: t is not finite");
  const Eigen::Index n = num_joints();
  if (q.size() != n || qd.size() != n || qdd.size() != n) {
    throw InvalidArgument("Gait::evaluate: q, qd, qdd must have " + std::to_string(n) + " entries, got " +
                          std::to_string(q.size()) + ", " + std::to_string(qd.size()) + ", " +
                          std::to_string(qdd.size()));
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    const JointPath& p = paths_[static_cast<std::size_t>(j)];
    q[j] = p.position(t);
    qd[j] = p.velocity(t);
    qdd[j] = p.acceleration(t);
  }
}

Eigen::VectorXd Gait::position(double t) const {
  if (!std::isfinite(t)) throw InvalidArgument("Gait::position: t is not finite");
  Eigen::VectorXd q(num_joints());
  for (int j = 0; j < num_joints(); ++j) q[j] = path(j).position(t);
  return q;
}

Eigen::VectorXd Gait::velocity(double t) const {
  if (!std::isfinite(t)) throw InvalidArgument("Gait::velocity: t is not finite");
  Eigen::VectorXd qd(num_joints());
  for (int j = 0; j < num_joints(); ++j) qd[j] = path(j).velocity(t);
  return qd;
}

Eigen::VectorXd Gait::acceleration(double t) const {
  if (!std::isfinite(t)) throw InvalidArgument("Gait::acceleration: t is not finite");
  Eigen::VectorXd qdd(num_joints());
  for (int j = 0; j < num_joints(); ++j) qdd[j] = path(j).acceleration(t);
  return qdd;
}

}  // namespace bipedlqr::gait
