#include "runtime/walk/impact.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include <cmath>
#include <vector>

#include "runtime/common/error.h"

namespace bipedlqr {

namespace {

// Models of at most this many coordinates take the allocation-free path.
constexpr int kSmallCapacity = 10;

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

namespace {

// D_e and E into matrices of type M (a fixed-capacity type for small models: no allocation).
template <class M>
void fill_extended(const Variant& v, const double* q, const double* p, M& De, M& E) {
  const int n = v.num_q;
  De.setZero(n + 2, n + 2);
  E.resize(2, n + 2);
  // The kernels write row-major blocks; D is symmetric, J_c and J_s are read row by row.
  double D[kSmallCapacity * kSmallCapacity], Jc[2 * kSmallCapacity], Js[2 * kSmallCapacity];
  std::vector<double> big;
  double *Dp = D, *Jcp = Jc, *Jsp = Js;
  if (n > kSmallCapacity) {
    big.resize(static_cast<std::size_t>(n) * static_cast<std::size_t>(n + 4));
    Dp = big.data(), Jcp = Dp + n * n, Jsp = Jcp + 2 * n;
  }
  v.mass_matrix(q, p, Dp);
  v.com_jacobian(q, p, Jcp);
  v.swing_foot_jacobian(q, p, Jsp);
  const double m = v.total_mass(p);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) De(i, j) = Dp[i * n + j];
  for (int r = 0; r < 2; ++r)
    for (int j = 0; j < n; ++j) {
      De(n + r, j) = De(j, n + r) = m * Jcp[r * n + j];
      E(r, j) = Jsp[r * n + j];
    }
  De(n, n) = De(n + 1, n + 1) = m;
  E(0, n) = E(1, n + 1) = 1, E(0, n + 1) = E(1, n) = 0;
}

template <class M, class V>
ImpactResult solve_impact(const Variant& v, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const double* p,
                          const int* R) {
  const char* fn = "impact_map";
  const int n = v.num_q;
  M De, E;
  fill_extended(v, q.data(), p, De, E);
  V qde_minus = V::Zero(n + 2);
  qde_minus.head(n) = qd;
  // Block elimination of the KKT system with D_e ≻ 0: q̇_e⁺ = q̇_e⁻ + D_e⁻¹ Eᵀ F and E q̇_e⁺ = 0, so
  // (E D_e⁻¹ Eᵀ) F = −E q̇_e⁻; E has full row rank (its I₂ block), so the 2×2 system is SPD.
  const Eigen::LLT<M> llt(De);
  if (llt.info() != Eigen::Success)
    throw NoSolution(std::string(fn) + ": the extended mass matrix of " + v.name + " is not positive definite");
  const M DinvEt = llt.solve(E.transpose());
  const Eigen::Matrix2d Lambda = E * DinvEt;
  const Eigen::LLT<Eigen::Matrix2d> llt2(Lambda);
  if (llt2.info() != Eigen::Success)
    throw NoSolution(std::string(fn) + ": E D_e⁻¹ Eᵀ of " + v.name + " is not positive definite");

  ImpactResult r;
  const Eigen::Vector2d Eq = E * qde_minus;
  r.impulse = llt2.solve(-Eq);
  const V qde_plus = qde_minus + DinvEt * r.impulse;
  r.qd_e_plus = qde_plus;
  r.kinetic_energy_before = 0.5 * qde_minus.dot(De * qde_minus);
  r.kinetic_energy_after = 0.5 * qde_plus.dot(De * qde_plus);
  // R is a small integer matrix: apply it entry by entry (without R the caller relabels q̇_e⁺).
  r.q_plus.resize(n), r.qd_plus.resize(n);
  for (int i = 0; i < n; ++i) {
    double a = 0, b = 0;
    if (R) {
      for (int j = 0; j < n; ++j)
        if (const int c = R[i * n + j]) a += c * q[j], b += c * qde_plus[j];
    } else {
      a = q[i], b = qde_plus[i];
    }
    r.q_plus[i] = a, r.qd_plus[i] = b;
  }
  double P[2 * (kSmallCapacity + 2)];
  std::vector<double> big;
  double* Pp = P;
  if (v.num_points > kSmallCapacity + 2) big.resize(2 * static_cast<std::size_t>(v.num_points)), Pp = big.data();
  v.joint_positions(q.data(), p, Pp);
  r.touchdown_point = {Pp[2 * (v.num_points - 1)], Pp[2 * (v.num_points - 1) + 1]};
  return r;
}

}  // namespace

Eigen::MatrixXd extended_mass_matrix(const Variant& v, const Eigen::VectorXd& q, const double* p) {
  check_pose("extended_mass_matrix", v, q, p);
  Eigen::MatrixXd De, E;
  fill_extended(v, q.data(), p, De, E);
  return De;
}

Eigen::MatrixXd swing_foot_extended_jacobian(const Variant& v, const Eigen::VectorXd& q, const double* p) {
  check_pose("swing_foot_extended_jacobian", v, q, p);
  Eigen::MatrixXd De, E;
  fill_extended(v, q.data(), p, De, E);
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
  // Small models (every walker so far) on fixed-capacity matrices, without allocation.
  using SmallMatrix =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kSmallCapacity + 2, kSmallCapacity + 2>;
  using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kSmallCapacity + 2, 1>;
  ImpactResult r = n <= kSmallCapacity
                       ? solve_impact<SmallMatrix, SmallVector>(v, q, qd, p, v.touchdown_relabel)
                       : solve_impact<Eigen::MatrixXd, Eigen::VectorXd>(v, q, qd, p, v.touchdown_relabel);
  r.phase = r.variant = v.touchdown_phase;
  return r;
}

ImpactResult impact_map(const Model& model, const Variant& v, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                        const double* p) {
  if (v.kind != VariantKind::locked) return impact_map(v, q, qd, p);
  const char* fn = "impact_map";
  check_pose(fn, v, q, p);
  const int n = v.num_q;
  if (qd.size() != n || !qd.allFinite())
    throw InvalidArgument(std::string(fn) + ": qd needs " + std::to_string(n) + " finite values for " + v.name);
  if (v.num_passive != 1) throw InvalidArgument(std::string(fn) + ": variant " + v.name + " locks more than one joint");
  const Variant& full = find_variant(model, v.phase);
  if (!full.touchdown_relabel || !full.touchdown_phase)
    throw InvalidArgument(std::string(fn) + ": support phase " + full.name + " has no touchdown relabelling");
  const Variant& next_full = find_variant(model, full.touchdown_phase);
  const std::string joint = v.passive_names[0];
  const int N = full.num_q;
  auto index_in = [&](const Variant& of, const std::string& name) {
    for (int i = 0; i < of.num_q; ++i)
      if (name == of.coordinate_names[i]) return i;
    return -1;
  };
  const int j_old = index_in(full, joint), j_new = index_in(next_full, joint);
  if (j_old < 0 || j_new < 0)
    throw InvalidArgument(std::string(fn) + ": the locked joint " + joint + " of " + v.name +
                          " is not a coordinate of " + (j_old < 0 ? full.name : next_full.name) +
                          " (a point foot's ankle is a coordinate only while it stands)");
  // The impact of the locked model itself: its joint takes no part (its rate is zero throughout).
  using SmallMatrix =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kSmallCapacity + 2, kSmallCapacity + 2>;
  using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kSmallCapacity + 2, 1>;
  ImpactResult r = n <= kSmallCapacity ? solve_impact<SmallMatrix, SmallVector>(v, q, qd, p, nullptr)
                                       : solve_impact<Eigen::MatrixXd, Eigen::VectorXd>(v, q, qd, p, nullptr);
  // Back into the phase's coordinates (the lock angle p[0] put back, its rate 0), relabelled with
  // the phase's R, and the locked joint taken out again.
  Eigen::VectorXd qf(N), qdf(N);
  for (int i = 0; i < N; ++i) {
    if (i == j_old) {
      qf[i] = p[0], qdf[i] = 0;
      continue;
    }
    const int c = index_in(v, full.coordinate_names[i]);
    if (c < 0)
      throw InvalidArgument(std::string(fn) + ": " + v.name + " has no coordinate " + full.coordinate_names[i]);
    qf[i] = r.q_plus[c], qdf[i] = r.qd_plus[c];
  }
  const Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> R(full.touchdown_relabel,
                                                                                                N, N);
  const Eigen::VectorXd q_to = R.cast<double>() * qf, qd_to = R.cast<double>() * qdf;
  if (std::abs(qd_to[j_new]) > 1e-12 * (1 + qdf.cwiseAbs().maxCoeff()))
    throw InvalidArgument(std::string(fn) + ": the locked joint " + joint + " would move after the relabelling");
  const std::string next_name = std::string(full.touchdown_phase) + "_locked_" + joint;
  const Variant& next = find_variant(model, next_name);
  r.phase = full.touchdown_phase;
  r.variant = next_name;
  r.lock_angle = q_to[j_new];
  r.q_plus.resize(next.num_q), r.qd_plus.resize(next.num_q);
  for (int c = 0; c < next.num_q; ++c) {
    const int i = index_in(next_full, next.coordinate_names[c]);
    r.q_plus[c] = q_to[i], r.qd_plus[c] = qd_to[i];
  }
  return r;
}

}  // namespace bipedlqr
