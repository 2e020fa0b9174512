#include "runtime/tvlqr/tracking_problem.h"

#include <cmath>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "runtime/common/error.h"
#include "runtime/common/format.h"

namespace bipedlqr::tvlqr {
namespace {

std::string where(const char* caller) { return std::string(caller) + ": "; }

void check_symmetric(const Eigen::MatrixXd& M, const char* name, const char* caller) {
  const double scale = std::max(M.cwiseAbs().maxCoeff(), 1e-300);
  if ((M - M.transpose()).cwiseAbs().maxCoeff() > 1e-10 * scale)
    throw InvalidArgument(where(caller) + name + " must be symmetric");
}

void check_semidefinite(const Eigen::MatrixXd& M, const char* name, const char* caller) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(M, Eigen::EigenvaluesOnly);
  const double norm = std::max(M.cwiseAbs().maxCoeff(), 1e-300);
  if (eig.eigenvalues().minCoeff() < -1e-10 * norm)
    throw InvalidArgument(where(caller) + name + " must be positive semidefinite (its smallest eigenvalue is " +
                          format_number(eig.eigenvalues().minCoeff()) + ")");
}

}  // namespace

void check_problem(const TrackingProblem& pr, const char* caller) {
  const Eigen::Index n = pr.Q.rows(), m = pr.R.rows();
  if (pr.stages.empty()) throw InvalidArgument(where(caller) + "the horizon is empty");
  if (n < 1 || pr.Q.cols() != n) throw InvalidArgument(where(caller) + "Q must be square and non-empty");
  if (m < 1 || pr.R.cols() != m) throw InvalidArgument(where(caller) + "R must be square and non-empty");
  if (pr.P_final.rows() != n || pr.P_final.cols() != n)
    throw InvalidArgument(where(caller) + "the terminal weight must be " + std::to_string(n) + "×" + std::to_string(n));
  if (pr.p_final.size() != 0 && pr.p_final.size() != n)
    throw InvalidArgument(where(caller) + "the terminal linear term needs " + std::to_string(n) + " entries (or none)");
  if (!pr.Q.allFinite() || !pr.R.allFinite() || !pr.P_final.allFinite() || !pr.p_final.allFinite())
    throw InvalidArgument(where(caller) + "Q, R and the terminal weight must be finite");
  check_symmetric(pr.Q, "Q", caller);
  check_symmetric(pr.R, "R", caller);
  check_symmetric(pr.P_final, "the terminal weight", caller);
  const Eigen::LLT<Eigen::MatrixXd> llt_r(pr.R);
  const double r_norm = pr.R.cwiseAbs().maxCoeff();
  if (llt_r.info() != Eigen::Success || !(r_norm > 0) ||
      llt_r.matrixL().toDenseMatrix().diagonal().cwiseAbs2().minCoeff() <= 1e-14 * r_norm)
    throw InvalidArgument(where(caller) + "R must be positive definite (it is singular or indefinite)");
  check_semidefinite(pr.Q, "Q", caller);
  check_semidefinite(pr.P_final, "the terminal weight", caller);
  for (size_t k = 0; k < pr.stages.size(); ++k) {
    const DiscreteStage& s = pr.stages[k];
    if (s.A.rows() != n || s.A.cols() != n || s.B.rows() != n || s.B.cols() != m || s.c.size() != n)
      throw InvalidArgument(where(caller) + "stage " + std::to_string(k) + " has the wrong size (A " +
                            std::to_string(n) + "×" + std::to_string(n) + ", B " + std::to_string(n) + "×" +
                            std::to_string(m) + ", c " + std::to_string(n) + " expected)");
    if (!s.A.allFinite() || !s.B.allFinite() || !s.c.allFinite())
      throw InvalidArgument(where(caller) + "stage " + std::to_string(k) + " is not finite");
  }
}

double TrackingPolicy::predicted_cost(const Eigen::VectorXd& dx0) const {
  if (P.empty() || dx0.size() != P.front().rows())
    throw InvalidArgument("TrackingPolicy::predicted_cost: the initial deviation has the wrong size");
  return dx0.dot(P.front() * dx0) + 2 * p.front().dot(dx0) + s.front();
}

TrackingPolicy solve_riccati_recursion(const TrackingProblem& pr) {
  check_problem(pr, "solve_riccati_recursion");
  const Eigen::Index N = pr.horizon(), n = pr.num_states(), m = pr.num_inputs();
  TrackingPolicy out;
  out.K.resize(static_cast<size_t>(N));
  out.feedforward.resize(static_cast<size_t>(N));
  out.P.resize(static_cast<size_t>(N + 1));
  out.p.resize(static_cast<size_t>(N + 1));
  out.s.resize(static_cast<size_t>(N + 1));
  out.P.back() = pr.P_final;
  out.p.back() = pr.p_final.size() ? pr.p_final : Eigen::VectorXd::Zero(n);
  out.s.back() = 0;
  Eigen::MatrixXd PB(n, m), S(m, m), Acl(n, n);
  Eigen::VectorXd w(n), e(n);
  Eigen::LDLT<Eigen::MatrixXd> ldlt(m);
  for (Eigen::Index k = N - 1; k >= 0; --k) {
    const auto ku = static_cast<size_t>(k);
    const DiscreteStage& st = pr.stages[ku];
    const Eigen::MatrixXd& Pn = out.P[ku + 1];
    const Eigen::VectorXd& pn = out.p[ku + 1];
    PB.noalias() = Pn * st.B;
    S = pr.R;
    S.noalias() += st.B.transpose() * PB;
    ldlt.compute(S);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-14 * S.cwiseAbs().maxCoeff()))
      throw NoSolution("solve_riccati_recursion: R + BᵀPB is not positive definite at stage " + std::to_string(k));
    out.K[ku] = ldlt.solve(PB.transpose() * st.A);
    w.noalias() = Pn * st.c;
    w += pn;
    out.feedforward[ku] = ldlt.solve(st.B.transpose() * w);
    const Eigen::MatrixXd& K = out.K[ku];
    const Eigen::VectorXd& kf = out.feedforward[ku];
    Acl = st.A;
    Acl.noalias() -= st.B * K;
    Eigen::MatrixXd P = pr.Q;
    P.noalias() += st.A.transpose() * (Pn * Acl);
    out.P[ku] = 0.5 * (P + P.transpose());
    e = st.c;
    e.noalias() -= st.B * kf;
    const Eigen::VectorXd Pe = Pn * e;
    out.p[ku] = K.transpose() * (pr.R * kf) + Acl.transpose() * (Pe + pn);
    out.s[ku] = out.s[ku + 1] + kf.dot(pr.R * kf) + e.dot(Pe) + 2 * pn.dot(e);
  }
  return out;
}

TrackingTrajectory roll_out(const TrackingProblem& pr, const TrackingPolicy& policy, const Eigen::VectorXd& dx0) {
  if (dx0.size() != pr.num_states() || policy.K.size() != pr.stages.size())
    throw InvalidArgument("roll_out: the initial deviation or the policy does not fit the problem");
  TrackingTrajectory t;
  t.dx.push_back(dx0);
  for (size_t k = 0; k < pr.stages.size(); ++k) {
    const DiscreteStage& st = pr.stages[k];
    t.du.push_back(-policy.K[k] * t.dx.back() - policy.feedforward[k]);
    t.dx.push_back(st.A * t.dx.back() + st.B * t.du.back() + st.c);
  }
  t.cost = trajectory_cost(pr, dx0, t.du);
  return t;
}

double trajectory_cost(const TrackingProblem& pr, const Eigen::VectorXd& dx0, const std::vector<Eigen::VectorXd>& du) {
  if (dx0.size() != pr.num_states() || du.size() != pr.stages.size())
    throw InvalidArgument("trajectory_cost: the initial deviation or the inputs do not fit the problem");
  Eigen::VectorXd x = dx0;
  double cost = 0;
  for (size_t k = 0; k < du.size(); ++k) {
    if (du[k].size() != pr.num_inputs())
      throw InvalidArgument("trajectory_cost: input " + std::to_string(k) + " has the wrong size");
    cost += x.dot(pr.Q * x) + du[k].dot(pr.R * du[k]);
    x = pr.stages[k].A * x + pr.stages[k].B * du[k] + pr.stages[k].c;
  }
  return cost + x.dot(pr.P_final * x) + (pr.p_final.size() ? 2 * pr.p_final.dot(x) : 0.0);
}

}  // namespace bipedlqr::tvlqr
