#include "runtime/walk/impact.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include "runtime/common/error.h"

namespace bipedlqr {

namespace {

using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

void check_pose(const char* fn, const Variant& v, const Eigen::VectorXd& q, const double* p) {
  if (q.size() != v.num_q)
    throw InvalidArgument(std::string(fn) + ": q has " + std::to_string(q.size()) + " values, variant " + v.name +
                          " has " + std::to_string(v.num_q) + " coordinates");
  if (!q.allFinite()) throw InvalidArgument(std::string(fn) + ": q is not finite");
  if (v.num_p > 0 && !p)
    throw InvalidArgument(std::string(fn) + ": variant " + v.name + " needs its " + std::to_string(v.num_p) +
                          " run-time parameters p");
  if (!v.swing_foot_jacobian || !v.com_jacobian || !v.total_mass)
    throw InvalidArgument(std::string(fn) + ": variant " + v.name + " has no swing-foot or centre-of-mass Jacobian");
}

}  // namespace

Eigen::MatrixXd extended_mass_matrix(const Variant& v, const Eigen::VectorXd& q, const double* p) {
  check_pose("extended_mass_matrix", v, q, p);
  const int n = v.num_q;
  RowMat D(n, n), Jc(2, n);
  v.mass_matrix(q.data(), p, D.data());
  v.com_jacobian(q.data(), p, Jc.data());
  const double m = v.total_mass(p);
  Eigen::MatrixXd De = Eigen::MatrixXd::Zero(n + 2, n + 2);
  De.topLeftCorner(n, n) = D;
  De.topRightCorner(n, 2) = m * Jc.transpose();
  De.bottomLeftCorner(2, n) = m * Jc;
  De.bottomRightCorner(2, 2) = m * Eigen::Matrix2d::Identity();
  return De;
}

Eigen::MatrixXd swing_foot_extended_jacobian(const Variant& v, const Eigen::VectorXd& q, const double* p) {
  check_pose("swing_foot_extended_jacobian", v, q, p);
  const int n = v.num_q;
  RowMat Js(2, n);
  v.swing_foot_jacobian(q.data(), p, Js.data());
  Eigen::MatrixXd E(2, n + 2);
  E.leftCols(n) = Js;
  E.rightCols(2) = Eigen::Matrix2d::Identity();
  return E;
}

ImpactResult impact_map(const Variant& v, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const double* p) {
  const char* fn = "impact_map";
  check_pose(fn, v, q, p);
  const int n = v.num_q;
  if (qd.size() != n)
    throw InvalidArgument(std::string(fn) + ": qd has " + std::to_string(qd.size()) + " values, variant " + v.name +
                          " has " + std::to_string(n) + " coordinates");
  if (!qd.allFinite()) throw InvalidArgument(std::string(fn) + ": qd is not finite");
  if (!v.touchdown_relabel || !v.touchdown_phase)
    throw InvalidArgument(std::string(fn) + ": variant " + v.name +
                          " has no touchdown relabelling (a locked variant's coordinates are not its phase's)");

  const Eigen::MatrixXd De = extended_mass_matrix(v, q, p);
  const Eigen::MatrixXd E = swing_foot_extended_jacobian(v, q, p);
  Eigen::VectorXd qde_minus = Eigen::VectorXd::Zero(n + 2);
  qde_minus.head(n) = qd;
  // Block elimination of the KKT system with D_e ≻ 0: q̇_e⁺ = q̇_e⁻ + D_e⁻¹ Eᵀ F and E q̇_e⁺ = 0, so
  // (E D_e⁻¹ Eᵀ) F = −E q̇_e⁻; E has full row rank (its I₂ block), so the 2×2 system is SPD.
  const Eigen::LLT<Eigen::MatrixXd> llt(De);
  if (llt.info() != Eigen::Success)
    throw NoSolution(std::string(fn) + ": the extended mass matrix of " + v.name + " is not positive definite");
  const Eigen::MatrixXd DinvEt = llt.solve(E.transpose());
  const Eigen::Matrix2d Lambda = E * DinvEt;
  const Eigen::LLT<Eigen::Matrix2d> llt2(Lambda);
  if (llt2.info() != Eigen::Success)
    throw NoSolution(std::string(fn) + ": E D_e⁻¹ Eᵀ of " + v.name + " is not positive definite");

  ImpactResult r;
  r.phase = v.touchdown_phase;
  r.impulse = llt2.solve(-(E * qde_minus));
  r.qd_e_plus = qde_minus + DinvEt * r.impulse;
  r.kinetic_energy_before = 0.5 * qde_minus.dot(De * qde_minus);
  r.kinetic_energy_after = 0.5 * r.qd_e_plus.dot(De * r.qd_e_plus);
  const Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> R(v.touchdown_relabel, n,
                                                                                                n);
  const Eigen::MatrixXd Rd = R.cast<double>();
  r.q_plus = Rd * q;
  r.qd_plus = Rd * r.qd_e_plus.head(n);
  Eigen::VectorXd P(2 * v.num_points);
  v.joint_positions(q.data(), p, P.data());
  r.touchdown_point = P.tail<2>();
  return r;
}

}  // namespace bipedlqr
