// Balancing for the CARE: the symplectic diagonal scaling x = Dx̃ of the Hamiltonian or of the
// extended pencil (CareOptions::balance), and the closed loop in the scaled coordinates.
#include "runtime/riccati/care_solver_impl.h"

namespace bipedlqr {

// Balancing of the magnitudes in Mbal (size×size, first 2n rows/columns = [x; λ]), made
// symplectic: dᵢ = 2^round((log2 sₓ,ᵢ − log2 s_λ,ᵢ)/2), so that diag(D, D⁻¹) approximates the
// balancing similarity. The balancing is LAPACK dgebal's ('S', radix 2, the 0.95 acceptance
// test) with 1-norms of the off-diagonal parts, written out because dgebal's 2-norm sweeps cost
// more than the rest of the setup at the biped's size.
void CareSolver::Impl::balance_from(Eigen::Index size) {
  constexpr double kRadix = 2;
  // Row and column sums are kept up to date as rows and columns are scaled, so a sweep costs
  // O(size) plus O(size) per scaling.
  auto rows = row_sum.head(size), cols = col_sum.head(size);
  rows.setZero();
  for (Eigen::Index j = 0; j < size; ++j) {
    Mbal(j, j) = 0;
    bal_scale(j) = 1;
    cols(j) = Mbal.col(j).head(size).sum();
    rows += Mbal.col(j).head(size);
  }
  bool converged = false;
  for (int sweep = 0; sweep < 64 && !converged; ++sweep) {
    converged = true;
    for (Eigen::Index i = 0; i < size; ++i) {
      double c = cols(i), r = rows(i);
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
      // Column i times f, row i divided by f (the diagonal entry is zero). f is a power of 2, so
      // multiplying by 1/f is the same exact operation as dividing, at a fraction of the cost.
      const double f_inv = 1 / f;
      bal_scale(i) *= f;
      double* const col_i = &Mbal(0, i);
      for (Eigen::Index k = 0; k < size; ++k) {
        rows(k) += (f - 1) * col_i[k];
        col_i[k] *= f;
      }
      for (Eigen::Index k = 0; k < size; ++k) {
        double& x = Mbal(i, k);
        cols(k) += (f_inv - 1) * x;
        x *= f_inv;
      }
      rows(i) = r;
      cols(i) = c;
      converged = false;
    }
  }
  scaled = false;
  for (Eigen::Index i = 0; i < n; ++i) {
    const int k = std::ilogb(bal_scale(i)) - std::ilogb(bal_scale(n + i));
    const int e = static_cast<int>(std::lround(0.5 * k));
    d(i) = std::ldexp(1.0, e);
    dinv(i) = std::ldexp(1.0, -e);
    if (e != 0) scaled = true;
  }
}

// X ← D⁻¹XD (the closed loop in the balanced coordinates x = Dx̃).
void CareSolver::Impl::scale_similar(Eigen::MatrixXd& M) const {
  if (!scaled) return;
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) M(i, j) *= d(j) * dinv(i);
  }
}

}  // namespace bipedlqr
