// The walking gait of one single-support phase (SSP): a cubic path polynomial per joint between
// boundary conditions (Leines 2010, section 2.1.4, eq. 2–4) or a designed gait's Bézier polynomial
// per joint (runtime/gait_design/), and the mirror of a gait onto the other leg (section 2.4: "the
// right and left SSPs trajectories are mirror images of one another"). The thesis' own conditions
// (Table 4) are in runtime/preset/thesis.h.
//
// Units: angles in rad, velocities in rad/s, accelerations in rad/s², times in s. Joint angles are
// the relative joint angles of the gait tables (thesis eq. 1).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "runtime/gait/path_polynomial.h"

namespace bipedlqr::gait {

/// What defines the gait of one SSP. The boundary conditions of thesis eq. (2) for each joint,
/// t₀ = 0: all four vectors have one entry per joint name, in the order of joint_names. Names are
/// free strings, so a model with other joint names supplies its own conditions.
///
/// A designed gait (`bipedlqr gait design`) gives instead the Bézier coefficients of each joint in
/// the phase s = t/t_f (`bezier`, one row per joint); its boundary conditions are then its own at
/// the duration it was designed for (q0 = α_0, qf = α_M, qd0 = M(α_1 − α_0)/T, qdf = M(α_M −
/// α_{M−1})/T, T = `duration`), kept for the reports that print them.
struct GaitConditions {
  std::vector<std::string> joint_names;
  Eigen::VectorXd q0;   ///< initial angle q(0), rad
  Eigen::VectorXd qf;   ///< final angle q(t_f), rad
  Eigen::VectorXd qd0;  ///< initial velocity q̇(0), rad/s
  Eigen::VectorXd qdf;  ///< final velocity q̇(t_f), rad/s
  /// Bézier coefficients α_0 … α_M (rad), joints × (M + 1) with 1 ≤ M ≤ kMaxBezierDegree; empty
  /// for the cubic gait of the boundary conditions.
  Eigen::MatrixXd bezier;
  /// The SSP duration t_f (s) a Bézier gait was designed for (> 0); 0 for a cubic gait, which fits
  /// any t_f. A Bézier gait evaluated at another t_f is the same path at another speed.
  double duration = 0;

  bool is_bezier() const { return bezier.size() > 0; }
};

/// The boundary conditions of Bézier coefficients at duration T (q0, qf, qd0, qdf as above), the
/// joints named `joint_names`. Throws InvalidArgument as validate_gait_conditions.
GaitConditions bezier_conditions(std::vector<std::string> joint_names, Eigen::MatrixXd bezier, double duration);

/// Throws InvalidArgument (message starts with `caller`) unless: at least one joint; names
/// non-empty and unique; q0, qf, qd0, qdf all of size joint_names.size(); every value finite; for a
/// Bézier gait, one row per joint, a degree in [1, kMaxBezierDegree] and a duration > 0.
void validate_gait_conditions(const GaitConditions& conditions, std::string_view caller);

/// Swaps every occurrence of "right" and "left" in a joint name ("right_knee" ↔ "left_knee");
/// a name with neither is returned unchanged.
std::string mirror_joint_name(std::string_view name);

/// The mirrored gait: the same numbers, each joint name passed through mirror_joint_name. Throws
/// InvalidArgument if the conditions are invalid (validate_gait_conditions) or the mirrored names
/// collide.
GaitConditions mirror(const GaitConditions& conditions);

/// The same conditions with the joints in the order `joint_order` (e.g. a model's coordinate
/// order). `joint_order` must be a permutation of conditions.joint_names; throws InvalidArgument
/// otherwise, naming the missing or extra joint.
GaitConditions reorder(const GaitConditions& conditions, const std::vector<std::string>& joint_order);

/// The gait of one SSP: a CubicPath per joint solved from the conditions and the duration t_f, or
/// the conditions' Bézier path per joint over t_f.
/// Evaluation is allocation-free through the Ref overloads; the polynomials extrapolate outside
/// [0, t_f] (Reference clamps; see reference.h).
class Gait {
 public:
  /// Throws InvalidArgument if the conditions are invalid or duration (t_f, s) is ≤ 0 or not
  /// finite.
  Gait(GaitConditions conditions, double duration);

  int num_joints() const { return static_cast<int>(paths_.size()); }
  double duration() const { return duration_; }
  const std::vector<std::string>& joint_names() const { return conditions_.joint_names; }
  const GaitConditions& conditions() const { return conditions_; }
  /// The path of joint j, 0 ≤ j < num_joints() (unchecked).
  const JointPath& path(int j) const { return paths_[static_cast<std::size_t>(j)]; }
  /// Index of a joint by name; throws InvalidArgument if there is none.
  int joint_index(std::string_view name) const;

  /// q(t), q̇(t), q̈(t) (analytic) into vectors of size num_joints(); throws InvalidArgument if t is
  /// not finite or a vector has the wrong size.
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                Eigen::Ref<Eigen::VectorXd> qdd) const;
  Eigen::VectorXd position(double t) const;
  /// The analytic derivative of position() (not the thesis' tabulated backward differences).
  Eigen::VectorXd velocity(double t) const;
  /// The analytic second derivative of position().
  Eigen::VectorXd acceleration(double t) const;

 private:
  GaitConditions conditions_;
  double duration_;
  std::vector<JointPath> paths_;
};

}  // namespace bipedlqr::gait
