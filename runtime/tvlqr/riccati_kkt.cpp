#include "runtime/tvlqr/riccati_kkt.h"

#include <string>

#include <Eigen/Cholesky>

#include "runtime/common/error.h"

namespace bipedlqr::tvlqr {
namespace {

template <int R, int C>
using Block = Eigen::Map<Eigen::Matrix<double, R, C>>;
template <int R, int C>
using ConstBlock = Eigen::Map<const Eigen::Matrix<double, R, C>>;

// The sizes with kernels of their own (the biped's full and one-passive-joint variants); any other
// runs the same code on dynamic sizes.
template <class F>
void dispatch(Eigen::Index n, Eigen::Index m, F&& f) {
  if (n == 10 && m == 5)
    f(std::integral_constant<int, 10>(), std::integral_constant<int, 5>());
  else if (n == 10 && m == 4)
    f(std::integral_constant<int, 10>(), std::integral_constant<int, 4>());
  else
    f(std::integral_constant<int, Eigen::Dynamic>(), std::integral_constant<int, Eigen::Dynamic>());
}

}  // namespace

RiccatiKktSolver::RiccatiKktSolver(Eigen::Index horizon, Eigen::Index num_states, Eigen::Index num_inputs)
    : N_(horizon), n_(num_states), m_(num_inputs) {
  if (N_ < 1 || n_ < 1 || m_ < 1)
    throw InvalidArgument("RiccatiKktSolver: the horizon, states and inputs must be at least 1");
  const auto N = static_cast<size_t>(N_), n = static_cast<size_t>(n_), m = static_cast<size_t>(m_);
  P_.resize((N + 1) * n * n);
  K_.resize(N * m * n);
  L_.resize(N * m * m);
  p_.resize((N + 1) * n);
  kff_.resize(N * m);
}

void RiccatiKktSolver::factorize(const TrackingProblem& pr, const Eigen::VectorXd* w) {
  last_ = nullptr;  // a refused or failed factorization leaves nothing to solve with
  if (pr.horizon() != N_ || pr.num_states() != n_ || pr.num_inputs() != m_ || pr.P_final.rows() != n_ ||
      (w && w->size() != N_ * m_))
    throw InvalidArgument(
        "RiccatiKktSolver::factorize: the problem's or the input weights' sizes are not the solver's");
  last_ = nullptr;
  fixed_ = nullptr;
  if (w)
    w_.assign(w->data(), w->data() + w->size());
  else
    w_.clear();
  dispatch(n_, m_, [&](auto nx, auto nu) { factorize_impl<decltype(nx)::value, decltype(nu)::value>(pr, w); });
  last_ = &pr;
}

void RiccatiKktSolver::factorize(const TrackingProblem& pr, const std::vector<unsigned char>& fixed) {
  last_ = nullptr;
  if (static_cast<Eigen::Index>(fixed.size()) != N_ * m_)
    throw InvalidArgument("RiccatiKktSolver::factorize: the fixed inputs need N·m flags");
  if (pr.horizon() != N_ || pr.num_states() != n_ || pr.num_inputs() != m_ || pr.P_final.rows() != n_)
    throw InvalidArgument("RiccatiKktSolver::factorize: the problem's sizes are not the solver's");
  last_ = nullptr;
  w_.clear();
  fixed_ = &fixed;
  dispatch(n_, m_, [&](auto nx, auto nu) { factorize_impl<decltype(nx)::value, decltype(nu)::value>(pr, nullptr); });
  last_ = &pr;
}

template <int NX, int NU>
void RiccatiKktSolver::factorize_impl(const TrackingProblem& pr, const Eigen::VectorXd* w) {
  using MatX = Eigen::Matrix<double, NX, NX>;
  using MatU = Eigen::Matrix<double, NU, NU>;
  using MatUX = Eigen::Matrix<double, NU, NX>;
  using MatXU = Eigen::Matrix<double, NX, NU>;
  const Eigen::Index n = n_, m = m_;
  const ConstBlock<NX, NX> Q(pr.Q.data(), n, n);
  const ConstBlock<NU, NU> R(pr.R.data(), m, m);
  Block<NX, NX>(P_.data() + N_ * n * n, n, n) = pr.P_final;
  MatX PA(n, n), P(n, n);
  MatXU PB(n, m);
  MatU S(m, m);
  MatUX G(m, n);
  Eigen::LLT<MatU> llt(m);
  for (Eigen::Index k = N_ - 1; k >= 0; --k) {
    const DiscreteStage& st = pr.stages[static_cast<size_t>(k)];
    const ConstBlock<NX, NX> A(st.A.data(), n, n);
    const ConstBlock<NX, NU> B(st.B.data(), n, m);
    const ConstBlock<NX, NX> Pn(P_.data() + (k + 1) * n * n, n, n);
    PB.noalias() = Pn * B;
    S = R;
    S.noalias() += B.transpose() * PB;
    if (w) S.diagonal() += w->segment(k * m, m);
    // A fixed input is no unknown: its row and column of S become the identity's, its row of G zero,
    // so that its gain is zero and S⁻¹ leaves the free inputs' block alone.
    const unsigned char* fixed = fixed_ ? fixed_->data() + k * m : nullptr;
    if (fixed)
      for (Eigen::Index i = 0; i < m; ++i)
        if (fixed[i]) {
          S.row(i).setZero();
          S.col(i).setZero();
          S(i, i) = 1;
        }
    llt.compute(S);
    const auto& L = llt.matrixLLT();
    bool definite = llt.info() == Eigen::Success;
    for (Eigen::Index i = 0; definite && i < m; ++i) definite = L(i, i) * L(i, i) > 1e-14 * S(i, i);
    if (!definite)
      throw NoSolution("RiccatiKktSolver::factorize: R + W + BᵀPB is not positive definite at knot " +
                       std::to_string(k));
    Block<NU, NU>(L_.data() + k * m * m, m, m) = L;
    PA.noalias() = Pn * A;
    G.noalias() = PB.transpose() * A;
    if (fixed)
      for (Eigen::Index i = 0; i < m; ++i)
        if (fixed[i]) G.row(i).setZero();
    Block<NU, NX> K(K_.data() + k * m * n, m, n);
    K = llt.solve(G);
    P = Q;
    P.noalias() += A.transpose() * PA;
    P.noalias() -= G.transpose() * K;
    Block<NX, NX>(P_.data() + k * n * n, n, n) = 0.5 * (P + P.transpose());
  }
}

void RiccatiKktSolver::solve(const Eigen::VectorXd& dx0, const Eigen::VectorXd* r, const Eigen::VectorXd* p_final,
                             Eigen::VectorXd& du, Eigen::VectorXd& dx, Eigen::VectorXd* nu, int refinement_steps) {
  if (last_ && fixed_)
    throw InvalidArgument("RiccatiKktSolver::solve: the factorization has fixed inputs: solve_fixed");
  solve_any(dx0, r, nullptr, p_final, du, dx, nu, refinement_steps);
}

void RiccatiKktSolver::solve_fixed(const Eigen::VectorXd& dx0, const Eigen::VectorXd& values,
                                   const Eigen::VectorXd* p_final, Eigen::VectorXd& du, Eigen::VectorXd& dx,
                                   Eigen::VectorXd* nu, int refinement_steps) {
  if (last_ && !fixed_) throw InvalidArgument("RiccatiKktSolver::solve_fixed: the factorization fixed no input");
  if (values.size() != N_ * m_) throw InvalidArgument("RiccatiKktSolver::solve_fixed: the values need N·m entries");
  solve_any(dx0, nullptr, &values, p_final, du, dx, nu, refinement_steps);
}

void RiccatiKktSolver::solve_any(const Eigen::VectorXd& dx0, const Eigen::VectorXd* r, const Eigen::VectorXd* values,
                                 const Eigen::VectorXd* p_final, Eigen::VectorXd& du, Eigen::VectorXd& dx,
                                 Eigen::VectorXd* nu, int refinement_steps) {
  if (!last_) throw InvalidArgument("RiccatiKktSolver::solve: factorize first");
  if (dx0.size() != n_ || (r && r->size() != N_ * m_) || (p_final && p_final->size() != n_))
    throw InvalidArgument("RiccatiKktSolver::solve: δx_0 needs n, r N·m and p_N n entries");
  const TrackingProblem& pr = *last_;
  if (p_final)
    terminal_ = *p_final;
  else if (pr.p_final.size())
    terminal_ = pr.p_final;
  else
    terminal_.setZero(n_);
  if (values) zero_.setZero(N_ * m_);
  zero_terminal_.setZero(n_);
  Eigen::VectorXd& multipliers = nu ? *nu : nu_;
  dispatch(n_, m_, [&](auto nx, auto nu_size) {
    constexpr int NX = decltype(nx)::value, NU = decltype(nu_size)::value;
    solve_impl<NX, NU>(dx0, nullptr, r, terminal_, nullptr, values, du, dx, multipliers);
    for (int step = 0; step < refinement_steps; ++step) {
      residual_impl<NX, NU>(dx0, r, du, dx, multipliers);
      // The terminal row's residual is ex_'s tail, taken as its state term: no terminal term besides.
      solve_impl<NX, NU>(e0_, &ex_, &eu_, zero_terminal_, &ed_, values ? &zero_ : nullptr, ddu_, ddx_, dnu_);
      du += ddu_;
      dx += ddx_;
      multipliers += dnu_;
    }
  });
}

// The KKT equations' residuals at (du, dx, ν), as the data of the correction's solve (the same
// system, so the correction Δ solves K Δ = −residual): the input rows (R + W)u + r − Bᵀν' are its
// linear input terms, the state rows Qx + ν − Aᵀν' and P_N x_N + p_N + ν_N its linear state terms,
// the dynamics' misses x' − Ax − Bu − c negated its offsets, the initial condition's negated its δx_0.
template <int NX, int NU>
void RiccatiKktSolver::residual_impl(const Eigen::VectorXd& dx0, const Eigen::VectorXd* r, const Eigen::VectorXd& du,
                                     const Eigen::VectorXd& dx, const Eigen::VectorXd& nu) {
  const TrackingProblem& pr = *last_;
  const Eigen::Index n = n_, m = m_;
  const ConstBlock<NX, NX> Q(pr.Q.data(), n, n);
  const ConstBlock<NU, NU> R(pr.R.data(), m, m);
  e0_ = dx0 - dx.head(n);
  ex_.resize((N_ + 1) * n);
  eu_.resize(N_ * m);
  ed_.resize(N_ * n);
  for (Eigen::Index k = 0; k < N_; ++k) {
    const DiscreteStage& st = pr.stages[static_cast<size_t>(k)];
    const ConstBlock<NX, NX> A(st.A.data(), n, n);
    const ConstBlock<NX, NU> B(st.B.data(), n, m);
    const ConstBlock<NX, 1> x(dx.data() + k * n, n), xn(dx.data() + (k + 1) * n, n);
    const ConstBlock<NU, 1> u(du.data() + k * m, m);
    const ConstBlock<NX, 1> v(nu.data() + k * n, n), vn(nu.data() + (k + 1) * n, n);
    Block<NU, 1> eu(eu_.data() + k * m, m);
    eu.noalias() = R * u;
    if (!w_.empty())
      eu += (Eigen::Map<const Eigen::Matrix<double, NU, 1>>(w_.data() + k * m, m).array() * u.array()).matrix();
    if (r) eu += r->segment(k * m, m);
    eu.noalias() -= B.transpose() * vn;
    if (fixed_)
      for (Eigen::Index i = 0; i < m; ++i)
        if ((*fixed_)[static_cast<size_t>(k * m + i)]) eu(i) = 0;  // the bound's multiplier takes it
    Block<NX, 1> ex(ex_.data() + k * n, n);
    ex = v;
    ex.noalias() += Q * x;
    ex.noalias() -= A.transpose() * vn;
    Block<NX, 1> ed(ed_.data() + k * n, n);  // −(x' − Ax − Bu − c)
    ed = ConstBlock<NX, 1>(st.c.data(), n) - xn;
    ed.noalias() += A * x;
    ed.noalias() += B * u;
  }
  Block<NX, 1> eN(ex_.data() + N_ * n, n);
  eN = ConstBlock<NX, 1>(nu.data() + N_ * n, n) + terminal_;
  eN.noalias() += ConstBlock<NX, NX>(pr.P_final.data(), n, n) * ConstBlock<NX, 1>(dx.data() + N_ * n, n);
}

template <int NX, int NU>
void RiccatiKktSolver::solve_impl(const Eigen::VectorXd& dx0, const Eigen::VectorXd* q, const Eigen::VectorXd* r,
                                  const Eigen::Ref<const Eigen::VectorXd>& p_terminal, const Eigen::VectorXd* c,
                                  const Eigen::VectorXd* values, Eigen::VectorXd& du, Eigen::VectorXd& dx,
                                  Eigen::VectorXd& nu) {
  using VecX = Eigen::Matrix<double, NX, 1>;
  using VecU = Eigen::Matrix<double, NU, 1>;
  const TrackingProblem& pr = *last_;
  const Eigen::Index n = n_, m = m_;
  auto offset = [&](Eigen::Index k) {
    return ConstBlock<NX, 1>(c ? c->data() + k * n : pr.stages[static_cast<size_t>(k)].c.data(), n);
  };
  Block<NX, 1>(p_.data() + N_ * n, n) = p_terminal;
  if (q) Block<NX, 1>(p_.data() + N_ * n, n) += q->segment(N_ * n, n);
  VecX wk(n), ox(n);
  VecU h(m), ux(m);
  for (Eigen::Index k = N_ - 1; k >= 0; --k) {
    const DiscreteStage& st = pr.stages[static_cast<size_t>(k)];
    const ConstBlock<NX, NX> A(st.A.data(), n, n);
    const ConstBlock<NX, NU> B(st.B.data(), n, m);
    const ConstBlock<NX, NX> Pn(P_.data() + (k + 1) * n * n, n, n);
    const ConstBlock<NU, NX> K(K_.data() + k * m * n, m, n);
    const ConstBlock<NU, NU> L(L_.data() + k * m * m, m, m);
    const unsigned char* fixed = values ? fixed_->data() + k * m : nullptr;
    // The fixed inputs' part: Bₓuₓ joins the offset, R's coupling R_fₓuₓ the free inputs' linear term.
    ox = offset(k);
    ux.setZero();
    if (fixed)
      for (Eigen::Index i = 0; i < m; ++i)
        if (fixed[i]) ux(i) = (*values)(k * m + i);
    if (fixed) ox.noalias() += B * ux;
    wk = ConstBlock<NX, 1>(p_.data() + (k + 1) * n, n);
    wk.noalias() += Pn * ox;
    h.noalias() = B.transpose() * wk;
    if (r) h += r->segment(k * m, m);
    if (fixed) {
      h.noalias() += ConstBlock<NU, NU>(pr.R.data(), m, m) * ux;
      for (Eigen::Index i = 0; i < m; ++i)
        if (fixed[i]) h(i) = -ux(i);  // S's identity row: k_i = −u_i, so δu_i = −0·δx − k_i = u_i
    }
    Block<NX, 1> pk(p_.data() + k * n, n);
    pk.noalias() = A.transpose() * wk;
    pk.noalias() -= K.transpose() * h;
    if (q) pk += q->segment(k * n, n);
    Block<NU, 1> kk(kff_.data() + k * m, m);
    kk = h;
    L.template triangularView<Eigen::Lower>().solveInPlace(kk);
    L.transpose().template triangularView<Eigen::Upper>().solveInPlace(kk);
  }
  du.resize(N_ * m);
  dx.resize((N_ + 1) * n);
  dx.head(n) = dx0;
  for (Eigen::Index k = 0; k < N_; ++k) {
    const DiscreteStage& st = pr.stages[static_cast<size_t>(k)];
    const ConstBlock<NX, 1> x(dx.data() + k * n, n);
    Block<NU, 1> u(du.data() + k * m, m);
    u.noalias() = -ConstBlock<NU, NX>(K_.data() + k * m * n, m, n) * x;
    u -= ConstBlock<NU, 1>(kff_.data() + k * m, m);
    Block<NX, 1> xn(dx.data() + (k + 1) * n, n);
    xn = offset(k);
    xn.noalias() += ConstBlock<NX, NX>(st.A.data(), n, n) * x;
    xn.noalias() += ConstBlock<NX, NU>(st.B.data(), n, m) * ConstBlock<NU, 1>(du.data() + k * m, m);
  }
  nu.resize((N_ + 1) * n);
  for (Eigen::Index k = 0; k <= N_; ++k) {
    Block<NX, 1> v(nu.data() + k * n, n);
    v.noalias() = -ConstBlock<NX, NX>(P_.data() + k * n * n, n, n) * ConstBlock<NX, 1>(dx.data() + k * n, n);
    v -= ConstBlock<NX, 1>(p_.data() + k * n, n);
  }
}

}  // namespace bipedlqr::tvlqr
