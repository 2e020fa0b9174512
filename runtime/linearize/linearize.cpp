#include "runtime/linearize/linearize.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "runtime/common/enum_names.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/gait/gait_samples.h"

namespace bipedlqr {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

namespace {
constexpr EnumName<OperatingTorque> kOperatingTorqueNames[] = {{OperatingTorque::inverse_dynamics, "inverse-dynamics"},
                                                               {OperatingTorque::gravity, "gravity"},
                                                               {OperatingTorque::zero, "zero"},
                                                               {OperatingTorque::thesis, "thesis"}};
}  // namespace

const char* to_string(OperatingTorque torque) { return enum_to_string(kOperatingTorqueNames, torque); }

OperatingTorque parse_operating_torque(std::string_view name, std::string_view what) {
  return parse_enum(kOperatingTorqueNames, name, what);
}

std::vector<std::string> state_names(const Variant& v) {
  std::vector<std::string> s;
  for (int i = 0; i < v.num_q; ++i) s.push_back(std::string("q:") + v.coordinate_names[i]);
  for (int i = 0; i < v.num_q; ++i) s.push_back(std::string("qd:") + v.coordinate_names[i]);
  return s;
}

namespace {

std::vector<std::string> input_names(const Variant& v) {
  return std::vector<std::string>(v.input_names, v.input_names + v.num_u);
}

// Gait joint index of each name, or a clear error.
int gait_index(const gait::Gait& g, const std::string& joint, const char* caller) {
  for (int i = 0; i < g.num_joints(); ++i)
    if (g.joint_names()[i] == joint) return i;
  throw InvalidArgument(std::string(caller) + ": the gait has no joint '" + joint + "'");
}

}  // namespace

OperatingPoint operating_point(const Variant& v, const gait::Gait& g, double t, const LinearizationOptions& opt) {
  const char* fn = "operating_point";
  if (!std::isfinite(t) || t < 0 || t > g.duration() * (1 + 1e-12))
    throw InvalidArgument(std::string(fn) + ": time " + format_number(t) + " s lies outside the gait [0, " +
                          format_number(g.duration()) + "] s");
  VectorXd q(g.num_joints()), qd(g.num_joints()), qdd(g.num_joints());
  if (opt.torque == OperatingTorque::thesis) {
    if (!(opt.step > 0) || !std::isfinite(opt.step))
      throw InvalidArgument(std::string(fn) + ": the thesis operating torque needs the sampling step Δ > 0 (got " +
                            format_number(opt.step) + ")");
    gait::GaitSamples s = gait::sample_gait(g, opt.step);
    const double k_real = t / s.grid.step;
    const int k = static_cast<int>(std::lround(k_real));
    if (std::abs(k_real - k) > 1e-9 * std::max(1.0, k_real))
      throw InvalidArgument(std::string(fn) + ": the thesis operating torque needs a step instant kΔ (Δ = " +
                            format_number(s.grid.step) + " s); got t = " + format_number(t) + " s");
    q = s.position.row(k).transpose();
    qd = s.backward_velocity.row(k).transpose();
    qdd = s.backward_acceleration.row(k).transpose();
  } else {
    g.evaluate(t, q, qd, qdd);
  }
  OperatingPoint op;
  op.q.resize(v.num_q), op.qd.resize(v.num_q), op.qdd.resize(v.num_q);
  for (int i = 0; i < v.num_q; ++i) {
    int j = gait_index(g, v.coordinate_names[i], fn);
    op.q[i] = q[j], op.qd[i] = qd[j], op.qdd[i] = qdd[j];
  }
  for (int k = 0; k < v.num_p; ++k) {
    std::string name = v.param_names[k];
    if (name.rfind("lock:", 0) != 0)
      throw InvalidArgument(std::string(fn) + ": variant " + v.name + " has a run-time parameter '" + name +
                            "' that is not a lock angle (symbolic-parameter kernels are not supported here)");
    op.params.push_back(opt.lock_angle ? *opt.lock_angle : q[gait_index(g, name.substr(5), fn)]);
  }
  const double* p = op.params.empty() ? nullptr : op.params.data();
  op.tau = VectorXd::Zero(v.num_q);
  switch (opt.torque) {
    case OperatingTorque::inverse_dynamics:
      v.inverse_dynamics(op.q.data(), op.qd.data(), op.qdd.data(), p, op.tau.data());
      break;
    case OperatingTorque::gravity:
      v.gravity(op.q.data(), p, op.tau.data());
      break;
    case OperatingTorque::zero:
      break;
    case OperatingTorque::thesis:
      v.inverse_dynamics(op.q.data(), op.qd.data(), op.qdd.data(), p, op.tau.data());
      op.tau = -op.tau;
      break;
  }
  return op;
}

LinearModel linearize(const Variant& v, const VectorXd& x, const VectorXd& u, const std::vector<double>& params) {
  const int n = v.num_q, nx = 2 * n, m = v.num_u;
  if (x.size() != nx || u.size() != m || static_cast<int>(params.size()) != v.num_p)
    throw InvalidArgument("linearize(" + std::string(v.name) + "): x needs " + std::to_string(nx) + " entries (got " +
                          std::to_string(x.size()) + "), u " + std::to_string(m) + " (got " + std::to_string(u.size()) +
                          "), params " + std::to_string(v.num_p) + " (got " + std::to_string(params.size()) + ")");
  if (!x.allFinite() || !u.allFinite())
    throw InvalidArgument("linearize(" + std::string(v.name) + "): non-finite x or u");
  RowMat A(nx, nx), B(nx, m);
  v.dynamics_jacobian(x.data(), x.data() + n, u.data(), params.empty() ? nullptr : params.data(), A.data(), B.data());
  LinearModel lm;
  lm.A = A;
  lm.B = B;
  lm.x_star = x;
  lm.u_star = u;
  lm.tau_star = VectorXd::Zero(n);
  for (int k = 0; k < m; ++k) lm.tau_star[v.input_coordinates[k]] = u[k];
  lm.state_names = state_names(v);
  lm.input_names = input_names(v);
  lm.params = params;
  return lm;
}

LinearModel linearize_at(const Variant& v, const gait::Gait& g, double t, const LinearizationOptions& opt) {
  OperatingPoint op = operating_point(v, g, t, opt);
  VectorXd x(2 * v.num_q), u(v.num_u);
  x << op.q, op.qd;
  for (int k = 0; k < v.num_u; ++k) u[k] = op.tau[v.input_coordinates[k]];
  LinearModel lm = linearize(v, x, u, op.params);
  lm.tau_star = op.tau;
  return lm;
}

LinearModel linearize_reduced_at(const Variant& fv, const Variant& full, const gait::Gait& g, double t,
                                 const LinearizationOptions& opt) {
  const std::string fn = "linearize_reduced_at(" + std::string(fv.name) + ")";
  if (fv.kind != VariantKind::free || !fv.reduced_model) throw InvalidArgument(fn + ": not a free variant");
  if (full.kind != VariantKind::full || std::string(full.phase) != fv.phase)
    throw InvalidArgument(fn + ": '" + full.name + "' is not the full model of phase " + fv.phase);
  const int n = fv.num_q, na = fv.num_u;
  for (int i = 0; i < n; ++i)
    if (std::string(fv.coordinate_names[i]) != full.coordinate_names[i])
      throw InvalidArgument(fn + ": coordinate order differs from " + full.name);
  // The operating torque on every joint, from the full model (the passive joint included).
  OperatingPoint op = operating_point(full, g, t, opt);
  const bool physical = opt.torque != OperatingTorque::thesis;
  LinearModel lm;
  lm.reduced = true;
  lm.x_star.resize(2 * na);
  lm.u_star.resize(na);
  for (int k = 0; k < na; ++k) {
    const int c = fv.input_coordinates[k];
    lm.x_star[k] = op.q[c], lm.x_star[na + k] = op.qd[c];
    lm.u_star[k] = op.tau[c];
    lm.state_names.push_back(std::string("q:") + fv.coordinate_names[c]);
    lm.input_names.push_back(fv.coordinate_names[c]);
  }
  for (int k = 0; k < na; ++k)
    lm.state_names.push_back(std::string("qd:") + fv.coordinate_names[fv.input_coordinates[k]]);
  lm.tau_star = op.tau;
  lm.A = MatrixXd::Zero(2 * na, 2 * na);
  lm.B = MatrixXd::Zero(2 * na, na);
  lm.A.topRightCorner(na, na).setIdentity();
  if (physical) {
    // τ_u = 0: q̈_a = D̄⁻¹(τ_a − b̄), so ∂q̈_a/∂q_k = −D̄⁻¹(∂D̄/∂q_k q̈_a + ∂b̄/∂q_k), ∂q̈_a/∂q̇_k = −D̄⁻¹ ∂b̄/∂q̇_k.
    lm.tau_star = op.tau;
    for (int i = 0; i < n; ++i)
      if (std::find(fv.input_coordinates, fv.input_coordinates + na, i) == fv.input_coordinates + na)
        lm.tau_star[i] = 0;
    RowMat Db(na, na), dbq(na, na), dbqd(na, na);
    VectorXd bb(na);
    std::vector<double> dD(static_cast<size_t>(na) * na * na);
    fv.reduced_model(op.q.data(), op.qd.data(), nullptr, Db.data(), bb.data(), dD.data(), dbq.data(), dbqd.data());
    Eigen::LDLT<MatrixXd> ldlt(Db);
    VectorXd qdda = ldlt.solve(lm.u_star - bb);
    MatrixXd Jq(na, na);
    for (int k = 0; k < na; ++k) {
      Eigen::Map<RowMat> dDk(dD.data() + static_cast<size_t>(k) * na * na, na, na);
      Jq.col(k) = dDk * qdda + dbq.col(k);
    }
    lm.A.bottomLeftCorner(na, na) = -ldlt.solve(Jq);
    lm.A.bottomRightCorner(na, na) = -ldlt.solve(MatrixXd(dbqd));
    lm.B.bottomRows(na) = ldlt.solve(MatrixXd::Identity(na, na));
  } else {
    // Thesis operating torque on the passive joint too: the actuated block of the full model's
    // Jacobian at (x*, τ*), the passive state and torque held.
    VectorXd x(2 * n);
    x << op.q, op.qd;
    LinearModel fl = linearize(full, x, op.tau);
    std::vector<int> rows, cols;
    for (int k = 0; k < na; ++k) rows.push_back(fv.input_coordinates[k]);
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 2; ++c)
        for (int i = 0; i < na; ++i)
          for (int j = 0; j < na; ++j) lm.A(r * na + i, c * na + j) = fl.A(r * n + rows[i], c * n + rows[j]);
    for (int i = 0; i < na; ++i)
      for (int j = 0; j < na; ++j) lm.B(na + i, j) = fl.B(n + rows[i], rows[j]);
  }
  return lm;
}

}  // namespace bipedlqr
