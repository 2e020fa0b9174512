#include "runtime/riccati/coupled_care.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "runtime/common/format.h"

namespace bipedlqr {

using Eigen::MatrixXd;

void check_generator_matrix(const MatrixXd& L, std::string_view who) {
  const std::string w(who);
  if (L.rows() != L.cols() || L.rows() == 0)
    throw InvalidArgument(w + ": the transition rates must be a square, non-empty matrix (got " +
                          std::to_string(L.rows()) + "×" + std::to_string(L.cols()) + ")");
  if (!L.allFinite()) throw InvalidArgument(w + ": the transition rates must be finite");
  for (Eigen::Index i = 0; i < L.rows(); ++i) {
    double sum = 0, largest = 0;
    for (Eigen::Index j = 0; j < L.cols(); ++j) {
      if (i != j && L(i, j) < 0)
        throw InvalidArgument(w + ": the rate λ" + std::to_string(i + 1) + "," + std::to_string(j + 1) + " = " +
                              format_number(L(i, j)) + " is negative: a generator matrix has λᵢⱼ ≥ 0 for i ≠ j");
      sum += L(i, j), largest = std::max(largest, std::abs(L(i, j)));
    }
    if (std::abs(sum) > 1e-12 * largest)
      throw InvalidArgument(w + ": row " + std::to_string(i + 1) + " of the transition rates sums to " +
                            format_number(sum) + ": a generator matrix's rows sum to zero (λᵢᵢ = −Σ_{j≠i} λᵢⱼ)");
  }
}

CoupledCareResult solve_coupled_care(const std::vector<JumpMode>& modes, const MatrixXd& L,
                                     const CoupledCareOptions& o) {
  const char* who = "solve_coupled_care";
  if (modes.empty()) throw InvalidArgument(std::string(who) + ": no modes");
  check_generator_matrix(L, who);
  const auto M = static_cast<Eigen::Index>(modes.size());
  if (L.rows() != M)
    throw InvalidArgument(std::string(who) + ": " + std::to_string(M) + " modes but the rates are " +
                          std::to_string(L.rows()) + "×" + std::to_string(L.cols()));
  if (o.max_iterations < 1 || !(o.tolerance > 0) || !std::isfinite(o.tolerance))
    throw InvalidArgument(std::string(who) + ": max_iterations must be ≥ 1 and the tolerance finite and > 0");
  const Eigen::Index n = modes.front().A.rows();
  for (const JumpMode& m : modes)
    if (m.A.rows() != n || m.A.cols() != n || m.B.rows() != n || m.Q.rows() != n || m.Q.cols() != n ||
        m.R.rows() != m.B.cols() || m.R.cols() != m.B.cols())
      throw InvalidArgument(std::string(who) + ": mode '" + m.name + "' has the wrong sizes (every A is " +
                            std::to_string(n) + "×" + std::to_string(n) + ", Q like A, B n×m, R m×m)");

  std::vector<CareSolver> solvers;
  for (const JumpMode& m : modes) solvers.emplace_back(n, m.B.cols(), o.care);
  CoupledCareResult res;
  res.P.assign(modes.size(), MatrixXd::Zero(n, n));
  res.K.resize(modes.size());
  auto solve_mode = [&](std::size_t i, const MatrixXd& A, const MatrixXd& Q, int sweep) {
    CareSolver& s = solvers[i];
    s.compute(A, modes[i].B, Q, modes[i].R);
    if (s.info() != CareStatus::success)
      throw NoSolution(std::string(who) + ": mode '" + modes[i].name + "' has no stabilizing solution" +
                       (sweep ? " in sweep " + std::to_string(sweep) : std::string(" on its own")) + ": " +
                       s.result().message);
    res.K[i] = s.result().K;
    return s.result().P;
  };
  // Sweep 0: each mode's own CARE, the Λ = 0 solution.
  for (std::size_t i = 0; i < modes.size(); ++i) res.P[i] = solve_mode(i, modes[i].A, modes[i].Q, 0);
  const bool coupled = (L.array() != 0).any();
  MatrixXd A(n, n), Q(n, n);
  while (coupled) {
    if (res.iterations == o.max_iterations)
      throw NoSolution(std::string(who) + ": the coupled Riccati iteration did not converge in " +
                       std::to_string(o.max_iterations) + " sweeps (last relative change " +
                       format_number(res.last_change, 3) + ", tolerance " + format_number(o.tolerance, 3) + ")");
    ++res.iterations;
    res.last_change = 0;
    for (std::size_t i = 0; i < modes.size(); ++i) {
      const auto ii = static_cast<Eigen::Index>(i);
      A = modes[i].A;
      A.diagonal().array() += 0.5 * L(ii, ii);
      Q = modes[i].Q;
      for (Eigen::Index j = 0; j < M; ++j)
        if (j != ii && L(ii, j) != 0) Q += L(ii, j) * res.P[static_cast<std::size_t>(j)];
      Q = 0.5 * (Q + Q.transpose()).eval();
      MatrixXd P = solve_mode(i, A, Q, res.iterations);
      const double change = (P - res.P[i]).norm() / std::max(P.norm(), 1e-300);
      res.last_change = std::max(res.last_change, change);
      res.P[i] = std::move(P);
    }
    if (res.last_change <= o.tolerance) break;
  }
  for (std::size_t i = 0; i < modes.size(); ++i) {
    const JumpMode& m = modes[i];
    const MatrixXd& P = res.P[i];
    const MatrixXd AtP = m.A.transpose() * P;
    const MatrixXd PGP = P * m.B * m.R.llt().solve(m.B.transpose() * P);
    MatrixXd r = AtP + AtP.transpose() - PGP + m.Q;
    double scale = 2 * AtP.norm() + PGP.norm() + m.Q.norm();
    for (Eigen::Index j = 0; j < M; ++j) {
      const double l = L(static_cast<Eigen::Index>(i), j);
      r += l * res.P[static_cast<std::size_t>(j)];
      scale += std::abs(l) * res.P[static_cast<std::size_t>(j)].norm();
    }
    res.residual.push_back(scale > 0 ? r.norm() / scale : r.norm());
  }
  return res;
}

}  // namespace bipedlqr
