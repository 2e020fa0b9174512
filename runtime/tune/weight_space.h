// The tuner's search space: log₁₀ of the LQR weights γ, the diagonal of Q and the diagonal of R
// (R = γ·diag(r)), each with bounds and a start value.
#pragma once

#include <limits>
#include <map>
#include <string>
#include <vector>

namespace bipedlqr::tune {

enum class WeightKind { gamma, q, r };

/// Every log₁₀ bound (and so every start, and a fixed γ) lies in [−kMaxLog10Weight, kMaxLog10Weight].
/// The thesis' γ spans 10⁻¹⁰…10⁻⁵ and the defaults are [−12, 0] for γ and [−3, 3] for Q and R/γ.
/// Within the range every weight, R = γ·(R/γ) included, is a finite positive double, so that each
/// evaluation designs a controller or scores the failure penalty (no_solution, as at γ = 10^±20 with
/// Q = 10^±20) and none aborts the run (10^308 was inf, refused by the design mid-run).
inline constexpr double kMaxLog10Weight = 20;

/// One coordinate of the search: x = log₁₀ of a weight.
///   "gamma"                       γ
///   "q:<joint>", "qd:<joint>"     the Q weight of that joint's angle or velocity state
///   "q:*", "qd:*"                 one weight shared by every angle (velocity) state
///   "r:<joint>"                   R_jj/γ of that actuator
struct WeightParameter {
  std::string name;
  WeightKind kind = WeightKind::gamma;
  double lower = 0, upper = 0, start = 0;  ///< log₁₀ bounds and start point
};

enum class QGrouping {
  none,       ///< Q = I
  shared,     ///< "q:*", "qd:*": one position and one velocity weight
  per_joint,  ///< "q:<joint>", "qd:<joint>" for every joint
};

struct WeightSpaceOptions {
  bool gamma = true;  ///< tune γ (otherwise fixed at 10^gamma_start)
  QGrouping q = QGrouping::per_joint;
  bool r = false;  ///< tune R_jj/γ per actuator (otherwise 1)
  /// log₁₀ of the γ to start from, or of the fixed γ: required (there is no generic γ; the command
  /// line starts from the thesis', log₁₀ thesis::kGamma = −7).
  double gamma_start = std::numeric_limits<double>::quiet_NaN();
  /// Defaults, log₁₀: γ ∈ [−12, 0]; Q and R/γ ∈ [−3, 3] from 0.
  double gamma_lower = -12, gamma_upper = 0;
  double q_lower = -3, q_upper = 3, q_start = 0;
  double r_lower = -3, r_upper = 3, r_start = 0;
};

/// The weights at a point: what design_lqr takes (LqrDesignOptions::gamma, q_by_state, r_by_input).
struct Weights {
  double gamma = 0;                          ///< γ, > 0 (required; weights_at sets it)
  std::map<std::string, double> q_by_state;  ///< "q:<joint>" / "qd:<joint>" → Q_ii
  std::map<std::string, double> r_by_input;  ///< joint → R_jj/γ
};

class WeightSpace {
 public:
  /// The parameters for these joints (the union of the scenarios' coordinates, in order) and
  /// actuators. Throws InvalidArgument if gamma_start is not given (not finite), a bound is non-finite
  /// or outside ±kMaxLog10Weight, lower ≥ upper, a start lies outside its bounds, no joints are
  /// given, or nothing is tuned.
  WeightSpace(const std::vector<std::string>& joints, const std::vector<std::string>& actuators,
              const WeightSpaceOptions& options);

  /// Overrides bounds or start of one parameter ("q:right_knee") or of a whole group ("gamma", "q",
  /// "qd", "r"). Throws InvalidArgument naming `key` when it matches nothing or the result is
  /// invalid (lower ≥ upper, a bound outside ±kMaxLog10Weight, start outside the bounds).
  void set_bounds(const std::string& key, double lower, double upper);
  void set_start(const std::string& key, double start);

  const std::vector<WeightParameter>& parameters() const { return parameters_; }
  /// The indices of the parameters a key names (one parameter, "q:right_knee", or a group: "gamma",
  /// "q", "qd", "r"). Throws InvalidArgument naming `key` and the tuned parameters when it names none.
  std::vector<std::size_t> parameters_matching(const std::string& key) const;
  std::size_t size() const { return parameters_.size(); }
  std::vector<double> lower() const;
  std::vector<double> upper() const;
  std::vector<double> start() const;
  /// The weights at x (size() values, log₁₀). Fixed quantities take their defaults.
  Weights weights_at(const std::vector<double>& x) const;

 private:
  void check(const WeightParameter& p) const;

  std::vector<std::string> joints_;
  double fixed_gamma_log10_ = 0;  // set by the constructor
  std::vector<WeightParameter> parameters_;
};

}  // namespace bipedlqr::tune
