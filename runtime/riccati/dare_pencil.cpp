// The Schur method on the extended symplectic pencil (SLICOT SB02OD's, discrete case): balancing,
// the (2n+m) pencil compressed to 2n×2n by the QR factorization of its input block column, the
// ordered generalized Schur form, and P = Z₂₁Z₁₁⁻¹. R⁻¹ is never formed.
#include <algorithm>
#include <cmath>

#include "runtime/riccati/dare_solver_impl.h"

namespace bipedlqr {

using riccati_internal::symmetrize;
using riccati_internal::to_int;

// Balancing of the magnitudes |L| + |M| of the pencil, made symplectic as for the CARE
// (care_balance.cpp): the dgebal ('S', radix 2, the 0.95 acceptance test) sweeps on 1-norms of the
// off-diagonal parts give a scaling s of [x; λ; u], and dᵢ = 2^round((log2 sₓ,ᵢ − log2 s_λ,ᵢ)/2), so
// that x = Dx̃, λ = D⁻¹λ̃ approximates it (a λ-scaling other than D⁻¹ would not keep λ = Px).
void DareSolver::Impl::balance(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                               const Eigen::Ref<const Eigen::MatrixXd>* N) {
  const Eigen::Index n2 = 2 * n, size = 2 * n + m;
  Mbal.setZero();
  Mbal.topLeftCorner(n, n) = A.cwiseAbs();
  Mbal.block(0, n2, n, m) = B.cwiseAbs();
  Mbal.block(n, 0, n, n) = Qs.cwiseAbs();
  Mbal.block(n, n, n, n) = A.transpose().cwiseAbs();
  Mbal.block(n2, n, m, n) = B.transpose().cwiseAbs();
  Mbal.block(n2, n2, m, m) = Rs.cwiseAbs();
  if (N != nullptr) {
    Mbal.block(n, n2, n, m) = N->cwiseAbs();
    Mbal.block(n2, 0, m, n) = N->transpose().cwiseAbs();
  }
  constexpr double kRadix = 2;
  row_sum.setZero();
  for (Eigen::Index j = 0; j < size; ++j) {
    Mbal(j, j) = 0;
    bal_scale(j) = 1;
    col_sum(j) = Mbal.col(j).sum();
    row_sum += Mbal.col(j);
  }
  bool converged = false;
  for (int sweep = 0; sweep < 64 && !converged; ++sweep) {
    converged = true;
    for (Eigen::Index i = 0; i < size; ++i) {
      double c = col_sum(i), r = row_sum(i);
      if (c == 0 || r == 0) continue;
      const double total = c + r;
      double f = 1, g = r / kRadix;
      while (c < g && f < 1e150) {
        f *= kRadix;
        c *= kRadix;
        r /= kRadix;
        g /= kRadix;
      }
      g = c / kRadix;
      while (g >= r && f > 1e-150) {
        f /= kRadix;
        c /= kRadix;
        g /= kRadix;
        r *= kRadix;
      }
      if (c + r >= 0.95 * total) continue;
      // Column i times f, row i divided by f (f a power of 2: exact); the sums follow.
      const double f_inv = 1 / f;
      bal_scale(i) *= f;
      for (Eigen::Index k = 0; k < size; ++k) {
        row_sum(k) += (f - 1) * Mbal(k, i);
        Mbal(k, i) *= f;
      }
      for (Eigen::Index k = 0; k < size; ++k) {
        col_sum(k) += (f_inv - 1) * Mbal(i, k);
        Mbal(i, k) *= f_inv;
      }
      row_sum(i) = r;
      col_sum(i) = c;
      converged = false;
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const int k = std::ilogb(bal_scale(i)) - std::ilogb(bal_scale(n + i));
    const int e = static_cast<int>(std::lround(0.5 * k));
    d(i) = std::ldexp(1.0, e);
    dinv(i) = std::ldexp(1.0, -e);
    if (e != 0) scaled = true;
  }
}

// The cost scaling ρ and the input scaling u = Sũ of the balanced data (DareOptions::balance),
// both exact transformations (powers of 2) of the problem: Q̃, Ñ, R̃ divided by ρ give P̃ = P/ρ;
// B̃S, ÑS, SR̃S leave P unchanged. ρ = √(‖Q̃‖₁/‖G̃‖₁), G̃ = B̃R⁻¹B̃ᵀ, as the CARE's, makes the two
// blocks that couple x and λ equally large. S makes each column of [B̃; −Ñ; R̃] as large in its B̃
// part as in its R̃ part, so that the QR compression does not round B̃ away against R̃ (CAREX 2.6
// with ε = 1e8 sampled: ‖B‖ = 3e-9 against ‖R‖ = 1e6; direct nres 0.14 without, 1e-9 with).
void DareSolver::Impl::scale_cost_and_inputs() {
  Bh = Bt;
  riccati_internal::right_solve_lower_transposed(L, Bh);
  riccati_internal::syrk_full(1.0, Bh, 0.0, G);
  const double qn = Qt.cwiseAbs().colwise().sum().maxCoeff(), gn = G.cwiseAbs().colwise().sum().maxCoeff();
  if (qn > 0 && gn > 0 && std::isfinite(qn / gn)) {
    rho = std::ldexp(1.0, static_cast<int>(std::lround(0.5 * std::log2(qn / gn))));
    const double rho_inv = 1 / rho;
    Qt *= rho_inv;
    Nt *= rho_inv;
    Rt *= rho_inv;
  }
  for (Eigen::Index k = 0; k < m; ++k) {
    const double b = Bt.col(k).cwiseAbs().sum();
    s_in(k) = b > 0 ? std::ldexp(1.0, std::ilogb(b) - std::ilogb(Rt(k, k))) : 1.0;
  }
  for (Eigen::Index k = 0; k < m; ++k) {
    Bt.col(k) *= s_in(k);
    Nt.col(k) *= s_in(k);
    for (Eigen::Index i = 0; i < m; ++i) Rt(i, k) *= s_in(i) * s_in(k);
  }
}

bool DareSolver::Impl::solve_pencil(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                    const Eigen::Ref<const Eigen::MatrixXd>& B,
                                    const Eigen::Ref<const Eigen::MatrixXd>* N) {
  const Eigen::Index n2 = 2 * n, np = 2 * n + m;
  d.setOnes();
  dinv.setOnes();
  scaled = false;
  rho = 1;
  if (options.balance) balance(A, B, N);
  // x = Dx̃: Ã = D⁻¹AD, B̃ = D⁻¹B, Q̃ = DQD, Ñ = DN, and P = D⁻¹P̃D⁻¹. Powers of 2: exact.
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      At(i, j) = A(i, j) * (d(j) * dinv(i));
      Qt(i, j) = Qs(i, j) * (d(i) * d(j));
    }
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      Bt(i, j) = B(i, j) * dinv(i);
      Nt(i, j) = N != nullptr ? (*N)(i, j) * d(i) : 0.0;
    }
  }
  Rt = Rs;
  if (options.balance) scale_cost_and_inputs();

  // Columns 0..2n-1: the first two block columns of L = [A 0 B; −Q I −N; Nᵀ 0 R]; columns 2n..4n-1:
  // those of M = [I 0 0; 0 Aᵀ 0; 0 −Bᵀ 0] (whose last block column is zero).
  X2.setZero();
  X2.topLeftCorner(n, n) = At;
  X2.block(n, 0, n, n) = -Qt;
  X2.block(n, n, n, n).setIdentity();
  X2.block(n2, 0, m, n) = Nt.transpose();
  X2.block(0, n2, n, n).setIdentity();
  X2.block(n, n2 + n, n, n) = At.transpose();
  X2.block(n2, n2 + n, m, n) = -Bt.transpose();
  Wq.topRows(n) = Bt;
  Wq.middleRows(n, n) = -Nt;
  Wq.bottomRows(m) = Rt;
  // [B; −N; R] = QR: the last 2n rows of Qᵀ(L − μM) are free of the input block column.
  LAPACKE_dgeqrf_work(LAPACK_COL_MAJOR, to_int(np), to_int(m), Wq.data(), to_int(np), tau.data(), work.data(),
                      to_int(work.size()));
  LAPACKE_dormqr_work(LAPACK_COL_MAJOR, 'L', 'T', to_int(np), to_int(2 * n2), to_int(m), Wq.data(), to_int(np),
                      tau.data(), X2.data(), to_int(np), work.data(), to_int(work.size()));
  Hc = X2.block(m, 0, n2, n2);
  Jc = X2.block(m, n2, n2, n2);

  int sdim = 0;
  int info = LAPACKE_dgges_work(LAPACK_COL_MAJOR, 'N', 'V', 'N', nullptr, to_int(n2), Hc.data(), to_int(n2), Jc.data(),
                                to_int(n2), &sdim, alphar.data(), alphai.data(), beta.data(), nullptr, 1, Z.data(),
                                to_int(n2), work.data(), to_int(work.size()), bwork.data());
  if (info != 0) {
    return refuse(DareStatus::schur_failed, "the QZ algorithm (dgges) did not converge on the pencil (info = %d)",
                  info);
  }
  // |μ| = |α|/β, infinite for β = 0 (A singular: the pencil has infinite eigenvalues, never
  // selected). The two of a complex pair get the same modulus, that of the first, so that the
  // ranking keeps them adjacent (ties by index) and a cut between them is detected.
  const auto moduli = [&] {
    for (Eigen::Index i = 0; i < n2; ++i) {
      modulus(i) =
          beta(i) != 0 ? std::hypot(alphar(i), alphai(i)) / std::abs(beta(i)) : std::numeric_limits<double>::infinity();
      if (std::isnan(modulus(i))) modulus(i) = std::numeric_limits<double>::infinity();
      if (i > 0 && alphai(i) < 0 && alphai(i - 1) > 0) modulus(i) = modulus(i - 1);
    }
  };
  moduli();
  // The n of smallest modulus, by ranking rather than by |μ| < 1: the inside half of a spectrum
  // symmetric about the unit circle (μ ↔ 1/μ̄) also when rounding moves one near the circle across.
  for (Eigen::Index i = 0; i < n2; ++i) order(i) = static_cast<int>(i);
  const auto before = [&](int a, int b) { return modulus(a) < modulus(b) || (modulus(a) == modulus(b) && a < b); };
  std::nth_element(order.data(), order.data() + n, order.data() + n2, before);
  for (Eigen::Index i = 0; i < n2; ++i) select(order(i)) = i < n;
  for (Eigen::Index i = 0; i + 1 < n2; ++i) {
    if (alphai(i) > 0 && select(i) != select(i + 1)) {
      return refuse(DareStatus::unit_circle_eigenvalues,
                    "the pencil's spectrum cannot be split in halves: a complex pair of modulus %.17g sits at the "
                    "middle: eigenvalues on the unit circle",
                    modulus(i));
    }
  }
  int selected = 0;
  double pl = 0, pr = 0, dif[2] = {0, 0};
  double dummy_q = 0;
  info = LAPACKE_dtgsen_work(LAPACK_COL_MAJOR, 0, 0, 1, select.data(), to_int(n2), Hc.data(), to_int(n2), Jc.data(),
                             to_int(n2), alphar.data(), alphai.data(), beta.data(), &dummy_q, 1, Z.data(), to_int(n2),
                             &selected, &pl, &pr, dif, work.data(), to_int(work.size()), iwork2.data(),
                             to_int(iwork2.size()));
  if (info != 0 || selected != n) {
    return refuse(DareStatus::schur_failed,
                  "the generalized Schur form of the pencil could not be reordered (dtgsen info = %d): eigenvalues "
                  "too close to each other",
                  info);
  }
  moduli();
  double closest = std::numeric_limits<double>::infinity();
  Eigen::Index at = 0;
  for (Eigen::Index i = 0; i < n2; ++i) {
    const double distance = std::abs(modulus(i) - 1);
    if (distance < closest) {
      closest = distance;
      at = i;
    }
  }
  if (closest <= options.unit_circle_tolerance) {
    return refuse(DareStatus::unit_circle_eigenvalues,
                  "the pencil has the eigenvalue %.6g%+.6gi of modulus %.17g, within %.3g of the unit circle",
                  alphar(at) / beta(at), alphai(at) / beta(at), modulus(at), options.unit_circle_tolerance);
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(modulus(i) < 1)) {
      return refuse(DareStatus::unit_circle_eigenvalues,
                    "the pencil has fewer than n = %d eigenvalues inside the unit circle (the %d-th smallest "
                    "modulus is %.6g)",
                    to_int(n), to_int(i + 1), modulus(i));
    }
  }
  return recover_p();
}

// P̃ = Z₂₁Z₁₁⁻¹ from the deflating subspace basis [Z₁₁; Z₂₁], i.e. Z₁₁ᵀP̃ = Z₂₁ᵀ (P̃ symmetric), by
// an LU solve with partial pivoting; P = ρD⁻¹P̃D⁻¹, symmetrized.
bool DareSolver::Impl::recover_p() {
  LU = Z.topLeftCorner(n, n);
  const double anorm = LU.cwiseAbs().colwise().sum().maxCoeff();
  int info = LAPACKE_dgetrf_work(LAPACK_COL_MAJOR, to_int(n), to_int(n), LU.data(), to_int(n), ipiv.data());
  if (info > 0) {
    result.rcond_u11 = 0;
    return refuse(DareStatus::singular_u11, "Z11 is exactly singular (dgetrf info = %d)", info);
  }
  double rcond = 0;
  LAPACKE_dgecon_work(LAPACK_COL_MAJOR, '1', to_int(n), LU.data(), to_int(n), anorm, &rcond, work.data(), iwork.data());
  if (std::isnan(rcond)) rcond = 0;
  result.rcond_u11 = rcond;
  if (!(rcond >= options.u11_rcond_tolerance)) {
    return refuse(DareStatus::singular_u11, "Z11 is singular to working precision (rcond = %.3g < %.3g)", rcond,
                  options.u11_rcond_tolerance);
  }
  Xt = Z.bottomLeftCorner(n, n).transpose();
  LAPACKE_dgetrs_work(LAPACK_COL_MAJOR, 'T', to_int(n), to_int(n), LU.data(), to_int(n), ipiv.data(), Xt.data(),
                      to_int(n));
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) result.P(i, j) = rho * Xt(j, i) * (dinv(i) * dinv(j));
  }
  symmetrize(result.P);
  if (!result.P.allFinite()) return refuse(DareStatus::singular_u11, "P = Z21 Z11^-1 is not finite");
  return true;
}

}  // namespace bipedlqr
