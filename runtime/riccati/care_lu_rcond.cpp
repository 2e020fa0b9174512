// P = U₂₁U₁₁⁻¹ from the stable subspace basis by an LU solve with partial pivoting — LAPACK above
// n = 32, written out up to it, where a LAPACK call costs more than its arithmetic — and the exact
// 1-norm reciprocal condition numbers of U₁₁ and R at those sizes.
#include "runtime/riccati/care_solver_impl.h"

namespace bipedlqr {

using care_internal::kExactRcondMax;
using care_internal::norm1;
using riccati_internal::symmetrize;
using riccati_internal::to_int;

bool CareSolver::Impl::recover_p(const ConstMatrixRef& Ub, double rho) {
  // Ub = [U₁₁; U₂₁] (2n×n). P̃ = U₂₁U₁₁⁻¹, i.e. P̃U₁₁ = U₂₁, from U₁₁ = ΠLU.
  LU = Ub.topRows(n);
  const double anorm = norm1(LU);
  // rcond₁(U₁₁) against the tolerance: false (refused) below it.
  const auto accept_rcond = [&](double rcond) {
    // NaN: the inverse overflowed (inf · 0), U₁₁ is as singular as it gets; report 0, not NaN.
    if (std::isnan(rcond)) rcond = 0;
    result.rcond_u11 = rcond;
    if (rcond >= options.u11_rcond_tolerance) return true;
    return refuse(CareStatus::singular_u11, "U11 is singular to working precision (rcond = %.3g < %.3g)", rcond,
                  options.u11_rcond_tolerance);
  };
  // P = ρ D⁻¹ P̃ D⁻¹ from Xt, which holds P̃ (or P̃ᵀ), symmetrized.
  const auto store_p = [&](bool transposed) {
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < n; ++i)
        result.P(i, j) = rho * (transposed ? Xt(j, i) : Xt(i, j)) * (dinv(i) * dinv(j));
    }
    symmetrize(result.P);
    return true;
  };
  if (n > kExactRcondMax) {
    int info = LAPACKE_dgetrf_work(LAPACK_COL_MAJOR, to_int(n), to_int(n), LU.data(), to_int(n), ipiv.data());
    if (info > 0) {
      result.rcond_u11 = 0;
      return refuse(CareStatus::singular_u11, "U11 is exactly singular (dgetrf info = %d)", info);
    }
    double rcond = 0;
    LAPACKE_dgecon_work(LAPACK_COL_MAJOR, '1', to_int(n), LU.data(), to_int(n), anorm, &rcond, work.data(),
                        iwork.data());
    if (!accept_rcond(rcond)) return false;
    // U₁₁ᵀP̃ᵀ = U₂₁ᵀ.
    Xt = Ub.bottomRows(n).transpose();
    LAPACKE_dgetrs_work(LAPACK_COL_MAJOR, 'T', to_int(n), to_int(n), LU.data(), to_int(n), ipiv.data(), Xt.data(),
                        to_int(n));
    return store_p(true);
  }

  // Small U₁₁: the partial-pivoting LU and the solve of dgetrf and dgetrs, written out as column
  // sweeps: at the biped's size each LAPACK call costs several times its arithmetic.
  double* const lu = LU.data();
  for (Eigen::Index k = 0; k < n; ++k) {
    double* const col_k = lu + k * n;
    Eigen::Index p = k;
    for (Eigen::Index i = k + 1; i < n; ++i) {
      if (std::abs(col_k[i]) > std::abs(col_k[p])) p = i;
    }
    ipiv(k) = static_cast<int>(p);  // 0-based, unlike dgetrf's
    if (col_k[p] == 0) {
      result.rcond_u11 = 0;
      return refuse(CareStatus::singular_u11, "U11 is exactly singular (zero pivot %d in its LU factorization)",
                    static_cast<int>(k + 1));
    }
    if (p != k) {
      for (Eigen::Index j = 0; j < n; ++j) std::swap(lu[k + j * n], lu[p + j * n]);
    }
    if (std::abs(col_k[k]) >= std::numeric_limits<double>::min()) {  // as dgetf2
      const double pivot_inv = 1 / col_k[k];
      for (Eigen::Index i = k + 1; i < n; ++i) col_k[i] *= pivot_inv;
    } else {
      for (Eigen::Index i = k + 1; i < n; ++i) col_k[i] /= col_k[k];
    }
    for (Eigen::Index j = k + 1; j < n; ++j) {
      double* const col_j = lu + j * n;
      const double u = col_j[k];
      for (Eigen::Index i = k + 1; i < n; ++i) col_j[i] -= col_k[i] * u;
    }
  }
  // P̃ΠLU = U₂₁: Y U = U₂₁ (Y = P̃ΠL) by columns left to right, then Z L = Y (Z = P̃Π) right to
  // left, then P̃ = ZΠᵀ by the column interchanges in reverse order; Xt holds Y, Z, P̃ in turn.
  double* const y = Xt.data();
  for (Eigen::Index j = 0; j < n; ++j) {
    double* const y_j = y + j * n;
    const double* const u_j = lu + j * n;
    for (Eigen::Index i = 0; i < n; ++i) y_j[i] = Ub(n + i, j);
    for (Eigen::Index k = 0; k < j; ++k) {
      const double u = u_j[k];
      const double* const y_k = y + k * n;
      for (Eigen::Index i = 0; i < n; ++i) y_j[i] -= y_k[i] * u;
    }
    const double u_inv = 1 / u_j[j];
    for (Eigen::Index i = 0; i < n; ++i) y_j[i] *= u_inv;
  }
  for (Eigen::Index j = n - 1; j >= 0; --j) {
    double* const z_j = y + j * n;
    const double* const l_j = lu + j * n;
    for (Eigen::Index k = j + 1; k < n; ++k) {
      const double l = l_j[k];
      const double* const z_k = y + k * n;
      for (Eigen::Index i = 0; i < n; ++i) z_j[i] -= z_k[i] * l;
    }
  }
  for (Eigen::Index k = n - 1; k >= 0; --k) {
    if (ipiv(k) != k) Xt.col(k).swap(Xt.col(ipiv(k)));
  }
  // rcond₁ = 1/(‖U₁₁‖₁‖U₁₁⁻¹‖₁) with the exact inverse U₁₁⁻¹ = U₁₁ᵀ + U₂₁ᵀP̃: the columns of
  // [U₁₁; U₂₁] are orthonormal, so U₂₁ᵀP̃ = U₂₁ᵀU₂₁U₁₁⁻¹ = (I − U₁₁ᵀU₁₁)U₁₁⁻¹. Independent dot
  // products of contiguous columns, as accurate as an inverse from the LU factors (relative error
  // O(ε·cond(U₁₁)), the error of P̃), at a fraction of the cost of its n triangular solves.
  double inv_norm = 0;
  for (Eigen::Index c = 0; c < n; ++c) {
    const double* const p_c = &Xt(0, c);
    double column = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double* const u21_i = Ub.data() + i * Ub.outerStride() + n;
      double s0 = Ub(c, i), s1 = 0;
      Eigen::Index k = 0;
      for (; k + 2 <= n; k += 2) {
        s0 += u21_i[k] * p_c[k];
        s1 += u21_i[k + 1] * p_c[k + 1];
      }
      if (k < n) s0 += u21_i[k] * p_c[k];
      column += std::abs(s0 + s1);
    }
    if (!(column <= inv_norm)) inv_norm = column;  // a NaN propagates to rcond (refused)
  }
  if (!accept_rcond(1 / (anorm * inv_norm))) return false;
  return store_p(false);
}

// rcond₁(R) from its Cholesky factor L: exact for m ≤ kExactRcondMax (from R⁻¹ = L⁻ᵀL⁻¹), LAPACK
// dpocon's estimate above.
double CareSolver::Impl::reciprocal_condition_r(double rnorm) {
  double rcond_r = 0;
  if (m <= kExactRcondMax) {
    // R⁻¹ = L⁻ᵀL⁻¹ with L⁻¹ by forward substitution (lower triangular, in Inv).
    Inv.topLeftCorner(m, m).setZero();
    for (Eigen::Index j = 0; j < m; ++j) {
      Inv(j, j) = 1 / L(j, j);
      for (Eigen::Index i = j + 1; i < m; ++i) {
        double s = 0;
        for (Eigen::Index k = j; k < i; ++k) s -= L(i, k) * Inv(k, j);
        Inv(i, j) = s / L(i, i);
      }
    }
    double inv_norm = 0;
    for (Eigen::Index j = 0; j < m; ++j) {
      double column = 0;
      for (Eigen::Index i = 0; i < m; ++i) {
        double s = 0;  // (L⁻ᵀL⁻¹)(i, j) = Σ_k L⁻¹(k, i) L⁻¹(k, j), k ≥ max(i, j)
        for (Eigen::Index k = std::max(i, j); k < m; ++k) s += Inv(k, i) * Inv(k, j);
        column += std::abs(s);
      }
      inv_norm = std::max(inv_norm, column);
    }
    rcond_r = 1 / (rnorm * inv_norm);
  } else {
    LAPACKE_dpocon_work(LAPACK_COL_MAJOR, 'L', to_int(m), L.data(), to_int(m), rnorm, &rcond_r, work.data(),
                        iwork.data());
  }
  return rcond_r;
}

}  // namespace bipedlqr
