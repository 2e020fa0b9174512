#include "runtime/tvlqr/kkt_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include <Eigen/Cholesky>

extern "C" {
#include <suitesparse/ldl.h>
}

#include "runtime/common/error.h"

namespace bipedlqr::tvlqr {
namespace {

// Every stored entry of the full symmetric KKT matrix, in one fixed order: the analysis records
// their positions, a factorization writes their values in the same order.
template <class Sink>
void for_each_entry(const KktSolver& s, Eigen::Index n, Eigen::Index m, const TrackingProblem* pr,
                    const Eigen::VectorXd* w, double terminal_shift, Sink&& sink) {
  const Eigen::Index N = s.horizon();
  auto value = [&](auto&& get) { return pr ? get() : 0.0; };
  for (Eigen::Index k = 0; k <= N; ++k) {
    const Eigen::Index xk = s.state_index(k), nk = s.multiplier_index(k);
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i < n; ++i)
        sink(xk + i, xk + j,
             value([&] { return k < N ? pr->Q(i, j) : pr->P_final(i, j) + (i == j ? terminal_shift : 0.0); }));
    for (Eigen::Index i = 0; i < n; ++i) {
      sink(nk + i, xk + i, pr ? 1.0 : 0.0);
      sink(xk + i, nk + i, pr ? 1.0 : 0.0);
      sink(nk + i, nk + i, 0.0);
    }
    if (k == N) continue;
    const Eigen::Index uk = s.input_index(k), xk1 = s.multiplier_index(k + 1);
    for (Eigen::Index j = 0; j < m; ++j)
      for (Eigen::Index i = 0; i < m; ++i)
        sink(uk + i, uk + j, value([&] { return pr->R(i, j) + (w && i == j ? (*w)(k * m + i) : 0.0); }));
    const DiscreteStage* st = pr ? &pr->stages[static_cast<size_t>(k)] : nullptr;
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i < n; ++i) {
        const double a = st ? -st->A(i, j) : 0.0;
        sink(xk1 + i, xk + j, a);
        sink(xk + j, xk1 + i, a);
      }
    for (Eigen::Index j = 0; j < m; ++j)
      for (Eigen::Index i = 0; i < n; ++i) {
        const double b = st ? -st->B(i, j) : 0.0;
        sink(xk1 + i, uk + j, b);
        sink(uk + j, xk1 + i, b);
      }
  }
}

}  // namespace

Eigen::Index KktSolver::state_index(Eigen::Index k) const {
  return k == N_ ? 0 : 2 * n_ + (N_ - 1 - k) * (m_ + 2 * n_) + m_;
}
Eigen::Index KktSolver::input_index(Eigen::Index k) const { return 2 * n_ + (N_ - 1 - k) * (m_ + 2 * n_); }
Eigen::Index KktSolver::multiplier_index(Eigen::Index k) const { return state_index(k) + n_; }

KktSolver::KktSolver(Eigen::Index horizon, Eigen::Index num_states, Eigen::Index num_inputs)
    : N_(horizon), n_(num_states), m_(num_inputs) {
  if (N_ < 1 || n_ < 1 || m_ < 1) throw InvalidArgument("KktSolver: the horizon, states and inputs must be at least 1");
  const double entries = static_cast<double>(N_ + 1) * static_cast<double>(n_ * n_ + 3 * n_) +
                         static_cast<double>(N_) * static_cast<double>(m_ * m_ + 2 * n_ * n_ + 2 * n_ * m_);
  // L holds about as many entries as the matrix (fill within neighbouring stages, times a small factor).
  if (entries * 4 > static_cast<double>(std::numeric_limits<int>::max()))
    throw InvalidArgument("KktSolver: a horizon of " + std::to_string(N_) + " knots is beyond LDL's int indices");
  dim_ = 2 * n_ + N_ * (m_ + 2 * n_);
  // Compressed columns by a counting sort on the column (linear in the entries), then each short
  // column sorted by row.
  const auto dim = static_cast<size_t>(dim_);
  Ap_.assign(dim + 1, 0);
  for_each_entry(*this, n_, m_, nullptr, nullptr, 0.0,
                 [&](Eigen::Index, Eigen::Index j, double) { ++Ap_[static_cast<size_t>(j) + 1]; });
  std::partial_sum(Ap_.begin(), Ap_.end(), Ap_.begin());
  const auto count = static_cast<size_t>(Ap_[dim]);
  Ai_.resize(count);
  slot_.resize(count);
  std::vector<int> next(Ap_.begin(), Ap_.end() - 1), slot_at(count);
  int slot = 0;
  for_each_entry(*this, n_, m_, nullptr, nullptr, 0.0, [&](Eigen::Index i, Eigen::Index j, double) {
    const auto at = static_cast<size_t>(next[static_cast<size_t>(j)]++);
    Ai_[at] = static_cast<int>(i);
    slot_at[at] = slot++;
  });
  std::vector<std::pair<int, int>> column;
  for (size_t j = 0; j < dim; ++j) {
    const auto begin = static_cast<size_t>(Ap_[j]), end = static_cast<size_t>(Ap_[j + 1]);
    column.clear();
    for (size_t p = begin; p < end; ++p) column.emplace_back(Ai_[p], slot_at[p]);
    std::sort(column.begin(), column.end());
    for (size_t p = begin; p < end; ++p) {
      Ai_[p] = column[p - begin].first;
      slot_[static_cast<size_t>(column[p - begin].second)] = static_cast<int>(p);
    }
  }
  Ax_.assign(count, 0.0);
  Lp_.resize(dim + 1);
  Parent_.resize(dim);
  Lnz_.resize(dim);
  Flag_.resize(dim);
  Pattern_.resize(dim);
  D_.resize(dim);
  Y_.resize(dim);
  ldl_symbolic(static_cast<int>(dim_), Ap_.data(), Ai_.data(), Lp_.data(), Parent_.data(), Lnz_.data(), Flag_.data(),
               nullptr, nullptr);
  Li_.resize(static_cast<size_t>(Lp_[dim]));
  Lx_.resize(static_cast<size_t>(Lp_[dim]));
  b_.resize(dim_);
  z_.resize(dim_);
  r_.resize(dim_);
  dz_.resize(dim_);
}

void KktSolver::factorize(const TrackingProblem& pr, const Eigen::VectorXd* w) {
  if (pr.horizon() != N_ || pr.num_states() != n_ || pr.num_inputs() != m_)
    throw InvalidArgument("KktSolver::factorize: the problem's horizon, states or inputs are not the solver's");
  if (w && (w->size() != N_ * m_ || !w->allFinite() || (w->array() < 0).any()))
    throw InvalidArgument("KktSolver::factorize: the input weights need N·m finite non-negative entries");
  check_problem(pr, "KktSolver::factorize");
  // A singular terminal weight (none at all, say) leaves the first pivot block, x_N's, singular: it
  // is shifted by δI for the factorization only, and the refinement solves the unshifted system.
  const Eigen::LLT<Eigen::MatrixXd> terminal(pr.P_final);
  const double scale = std::max(pr.Q.cwiseAbs().maxCoeff(), pr.P_final.cwiseAbs().maxCoeff());
  const bool definite =
      terminal.info() == Eigen::Success && terminal.matrixLLT().diagonal().cwiseAbs2().minCoeff() > 1e-8 * scale;
  terminal_shift_ = definite ? 0.0 : 1e-12 * scale;
  size_t e = 0;
  for_each_entry(*this, n_, m_, &pr, w, terminal_shift_,
                 [&](Eigen::Index, Eigen::Index, double v) { Ax_[static_cast<size_t>(slot_[e++])] = v; });
  const int d =
      ldl_numeric(static_cast<int>(dim_), Ap_.data(), Ai_.data(), Ax_.data(), Lp_.data(), Parent_.data(), Lnz_.data(),
                  Li_.data(), Lx_.data(), D_.data(), Y_.data(), Pattern_.data(), Flag_.data(), nullptr, nullptr);
  factorized_ = false;
  if (d != static_cast<int>(dim_)) {
    // Name the unknown: which stage and which kind.
    std::string what = "unknown " + std::to_string(d);
    for (Eigen::Index k = 0; k <= N_; ++k) {
      if (d >= state_index(k) && d < state_index(k) + n_) what = "state of knot " + std::to_string(k);
      if (d >= multiplier_index(k) && d < multiplier_index(k) + n_) what = "multiplier of knot " + std::to_string(k);
      if (k < N_ && d >= input_index(k) && d < input_index(k) + m_) what = "input of knot " + std::to_string(k);
    }
    throw NoSolution("KktSolver::factorize: zero pivot at the " + what +
                     " (a singular cost to go: give Q or the terminal weight full rank)");
  }
  // ‖K‖∞ for the residual (the matrix is symmetric: row sums are column sums).
  norm_k_ = 0;
  for (size_t j = 0; j + 1 < Ap_.size(); ++j) {
    double sum = 0;
    for (int p = Ap_[j]; p < Ap_[j + 1]; ++p) sum += std::abs(Ax_[static_cast<size_t>(p)]);
    norm_k_ = std::max(norm_k_, sum);
  }
  last_ = &pr;
  factorized_ = true;
}

void KktSolver::fill_rhs(const Eigen::VectorXd& dx0, const Eigen::VectorXd* r, const Eigen::VectorXd* p) {
  b_.setZero();
  if (p) b_.segment(state_index(N_), n_) = -*p;
  for (Eigen::Index k = 0; k < N_; ++k) {
    if (r) b_.segment(input_index(k), m_) = -r->segment(k * m_, m_);
    b_.segment(multiplier_index(k + 1), n_) = last_->stages[static_cast<size_t>(k)].c;
  }
  b_.segment(multiplier_index(0), n_) = dx0;
}

void KktSolver::multiply(const Eigen::VectorXd& z, Eigen::VectorXd& y) const {
  y.setZero();
  for (Eigen::Index j = 0; j < dim_; ++j) {
    const double zj = z(j);
    for (int p = Ap_[static_cast<size_t>(j)]; p < Ap_[static_cast<size_t>(j) + 1]; ++p)
      y(Ai_[static_cast<size_t>(p)]) += Ax_[static_cast<size_t>(p)] * zj;
  }
  // The system itself, without the factorization's shift.
  if (terminal_shift_ != 0) y.segment(state_index(N_), n_) -= terminal_shift_ * z.segment(state_index(N_), n_);
}

Eigen::MatrixXd KktSolver::dense_matrix() const {
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(dim_, dim_);
  for (Eigen::Index j = 0; j < dim_; ++j)
    for (int p = Ap_[static_cast<size_t>(j)]; p < Ap_[static_cast<size_t>(j) + 1]; ++p)
      K(Ai_[static_cast<size_t>(p)], j) = Ax_[static_cast<size_t>(p)];
  if (terminal_shift_ != 0) K.diagonal().segment(state_index(N_), n_).array() -= terminal_shift_;
  return K;
}

void KktSolver::ldl_solve(Eigen::VectorXd& x) const {
  const int dim = static_cast<int>(dim_);
  // LDL's solves take non-const pointers but do not write through L or D.
  auto* Lp = const_cast<int*>(Lp_.data());
  auto* Li = const_cast<int*>(Li_.data());
  auto* Lx = const_cast<double*>(Lx_.data());
  auto* D = const_cast<double*>(D_.data());
  ldl_lsolve(dim, x.data(), Lp, Li, Lx);
  ldl_dsolve(dim, x.data(), D);
  ldl_ltsolve(dim, x.data(), Lp, Li, Lx);
}

void KktSolver::solve(const Eigen::VectorXd& dx0, const Eigen::VectorXd* r, Eigen::VectorXd& du, Eigen::VectorXd& dx,
                      int refinement_steps) {
  solve(dx0, r, nullptr, du, dx, nullptr, refinement_steps);
}

void KktSolver::solve(const Eigen::VectorXd& dx0, const Eigen::VectorXd* r, const Eigen::VectorXd* p,
                      Eigen::VectorXd& du, Eigen::VectorXd& dx, Eigen::VectorXd* nu, int refinement_steps) {
  if (!factorized_) throw InvalidArgument("KktSolver::solve: factorize() first");
  if (dx0.size() != n_ || !dx0.allFinite())
    throw InvalidArgument("KktSolver::solve: the initial deviation needs " + std::to_string(n_) + " finite entries");
  if (r && (r->size() != N_ * m_ || !r->allFinite()))
    throw InvalidArgument("KktSolver::solve: the linear input terms need N·m finite entries");
  if (p && (p->size() != n_ || !p->allFinite()))
    throw InvalidArgument("KktSolver::solve: the terminal linear term needs " + std::to_string(n_) + " finite entries");
  if (!p && last_->p_final.size()) p = &last_->p_final;
  fill_rhs(dx0, r, p);
  z_ = b_;
  ldl_solve(z_);
  // With a shifted factorization the refinement is an iteration that converges linearly (the
  // shift is 1e-8 of the weights), so it runs until the correction is at rounding level.
  const int steps = terminal_shift_ != 0 ? std::max(refinement_steps, 20) : refinement_steps;
  for (int step = 0; step < steps; ++step) {
    multiply(z_, r_);
    r_ = b_ - r_;
    dz_ = r_;
    ldl_solve(dz_);
    z_ += dz_;
    if (terminal_shift_ != 0 && step + 1 >= refinement_steps &&
        dz_.lpNorm<Eigen::Infinity>() <= 1e-15 * z_.lpNorm<Eigen::Infinity>())
      break;
  }
  multiply(z_, r_);
  r_ = b_ - r_;
  const double residual = r_.lpNorm<Eigen::Infinity>();
  residual_ = residual == 0 ? 0.0 : residual / (norm_k_ * z_.lpNorm<Eigen::Infinity>() + b_.lpNorm<Eigen::Infinity>());
  du.resize(N_ * m_);
  dx.resize((N_ + 1) * n_);
  if (nu) nu->resize((N_ + 1) * n_);
  for (Eigen::Index k = 0; k <= N_; ++k) {
    dx.segment(k * n_, n_) = z_.segment(state_index(k), n_);
    if (nu) nu->segment(k * n_, n_) = z_.segment(multiplier_index(k), n_);
    if (k < N_) du.segment(k * m_, m_) = z_.segment(input_index(k), m_);
  }
}

}  // namespace bipedlqr::tvlqr

namespace bipedlqr::tvlqr {

KktCheck check_against_recursion(const TrackingProblem& pr, const TrackingPolicy& policy) {
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
  const Eigen::Index N = pr.horizon(), n = pr.num_states(), m = pr.num_inputs();
  KktCheck c;
  auto t0 = Clock::now();
  const TrackingPolicy again = solve_riccati_recursion(pr);  // timed; `policy` is what is compared
  c.recursion_s = seconds(t0, Clock::now());
  KktSolver kkt(N, n, m);
  t0 = Clock::now();
  kkt.factorize(pr);
  c.kkt_factorize_s = seconds(t0, Clock::now());
  Eigen::VectorXd du0, dx0, du, dx;
  t0 = Clock::now();
  kkt.solve(Eigen::VectorXd::Zero(n), nullptr, du0, dx0);
  c.kkt_solve_s = seconds(t0, Clock::now());
  c.kkt_residual = kkt.relative_residual();
  Eigen::MatrixXd K0(m, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    kkt.solve(Eigen::VectorXd::Unit(n, i), nullptr, du, dx);
    c.kkt_residual = std::max(c.kkt_residual, kkt.relative_residual());
    K0.col(i) = -(du.head(m) - du0.head(m));
  }
  auto relative = [](double diff, double a, double b) {
    const double scale = std::max(a, b);
    return diff == 0 ? 0.0 : scale > 0 ? diff / scale : std::numeric_limits<double>::infinity();
  };
  c.first_gain = relative((K0 - policy.K.front()).norm(), policy.K.front().norm(), K0.norm());
  const TrackingTrajectory r = roll_out(pr, policy, Eigen::VectorXd::Zero(n));
  double ff_diff = 0, ff_norm = 0, ff_kkt = 0, traj_diff = 0, traj_norm = 0, traj_kkt = 0;
  for (Eigen::Index k = 0; k < N; ++k) {
    const auto ku = static_cast<size_t>(k);
    const Eigen::VectorXd ff = -(du0.segment(k * m, m) + policy.K[ku] * dx0.segment(k * n, n));
    ff_diff += (ff - policy.feedforward[ku]).squaredNorm();
    ff_norm += policy.feedforward[ku].squaredNorm();
    ff_kkt += ff.squaredNorm();
    traj_diff +=
        (du0.segment(k * m, m) - r.du[ku]).squaredNorm() + (dx0.segment((k + 1) * n, n) - r.dx[ku + 1]).squaredNorm();
    traj_norm += r.du[ku].squaredNorm() + r.dx[ku + 1].squaredNorm();
    traj_kkt += du0.segment(k * m, m).squaredNorm() + dx0.segment((k + 1) * n, n).squaredNorm();
  }
  c.feedforward = relative(std::sqrt(ff_diff), std::sqrt(ff_norm), std::sqrt(ff_kkt));
  c.trajectory = relative(std::sqrt(traj_diff), std::sqrt(traj_norm), std::sqrt(traj_kkt));
  c.agree = c.first_gain <= 1e-8 && c.feedforward <= 1e-8 && c.trajectory <= 1e-8 && c.kkt_residual <= 1e-12;
  c.kkt_unknowns = static_cast<long>(kkt.size());
  c.kkt_factor_nonzeros = kkt.factor_nonzeros();
  return c;
}

}  // namespace bipedlqr::tvlqr
