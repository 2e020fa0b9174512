// Laub's Schur method on the 2n×2n Hamiltonian (SLICOT SB02MD's): balance, scale by ρ, ordered real
// Schur form; P follows from the stable invariant subspace (recover_p).
#include "runtime/riccati/care_solver_impl.h"

namespace bipedlqr {

using care_internal::half_log2;
using care_internal::select_smallest_half;
using riccati_internal::syrk_full;
using riccati_internal::to_int;

bool CareSolver::Impl::solve_hamiltonian() {
  const Eigen::Index n2 = 2 * n;
  syrk_full(1.0, Bh, 0.0, G);
  d.setOnes();
  dinv.setOnes();
  scaled = false;
  if (options.balance) {
    Mbal.topLeftCorner(n, n) = Abar.cwiseAbs();
    Mbal.block(0, n, n, n) = G.cwiseAbs();
    Mbal.block(n, 0, n, n) = Qbar.cwiseAbs();
    Mbal.block(n, n, n, n) = Abar.transpose().cwiseAbs();
    balance_from(n2);
  }
  // ρ from the 1-norms of the balanced Q̄ and G (column sums, as norm1), then H written in one
  // pass. D, D⁻¹ and ρ are powers of 2: every scaling below is exact (barring over/underflow).
  double qn = 0, gn = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    double q_col = 0, g_col = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      q_col += std::abs(Qbar(i, j)) * (d(i) * d(j));
      g_col += std::abs(G(i, j)) * (dinv(i) * dinv(j));
    }
    qn = std::max(qn, q_col);
    gn = std::max(gn, g_col);
  }
  double rho = 1;
  if (options.scale && qn > 0 && gn > 0) rho = std::ldexp(1.0, half_log2(qn / gn));
  const double rho_inv = 1 / rho;
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const double a = Abar(i, j) * (d(j) * dinv(i));
      H(i, j) = a;
      H(n + j, n + i) = -a;
      H(i, n + j) = -(G(i, j) * (dinv(i) * dinv(j))) * rho;
      H(n + i, j) = -(Qbar(i, j) * (d(i) * d(j))) * rho_inv;
    }
  }
  const double hnorm = H.stableNorm();  // entries beyond 1e154 would overflow norm()
  if (!std::isfinite(hnorm)) {
    return refuse(CareStatus::badly_scaled,
                  "the balanced and scaled Hamiltonian has entries beyond the range of double");
  }

  int sdim = 0;
  int info = LAPACKE_dgees_work(LAPACK_COL_MAJOR, 'V', 'N', nullptr, to_int(n2), H.data(), to_int(n2), &sdim, wr.data(),
                                wi.data(), U.data(), to_int(n2), work.data(), to_int(work.size()), bwork.data());
  if (info != 0) {
    return refuse(CareStatus::schur_failed, "the QR algorithm (dgees) did not converge on the Hamiltonian (info = %d)",
                  info);
  }
  if (!select_smallest_half(wr, wi, order, select)) {
    return refuse(CareStatus::imaginary_axis_eigenvalues,
                  "the Hamiltonian's spectrum cannot be split in halves: a complex pair sits at "
                  "the middle (real part %.3g): eigenvalues on the imaginary axis",
                  wr(order(n)));
  }
  int selected = 0;
  double s_cond = 0, sep = 0;
  info = LAPACKE_dtrsen_work(LAPACK_COL_MAJOR, 'N', 'V', select.data(), to_int(n2), H.data(), to_int(n2), U.data(),
                             to_int(n2), wr.data(), wi.data(), &selected, &s_cond, &sep, work.data(),
                             to_int(work.size()), iwork2.data(), to_int(iwork2.size()));
  if (info != 0 || selected != n) {
    return refuse(CareStatus::schur_failed,
                  "the Schur form of the Hamiltonian could not be reordered (dtrsen info = %d): "
                  "eigenvalues too close to each other",
                  info);
  }
  if (!check_axis_distance(wr, wi, hnorm, "Hamiltonian")) return false;
  for (Eigen::Index i = 0; i < n; ++i) result.closed_loop_eigenvalues(i) = {wr(i), wi(i)};
  return recover_p(U.leftCols(n), rho);
}

}  // namespace bipedlqr
