// The extended-pencil (QZ) method (SLICOT SB02OD's): the (2n+m) pencil compressed to 2n×2n by the
// QR factorization of its input block column, then the ordered generalized Schur form; R⁻¹ is never
// formed.
#include "runtime/riccati/care_solver_impl.h"

namespace bipedlqr {

using care_internal::half_log2;
using care_internal::norm1;
using care_internal::select_smallest_half;
using riccati_internal::syrk_full;
using riccati_internal::to_int;

bool CareSolver::Impl::solve_pencil(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                    const Eigen::Ref<const Eigen::MatrixXd>& B,
                                    const Eigen::Ref<const Eigen::MatrixXd>* N) {
  const Eigen::Index n2 = 2 * n, np = 2 * n + m;
  // The pencil is built from A, B, Q, N, R themselves: Ā and Q̄ would need R⁻¹.
  d.setOnes();
  dinv.setOnes();
  scaled = false;
  if (options.balance) {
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
    balance_from(np);
  }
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
  double rho = 1;
  syrk_full(1.0, Bh, 0.0, G);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) Gt(i, j) = G(i, j) * (dinv(i) * dinv(j));
  }
  const double qn = norm1(Qt), gn = norm1(Gt);
  // Only when ‖Q‖ > ‖G‖, as SLICOT SB02MD does: scaling up a tiny R (cheap control) made the
  // compression lose accuracy in every γ-sweep we ran, while CAREX 2.6 (ε = 1e8, ‖Q‖ ≫ ‖G‖)
  // needs it.
  if (options.scale && qn > 0 && gn > 0 && qn > gn) {
    rho = std::ldexp(1.0, half_log2(qn / gn));
    Qt /= rho;
    Nt /= rho;
    Rt /= rho;
  }

  // Columns 0..2n-1: the pencil's first block columns; columns 2n..4n-1: those of diag(I, I, 0).
  X2.setZero();
  X2.topLeftCorner(n, n) = At;
  X2.block(n, 0, n, n) = -Qt;
  X2.block(n, n, n, n) = -At.transpose();
  X2.block(n2, 0, m, n) = Nt.transpose();
  X2.block(n2, n, m, n) = Bt.transpose();
  X2.block(0, n2, n2, n2).setIdentity();
  Wq.topRows(n) = Bt;
  Wq.middleRows(n, n) = -Nt;
  Wq.bottomRows(m) = Rt;
  // [B; −N; R] = QR: the last 2n rows of Qᵀ·pencil are free of the input block column.
  LAPACKE_dgeqrf_work(LAPACK_COL_MAJOR, to_int(np), to_int(m), Wq.data(), to_int(np), tau.data(), work.data(),
                      to_int(work.size()));
  LAPACKE_dormqr_work(LAPACK_COL_MAJOR, 'L', 'T', to_int(np), to_int(2 * n2), to_int(m), Wq.data(), to_int(np),
                      tau.data(), X2.data(), to_int(np), work.data(), to_int(work.size()));
  Hc = X2.block(m, 0, n2, n2);
  Jc = X2.block(m, n2, n2, n2);
  const double hnorm = Hc.stableNorm();  // entries beyond 1e154 would overflow norm()
  if (!std::isfinite(hnorm)) {
    return refuse(CareStatus::badly_scaled,
                  "the balanced and scaled compressed pencil has entries beyond the range of double");
  }

  int sdim = 0;
  int info = LAPACKE_dgges_work(LAPACK_COL_MAJOR, 'N', 'V', 'N', nullptr, to_int(n2), Hc.data(), to_int(n2), Jc.data(),
                                to_int(n2), &sdim, alphar.data(), alphai.data(), beta.data(), nullptr, 1, Z.data(),
                                to_int(n2), work.data(), to_int(work.size()), bwork.data());
  if (info != 0) {
    return refuse(CareStatus::schur_failed, "the QZ algorithm (dgges) did not converge on the pencil (info = %d)",
                  info);
  }
  // Infinite eigenvalues (β = 0, R numerically singular) sort last and are never selected.
  for (Eigen::Index i = 0; i < n2; ++i) {
    lambda_re(i) = beta(i) != 0 ? alphar(i) / beta(i) : std::numeric_limits<double>::infinity();
    wi(i) = beta(i) != 0 ? alphai(i) / beta(i) : 0.0;
  }
  if (!select_smallest_half(lambda_re, wi, order, select)) {
    return refuse(CareStatus::imaginary_axis_eigenvalues,
                  "the pencil's spectrum cannot be split in halves: a complex pair sits at the "
                  "middle (real part %.3g): eigenvalues on the imaginary axis",
                  lambda_re(order(n)));
  }
  int selected = 0;
  double pl = 0, pr = 0, dif[2] = {0, 0};
  double dummy_q = 0;
  info = LAPACKE_dtgsen_work(LAPACK_COL_MAJOR, 0, 0, 1, select.data(), to_int(n2), Hc.data(), to_int(n2), Jc.data(),
                             to_int(n2), alphar.data(), alphai.data(), beta.data(), &dummy_q, 1, Z.data(), to_int(n2),
                             &selected, &pl, &pr, dif, work.data(), to_int(work.size()), iwork2.data(),
                             to_int(iwork2.size()));
  if (info != 0 || selected != n) {
    return refuse(CareStatus::schur_failed,
                  "the generalized Schur form of the pencil could not be reordered (dtgsen info "
                  "= %d): eigenvalues too close to each other",
                  info);
  }
  for (Eigen::Index i = 0; i < n2; ++i) {
    lambda_re(i) = beta(i) != 0 ? alphar(i) / beta(i) : std::numeric_limits<double>::infinity();
    wi(i) = beta(i) != 0 ? alphai(i) / beta(i) : 0.0;
  }
  if (!check_axis_distance(lambda_re, wi, hnorm, "pencil")) return false;
  for (Eigen::Index i = 0; i < n; ++i) {
    result.closed_loop_eigenvalues(i) = {alphar(i) / beta(i), alphai(i) / beta(i)};
  }
  return recover_p(Z.leftCols(n), rho);
}

}  // namespace bipedlqr
