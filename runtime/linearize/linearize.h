// Operating points along the gait and the linearization x' ≈ A (x − x*) + B (u − u*) of a variant's
// nonlinear model x' = f(x, u) = [q̇; q̈] from the generated analytic Jacobians (no finite
// differences). Thesis sections 3.1–3.3. State x = [q; q̇] (rad, rad/s) in the variant's coordinate
// order, input u = motor torques of its input_names (N·m).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "runtime/gait/gait.h"
#include "runtime/model/model_registry.h"

namespace bipedlqr {

/// The operating torque u* paired with x*(t).
enum class OperatingTorque {
  inverse_dynamics,  ///< u* = D(q*) q̈* + C(q*, q̇*) q̇* + g(q*) on the smooth gait polynomial (default)
  gravity,           ///< u* = g(q*), the static holding torque, x* from the polynomial
  zero,              ///< u* = 0, x* from the polynomial
  thesis,            ///< u* = −(D q̈* + C q̇* + g) on the *sampled* gait (Table 6 positions, backward-
                     ///< difference velocities and accelerations, zero at t = 0): the sign-flipped
                     ///< torque that every gain and index the thesis publishes corresponds to
};
/// "inverse-dynamics", "gravity", "zero", "thesis".
const char* to_string(OperatingTorque torque);
/// The inverse of to_string; throws InvalidArgument naming `what` (e.g. the option) otherwise.
OperatingTorque parse_operating_torque(std::string_view name, std::string_view what = "operating torque");

struct LinearizationOptions {
  OperatingTorque torque = OperatingTorque::inverse_dynamics;  ///< the physical default
  double step = 0;  ///< Δ of the sampled gait, s: required by the thesis operating torque, unused otherwise
  std::optional<double> lock_angle;  ///< locked variants: the lock angle; default q*_j(t), rad
};

/// A linear model about (x*, u*). A is num_x×num_x, B num_x×num_u.
struct LinearModel {
  Eigen::MatrixXd A, B;
  Eigen::VectorXd x_star, u_star;
  Eigen::VectorXd tau_star;              ///< operating torque on every coordinate of the variant, N·m
  std::vector<std::string> state_names;  ///< "q:<joint>" then "qd:<joint>"
  std::vector<std::string> input_names;  ///< joint names
  std::vector<double> params;            ///< run-time parameters passed to the kernels (lock angles)
  bool reduced = false;                  ///< the reduced under-actuated model of a free variant
};

/// x*(t) and the torque on every coordinate of `variant` at gait time t. The gait must name every
/// joint of the variant's support phase (its coordinates and any locked joints). For the thesis
/// torque, t must be a step instant kΔ. Throws InvalidArgument otherwise.
struct OperatingPoint {
  Eigen::VectorXd q, qd, qdd;  ///< the variant's coordinates
  Eigen::VectorXd tau;         ///< torque on each coordinate (u* is its input_coordinates part)
  std::vector<double> params;  ///< lock angles
};
OperatingPoint operating_point(const Variant& variant, const gait::Gait& gait, double t,
                               const LinearizationOptions& options = {});

/// A, B at a given state and input (sizes checked; throws InvalidArgument).
LinearModel linearize(const Variant& variant, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                      const std::vector<double>& params = {});

/// A, B about the operating point at gait time t.
LinearModel linearize_at(const Variant& variant, const gait::Gait& gait, double t,
                         const LinearizationOptions& options = {});

/// The reduced under-actuated model of a free variant (thesis eq. 23–25): the actuated states
/// x_a = [q_a; q̇_a] (num_u each), the passive joints' state held at its operating value, and the
/// operating torque on the passive joints zero (physical) or, with the thesis torque, that torque
/// (u* = −g on every joint at t = 0). A is 2·num_u square, B is 2·num_u × num_u.
/// With a zero passive torque A, B come from the generated reduced_model kernel; with a non-zero
/// one they are the actuated block of the support phase's full-model Jacobian, which is the same
/// function of (x_a, u_a) with (q_u, q̇_u, τ_u) held.
LinearModel linearize_reduced_at(const Variant& free_variant, const Variant& phase_full, const gait::Gait& gait,
                                 double t, const LinearizationOptions& options = {});

/// The variant's state names: "q:<coordinate>" then "qd:<coordinate>".
std::vector<std::string> state_names(const Variant& variant);

}  // namespace bipedlqr
