#include "runtime/tune/weight_space.h"

#include <cmath>

#include "runtime/common/error.h"
#include "runtime/common/format.h"

namespace bipedlqr::tune {

void WeightSpace::check(const WeightParameter& p) const {
  if (!std::isfinite(p.lower) || !std::isfinite(p.upper) || !std::isfinite(p.start))
    throw InvalidArgument("tune: parameter " + p.name + ": bounds and start must be finite");
  if (p.lower < -kMaxLog10Weight || p.upper > kMaxLog10Weight)
    throw InvalidArgument("tune: parameter " + p.name + ": bounds [" + format_number(p.lower, 6) + ", " +
                          format_number(p.upper, 6) + "] leave the log10 range [" + format_number(-kMaxLog10Weight) +
                          ", " + format_number(kMaxLog10Weight) + "] of every weight");
  if (!(p.lower < p.upper))
    throw InvalidArgument("tune: parameter " + p.name + ": lower bound " + format_number(p.lower, 6) +
                          " is not below upper bound " + format_number(p.upper, 6));
  if (p.start < p.lower || p.start > p.upper)
    throw InvalidArgument("tune: parameter " + p.name + ": start " + format_number(p.start, 6) + " lies outside [" +
                          format_number(p.lower, 6) + ", " + format_number(p.upper, 6) + "]");
}

WeightSpace::WeightSpace(const std::vector<std::string>& joints, const std::vector<std::string>& actuators,
                         const WeightSpaceOptions& o)
    : joints_(joints), fixed_gamma_log10_(o.gamma_start) {
  if (!std::isfinite(o.gamma_start))
    throw InvalidArgument("tune: gamma_start, the log10 gamma to start from (or to fix), must be given (got " +
                          format_number(o.gamma_start) + ")");
  if (joints.empty()) throw InvalidArgument("tune: no joints to weigh (empty scenario list?)");
  if (o.gamma) parameters_.push_back({"gamma", WeightKind::gamma, o.gamma_lower, o.gamma_upper, o.gamma_start});
  if (o.q == QGrouping::shared) {
    parameters_.push_back({"q:*", WeightKind::q, o.q_lower, o.q_upper, o.q_start});
    parameters_.push_back({"qd:*", WeightKind::q, o.q_lower, o.q_upper, o.q_start});
  } else if (o.q == QGrouping::per_joint) {
    for (const std::string& j : joints)
      parameters_.push_back({"q:" + j, WeightKind::q, o.q_lower, o.q_upper, o.q_start});
    for (const std::string& j : joints)
      parameters_.push_back({"qd:" + j, WeightKind::q, o.q_lower, o.q_upper, o.q_start});
  }
  if (o.r)
    for (const std::string& j : actuators)
      parameters_.push_back({"r:" + j, WeightKind::r, o.r_lower, o.r_upper, o.r_start});
  if (parameters_.empty()) throw InvalidArgument("tune: nothing to tune (γ, Q and R all fixed)");
  if (!(std::abs(fixed_gamma_log10_) <= kMaxLog10Weight))
    throw InvalidArgument("tune: the fixed log10 gamma " + format_number(fixed_gamma_log10_, 6) +
                          " must be finite and within ±" + format_number(kMaxLog10Weight));
  for (const WeightParameter& p : parameters_) check(p);
}

std::vector<std::size_t> WeightSpace::parameters_matching(const std::string& key) const {
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < parameters_.size(); ++i) {
    const std::string& n = parameters_[i].name;
    const std::string group = n.substr(0, n.find(':'));
    if (n == key || group == key) idx.push_back(i);
  }
  if (idx.empty()) {
    std::string names;
    for (const WeightParameter& p : parameters_) names += (names.empty() ? "" : ", ") + p.name;
    throw InvalidArgument("tune: '" + key + "' names no tuned parameter (tuned: " + names +
                          "; groups: gamma, q, qd, r)");
  }
  return idx;
}

void WeightSpace::set_bounds(const std::string& key, double lower, double upper) {
  for (std::size_t i : parameters_matching(key)) {
    WeightParameter p = parameters_[i];
    p.lower = lower, p.upper = upper;
    check(p);
    parameters_[i] = p;
  }
}

void WeightSpace::set_start(const std::string& key, double start) {
  for (std::size_t i : parameters_matching(key)) {
    WeightParameter p = parameters_[i];
    p.start = start;
    check(p);
    parameters_[i] = p;
  }
}

std::vector<double> WeightSpace::lower() const {
  std::vector<double> v;
  for (const WeightParameter& p : parameters_) v.push_back(p.lower);
  return v;
}
std::vector<double> WeightSpace::upper() const {
  std::vector<double> v;
  for (const WeightParameter& p : parameters_) v.push_back(p.upper);
  return v;
}
std::vector<double> WeightSpace::start() const {
  std::vector<double> v;
  for (const WeightParameter& p : parameters_) v.push_back(p.start);
  return v;
}

Weights WeightSpace::weights_at(const std::vector<double>& x) const {
  if (x.size() != parameters_.size())
    throw InvalidArgument("tune: a point needs " + std::to_string(parameters_.size()) + " values (got " +
                          std::to_string(x.size()) + ")");
  Weights w;
  w.gamma = std::pow(10.0, fixed_gamma_log10_);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const WeightParameter& p = parameters_[i];
    const double v = std::pow(10.0, x[i]);
    if (p.kind == WeightKind::gamma) {
      w.gamma = v;
    } else if (p.kind == WeightKind::r) {
      w.r_by_input[p.name.substr(2)] = v;
    } else if (p.name == "q:*" || p.name == "qd:*") {
      const std::string prefix = p.name.substr(0, p.name.size() - 1);
      for (const std::string& j : joints_) w.q_by_state[prefix + j] = v;
    } else {
      w.q_by_state[p.name] = v;
    }
  }
  return w;
}

}  // namespace bipedlqr::tune
