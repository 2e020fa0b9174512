#include "runtime/tvlqr/box_qp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "runtime/common/error.h"
#include "runtime/common/format.h"

namespace bipedlqr::tvlqr {
namespace {

// The largest α in (0, 1] with v + α dv ≥ 0 (v > 0).
double max_step(const Eigen::VectorXd& v, const Eigen::VectorXd& dv) {
  double alpha = 1;
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (dv(i) < 0) alpha = std::min(alpha, -v(i) / dv(i));
  return alpha;
}

// A few rounding errors of the bounds' magnitude: a box much narrower than its offset (|u*| ≫ the
// width) cannot be resolved more finely than that.
double bound_ulps(double lower, double upper) {
  return 8 * std::numeric_limits<double>::epsilon() * std::max(std::abs(lower), std::abs(upper));
}

}  // namespace

BoxQpSolver::BoxQpSolver(Eigen::Index horizon, Eigen::Index num_states, Eigen::Index num_inputs,
                         const BoxQpOptions& options)
    : options_(options), N_(horizon), n_(num_states), m_(num_inputs) {
  if (!(options.tolerance > 0) || !(options.stationarity_tolerance > 0) || !(options.max_iterations >= 1) ||
      !(options.step_fraction > 0) || !(options.step_fraction < 1))
    throw InvalidArgument("BoxQpSolver: tolerance > 0, max_iterations ≥ 1 and step_fraction in (0, 1) needed");
  if (options.newton == NewtonSolver::sparse_ldl)
    sparse_.emplace(horizon, num_states, num_inputs);
  else
    riccati_.emplace(horizon, num_states, num_inputs);
}

void BoxQpSolver::factorize(const TrackingProblem& pr) {
  if (sparse_)
    sparse_->factorize(pr, &W_);
  else
    riccati_->factorize(pr, &W_);
}

void BoxQpSolver::solve_newton(const Eigen::VectorXd& dx0, const Eigen::VectorXd* p_final, Eigen::VectorXd& du,
                               Eigen::VectorXd& dx, Eigen::VectorXd& nu) {
  if (sparse_)
    sparse_->solve(dx0, &r_, p_final, du, dx, &nu, 1);
  else
    riccati_->solve(dx0, &r_, p_final, du, dx, &nu);
}

const BoxQpResult& BoxQpSolver::solve(const TrackingProblem& pr, const Eigen::VectorXd& dx0,
                                      const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                                      const Eigen::VectorXd* p_final, const Eigen::VectorXd* warm) {
  const Eigen::Index N = N_, M = N * m_;
  if (pr.horizon() != N || pr.num_states() != n_ || pr.num_inputs() != m_)
    throw InvalidArgument("BoxQpSolver::solve: the problem's horizon, states or inputs are not the solver's");
  check_problem(pr, "BoxQpSolver::solve");
  if (lower.size() != M || upper.size() != M || !lower.allFinite() || !upper.allFinite())
    throw InvalidArgument("BoxQpSolver::solve: the box needs N·m = " + std::to_string(M) +
                          " finite lower and upper bounds");
  for (Eigen::Index i = 0; i < M; ++i)
    if (!(lower(i) < upper(i)))
      throw InvalidArgument("BoxQpSolver::solve: the box is empty at input " + std::to_string(i % m_) + " of knot " +
                            std::to_string(i / m_) + " (lower " + format_number(lower(i)) + " ≥ upper " +
                            format_number(upper(i)) + ")");
  if (warm && (warm->size() != M || !warm->allFinite()))
    throw InvalidArgument("BoxQpSolver::solve: the warm start needs N·m finite entries");
  if (dx0.size() != n_ || !dx0.allFinite())
    throw InvalidArgument("BoxQpSolver::solve: the initial deviation needs " + std::to_string(n_) + " finite entries");

  if (p_final && (p_final->size() != n_ || !p_final->allFinite()))
    throw InvalidArgument("BoxQpSolver::solve: the terminal linear term needs " + std::to_string(n_) +
                          " finite entries");
  // One terminal linear term for the solves, the residual and the cost: the caller's, else the
  // problem's own.
  if (!p_final && pr.p_final.size()) p_final = &pr.p_final;

  BoxQpResult& res = result_;
  res = BoxQpResult();
  const Eigen::VectorXd width = upper - lower;
  const double r_scale = pr.R.cwiseAbs().maxCoeff();
  Eigen::VectorXd& lam_l = res.lower_multipliers;
  Eigen::VectorXd& lam_h = res.upper_multipliers;
  // The gap's floor: the cost of inputs a millionth of the box's width (a zero cost, δx_0 = 0 on a
  // reference the model follows, would otherwise never count as converged).
  const double gap_floor = 1e-12 * r_scale * width.squaredNorm();
  Eigen::VectorXd row(n_), qx(n_), anu(n_), ru(m_), bnu(m_), urow(m_);  // measure()'s, allocated once
  auto measure = [&] {
    const Eigen::VectorXd s_l = du_ - lower, s_h = upper - du_;
    double worst = 0, scale = 0;
    for (Eigen::Index k = 0; k <= N; ++k) {
      const auto ku = static_cast<size_t>(k);
      row = nu_.segment(k * n_, n_);
      scale = std::max(scale, row.lpNorm<Eigen::Infinity>());
      if (k < N) {
        qx.noalias() = pr.Q * dx_.segment(k * n_, n_);
        anu.noalias() = pr.stages[ku].A.transpose() * nu_.segment((k + 1) * n_, n_);
        row += qx - anu;
        scale = std::max({scale, qx.lpNorm<Eigen::Infinity>(), anu.lpNorm<Eigen::Infinity>()});
        ru.noalias() = pr.R * du_.segment(k * m_, m_);
        bnu.noalias() = pr.stages[ku].B.transpose() * nu_.segment((k + 1) * n_, n_);
        urow = ru - bnu - lam_l.segment(k * m_, m_) + lam_h.segment(k * m_, m_);
        worst = std::max(worst, urow.lpNorm<Eigen::Infinity>());
        scale = std::max({scale, ru.lpNorm<Eigen::Infinity>(), bnu.lpNorm<Eigen::Infinity>(),
                          lam_l.segment(k * m_, m_).lpNorm<Eigen::Infinity>(),
                          lam_h.segment(k * m_, m_).lpNorm<Eigen::Infinity>()});
      } else {
        qx.noalias() = pr.P_final * dx_.segment(k * n_, n_);
        row += qx;
        if (p_final) row += *p_final;
        scale = std::max(scale, qx.lpNorm<Eigen::Infinity>());
      }
      worst = std::max(worst, row.lpNorm<Eigen::Infinity>());
    }
    res.stationarity = worst / std::max(scale, std::numeric_limits<double>::min());
    const double gap = s_l.dot(lam_l) + s_h.dot(lam_h);
    // The cost from the iterate's own states (they satisfy the dynamics: every iterate is a convex
    // combination of solutions of them).
    res.cost = 0;
    for (Eigen::Index k = 0; k < N; ++k) {
      qx.noalias() = pr.Q * dx_.segment(k * n_, n_);
      ru.noalias() = pr.R * du_.segment(k * m_, m_);
      res.cost += dx_.segment(k * n_, n_).dot(qx) + du_.segment(k * m_, m_).dot(ru);
    }
    res.cost += dx_.tail(n_).dot(pr.P_final * dx_.tail(n_)) + (p_final ? 2 * p_final->dot(dx_.tail(n_)) : 0.0);
    const double half = 0.5 * res.cost;
    res.complementarity = gap / std::max(std::abs(half), gap_floor);
    res.max_slack_product = std::max(s_l.cwiseProduct(lam_l).maxCoeff(), s_h.cwiseProduct(lam_h).maxCoeff());
  };

  if (riccati_ && options_.active_set_iterations > 0) {
    // The active set first: each iteration one equality-constrained solve (the inputs of the working
    // set fixed at their bounds, the others free), then the free inputs that leave the box join it
    // and the fixed ones whose multiplier has the wrong sign leave it (a primal-dual active-set
    // step, Hintermüller, Ito & Kunisch, SIAM J. Optim. 13(3), 2002). When the set repeats, every
    // KKT condition holds: the point is the optimum, its inputs on or inside the box exactly.
    fixed_.assign(static_cast<size_t>(M), 0);
    side_.assign(static_cast<size_t>(M), 0);
    values_.setZero(M);
    if (warm)
      for (Eigen::Index i = 0; i < M; ++i) {
        const double tol = std::max(1e-9 * width(i), bound_ulps(lower(i), upper(i)));
        side_[static_cast<size_t>(i)] = (*warm)(i) >= upper(i) - tol ? 1 : (*warm)(i) <= lower(i) + tol ? -1 : 0;
      }
    lam_l.setZero(M);
    lam_h.setZero(M);
    for (int it = 0; it < options_.active_set_iterations; ++it) {
      for (Eigen::Index i = 0; i < M; ++i) {
        const auto iu = static_cast<size_t>(i);
        fixed_[iu] = side_[iu] != 0;
        values_(i) = side_[iu] > 0 ? upper(i) : side_[iu] < 0 ? lower(i) : 0.0;
      }
      riccati_->factorize(pr, fixed_);
      riccati_->solve_fixed(dx0, values_, p_final, du_, dx_, &nu_);
      res.active_set_iterations = it + 1;
      bool settled = true;
      for (Eigen::Index k = 0; k < N; ++k) {
        ru.noalias() = pr.R * du_.segment(k * m_, m_);
        bnu.noalias() = pr.stages[static_cast<size_t>(k)].B.transpose() * nu_.segment((k + 1) * n_, n_);
        for (Eigen::Index j = 0; j < m_; ++j) {
          const Eigen::Index i = k * m_ + j;
          const auto iu = static_cast<size_t>(i);
          // λ_h − λ_l = −(Rδu − Bᵀν'): positive at an upper bound, negative at a lower one.
          const double mult = bnu(j) - ru(j);
          const double mult_tol = 1e-10 * (std::abs(ru(j)) + std::abs(bnu(j))) + 1e-300;
          const double tol = std::max(1e-12 * width(i), bound_ulps(lower(i), upper(i)));
          signed char next = 0;
          if (side_[iu] > 0)
            next = mult >= -mult_tol ? 1 : 0;
          else if (side_[iu] < 0)
            next = mult <= mult_tol ? -1 : 0;
          else
            next = du_(i) > upper(i) + tol ? 1 : du_(i) < lower(i) - tol ? -1 : 0;
          if (next != side_[iu]) settled = false;
          side_[iu] = next;
          lam_h(i) = side_[iu] > 0 ? std::max(mult, 0.0) : 0.0;
          lam_l(i) = side_[iu] < 0 ? std::max(-mult, 0.0) : 0.0;
        }
      }
      if (!settled) continue;
      du_ = du_.cwiseMax(lower).cwiseMin(upper);  // the free inputs are inside to 1e-12 of the width
      measure();
      res.active_set = true;
      res.converged = res.stationarity <= options_.stationarity_tolerance;
      if (res.converged) {
        res.du = du_;
        res.dx = dx_;
        return res;
      }
      break;
    }
    const int tried = res.active_set_iterations;
    res = BoxQpResult();  // not settled: the interior point from the warm start
    res.active_set_iterations = tried;
  }

  // The first inputs: the warm start (or zero) moved a twentieth of the box inside it; the states
  // follow from the dynamics, so every iterate satisfies them.
  du_ = warm ? *warm : Eigen::VectorXd::Zero(M);
  du_ = du_.cwiseMax(lower + 0.05 * width).cwiseMin(upper - 0.05 * width);
  dx_.resize((N + 1) * n_);
  dx_.head(n_) = dx0;
  for (Eigen::Index k = 0; k < N; ++k) {
    const DiscreteStage& st = pr.stages[static_cast<size_t>(k)];
    dx_.segment((k + 1) * n_, n_) = st.A * dx_.segment(k * n_, n_) + st.B * du_.segment(k * m_, m_) + st.c;
  }
  nu_ = Eigen::VectorXd::Zero((N + 1) * n_);
  lam_l = r_scale * width;
  lam_h = lam_l;

  for (int it = 0; it < options_.max_iterations; ++it) {
    const Eigen::VectorXd s_l = du_ - lower, s_h = upper - du_;
    // A slack rounded to zero (an input within an ulp of its bound) ends the iteration: no Newton
    // step can be taken from it, and the figures measured so far stand.
    if (!(s_l.minCoeff() > 0) || !(s_h.minCoeff() > 0)) break;
    const double mu = (s_l.dot(lam_l) + s_h.dot(lam_h)) / static_cast<double>(2 * M);
    W_ = lam_l.cwiseQuotient(s_l) + lam_h.cwiseQuotient(s_h);
    factorize(pr);
    // Predictor (affine scaling): complementarity driven to zero.
    r_ = -W_.cwiseProduct(du_);
    solve_newton(dx0, p_final, du_aff_, dx_aff_, nu_aff_);
    const Eigen::VectorXd d_aff = du_aff_ - du_;
    ds_l_ = d_aff;
    ds_h_ = -d_aff;
    dl_l_ = -lam_l - lam_l.cwiseQuotient(s_l).cwiseProduct(d_aff);
    dl_h_ = -lam_h + lam_h.cwiseQuotient(s_h).cwiseProduct(d_aff);
    const double ap = std::min(max_step(s_l, ds_l_), max_step(s_h, ds_h_));
    const double ad = std::min(max_step(lam_l, dl_l_), max_step(lam_h, dl_h_));
    const double mu_aff = ((s_l + ap * ds_l_).dot(lam_l + ad * dl_l_) + (s_h + ap * ds_h_).dot(lam_h + ad * dl_h_)) /
                          static_cast<double>(2 * M);
    const double sigma = std::pow(std::clamp(mu_aff / mu, 0.0, 1.0), 3);
    // Corrector: centring σμ and Mehrotra's second-order term, on the same factorization.
    const Eigen::VectorXd target_l = Eigen::VectorXd::Constant(M, sigma * mu) - ds_l_.cwiseProduct(dl_l_);
    const Eigen::VectorXd target_h = Eigen::VectorXd::Constant(M, sigma * mu) - ds_h_.cwiseProduct(dl_h_);
    r_ = -W_.cwiseProduct(du_) - target_l.cwiseQuotient(s_l) + target_h.cwiseQuotient(s_h);
    Eigen::VectorXd du_new, dx_new, nu_new;
    solve_newton(dx0, p_final, du_new, dx_new, nu_new);
    const Eigen::VectorXd d = du_new - du_;
    const Eigen::VectorXd dlam_l = (target_l - s_l.cwiseProduct(lam_l) - lam_l.cwiseProduct(d)).cwiseQuotient(s_l);
    const Eigen::VectorXd dlam_h = (target_h - s_h.cwiseProduct(lam_h) + lam_h.cwiseProduct(d)).cwiseQuotient(s_h);
    const double step_p = std::min(1.0, options_.step_fraction * std::min(max_step(s_l, d), max_step(s_h, -d)));
    const double step_d =
        std::min(1.0, options_.step_fraction * std::min(max_step(lam_l, dlam_l), max_step(lam_h, dlam_h)));
    du_ += step_p * d;
    dx_ += step_p * (dx_new - dx_);
    nu_ += step_d * (nu_new - nu_);
    lam_l += step_d * dlam_l;
    lam_h += step_d * dlam_h;
    res.iterations = it + 1;
    measure();
    if (res.stationarity <= options_.stationarity_tolerance && res.complementarity <= options_.tolerance) {
      res.converged = true;
      break;
    }
  }
  res.du = du_;
  res.dx = dx_;
  return res;
}

}  // namespace bipedlqr::tvlqr
