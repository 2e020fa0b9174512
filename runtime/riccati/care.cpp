#include "runtime/riccati/care.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdarg>
#include <cstdio>
#include <limits>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "runtime/common/enum_names.h"
#include "runtime/common/error.h"
#include "runtime/riccati/blas_lapack.h"
#include "runtime/riccati/care_residual.h"
#include "runtime/riccati/lyapunov.h"

namespace bipedlqr {

using riccati_internal::ConstMatrixRef;
using riccati_internal::gemm;
using riccati_internal::MatrixRef;
using riccati_internal::query_size;
using riccati_internal::symmetrize;
using riccati_internal::syrk_full;
using riccati_internal::to_int;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
// The reported closed-loop eigenvalues are exact for a matrix within this relative Frobenius
// distance of the returned A − BK (see CareResult::closed_loop_eigenvalues).
constexpr double kEigenvalueBackwardError = 1e-10;
// Up to this size the 1-norm reciprocal condition numbers of R and U₁₁ are computed exactly from
// the inverse, which at the biped's size costs less than LAPACK's estimators (dpocon, dgecon).
constexpr Eigen::Index kExactRcondMax = 32;
// Relative mismatch of Σλᵢ and trace(A − BK) above which the Hamiltonian's eigenvalues are not
// trusted as the closed loop's (see check_closed_loop).
constexpr double kTraceTolerance = 1e-6;

// Marks in `select` the half of the 2n eigenvalues re + i·im with the smallest real parts,
// which for a Hamiltonian spectrum (symmetric about the imaginary axis) is the stable half, also
// when rounding has moved eigenvalues near the axis to the wrong side. `order` is workspace
// (2n). Returns false if the cut would split a complex-conjugate pair.
template <typename Select>
bool select_smallest_half(const Eigen::VectorXd& re, const Eigen::VectorXd& im, Eigen::VectorXi& order,
                          Select& select) {
  const Eigen::Index size = re.size(), half = size / 2;
  for (Eigen::Index i = 0; i < size; ++i) order(i) = static_cast<int>(i);
  // A total order (ties by index), so the partition is the sorted order's: its first half, and
  // at position half the smallest of the rest. The largest of the first half is found by a scan.
  const auto before = [&re](int a, int b) { return re(a) < re(b) || (re(a) == re(b) && a < b); };
  std::nth_element(order.data(), order.data() + half, order.data() + size, before);
  for (Eigen::Index i = 0; i < size; ++i) select(order(i)) = i < half;
  int last = order(0);
  for (Eigen::Index i = 1; i < half; ++i) {
    if (before(last, order(i))) last = order(i);
  }
  const int next = order(half);
  return !(im(last) != 0 && re(last) == re(next) && im(next) == -im(last));
}

double norm1(const ConstMatrixRef& X) {
  double best = 0;
  for (Eigen::Index j = 0; j < X.cols(); ++j) {
    double s = 0;
    for (Eigen::Index i = 0; i < X.rows(); ++i) s += std::abs(X(i, j));
    best = std::max(best, s);
  }
  return best;
}

double max_abs(const ConstMatrixRef& X) {
  double best = 0;
  for (Eigen::Index j = 0; j < X.cols(); ++j) {
    for (Eigen::Index i = 0; i < X.rows(); ++i) best = std::max(best, std::abs(X(i, j)));
  }
  return best;
}

// Power-of-2 exponent nearest to log2(x) / 2 (x > 0), so that 2^k ≈ √x.
int half_log2(double x) { return static_cast<int>(std::lround(0.5 * std::log2(x))); }

std::string size_string(const Eigen::Ref<const Eigen::MatrixXd>& X) {
  return std::to_string(X.rows()) + "x" + std::to_string(X.cols());
}

void check_input(const char* name, const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::Index rows, Eigen::Index cols) {
  if (X.rows() != rows || X.cols() != cols) {
    throw InvalidArgument("CareSolver::compute: " + std::string(name) + " is " + size_string(X) + ", expected " +
                          std::to_string(rows) + "x" + std::to_string(cols));
  }
  if (!X.allFinite()) {
    throw InvalidArgument("CareSolver::compute: " + std::string(name) + " has a non-finite entry");
  }
}

void check_symmetric(const char* name, const Eigen::Ref<const Eigen::MatrixXd>& X) {
  double asym = 0;
  for (Eigen::Index j = 0; j < X.cols(); ++j) {
    for (Eigen::Index i = 0; i < j; ++i) asym = std::max(asym, std::abs(X(i, j) - X(j, i)));
  }
  if (asym > 1e-10 * max_abs(X)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "CareSolver::compute: %s is not symmetric (max |%s - %sT| = %.3g)", name, name, name,
                  asym);
    throw InvalidArgument(buf);
  }
}

}  // namespace

namespace {
constexpr EnumName<CareStatus> kCareStatusNames[] = {
    {CareStatus::success, "success"},
    {CareStatus::r_not_positive_definite, "r_not_positive_definite"},
    {CareStatus::q_not_positive_semidefinite, "q_not_positive_semidefinite"},
    {CareStatus::not_stabilizable, "not_stabilizable"},
    {CareStatus::imaginary_axis_eigenvalues, "imaginary_axis_eigenvalues"},
    {CareStatus::singular_u11, "singular_u11"},
    {CareStatus::schur_failed, "schur_failed"},
    {CareStatus::not_stabilizing, "not_stabilizing"}};
constexpr EnumName<CareMethod> kCareMethodNames[] = {
    {CareMethod::automatic, "auto"}, {CareMethod::hamiltonian, "hamiltonian"}, {CareMethod::pencil, "pencil"}};
}  // namespace

const char* to_string(CareStatus status) { return enum_to_string(kCareStatusNames, status); }
const char* to_string(CareMethod method) { return enum_to_string(kCareMethodNames, method); }
CareMethod parse_care_method(std::string_view name, std::string_view what) {
  return parse_enum(kCareMethodNames, name, what);
}

struct CareSolver::Impl {
  Impl(Eigen::Index n, Eigen::Index m, const CareOptions& options);

  void compute(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
               const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
               const Eigen::Ref<const Eigen::MatrixXd>* N);

  bool refuse(CareStatus status, const char* format, ...);
  bool solve_hamiltonian();
  bool solve_pencil(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                    const Eigen::Ref<const Eigen::MatrixXd>* N);
  void balance_from(Eigen::Index size);
  bool recover_p(const ConstMatrixRef& U, double rho);
  bool check_axis_distance(const Eigen::VectorXd& re, const Eigen::VectorXd& im, double hnorm, const char* what);
  void refine(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
              const Eigen::Ref<const Eigen::MatrixXd>& Nr);
  void diagnose(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B);
  void check_closed_loop(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B);
  void factor_closed_loop(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B);
  void scale_similar(Eigen::MatrixXd& M) const;
  void copy_lyapunov_eigenvalues();

  Eigen::Index n, m;
  CareOptions options;
  CareResult result;

  // Symmetrized weights, R's Cholesky factor, and the R⁻¹-free data of the Hamiltonian.
  Eigen::MatrixXd Qs, Rs, L, Bh, Nh, Abar, Qbar, G, Nzero;
  bool has_n = false;
  // The reported eigenvalues come from a Schur form of the current A − BK (not the Hamiltonian).
  bool closed_loop_current = false;
  // State scaling x = D x̃ (powers of 2, so exact) and the scaled data.
  Eigen::VectorXd d, dinv;
  bool scaled = false;
  Eigen::MatrixXd At, Bt, Qt, Nt, Rt, Gt;
  // Balancing and the Hamiltonian.
  Eigen::MatrixXd Mbal, H, U;
  Eigen::VectorXd bal_scale, row_sum, col_sum, wr, wi;
  // Extended pencil, its QR compression and QZ.
  Eigen::MatrixXd X2, Wq, Hc, Jc, Z;
  Eigen::VectorXd tau, alphar, alphai, beta;
  // P = U₂₁U₁₁⁻¹.
  Eigen::MatrixXd LU, Xt, Inv;
  Eigen::VectorXi ipiv, iwork;
  Eigen::Matrix<lapack_logical, Eigen::Dynamic, 1> bwork, select;
  Eigen::VectorXi order, iwork2;
  Eigen::VectorXd lambda_re;
  Eigen::VectorXd work, evals;
  // Residual and refinement.
  CareResidual residual;
  LyapunovSolver lyapunov;
  Eigen::MatrixXd Res, ResC, PC, KC, Ac, C, X;
  char buffer[512];
};

CareSolver::Impl::Impl(Eigen::Index n_, Eigen::Index m_, const CareOptions& options_)
    : n(n_),
      m(m_),
      options(options_),
      residual(std::max<Eigen::Index>(n_, 1), std::max<Eigen::Index>(m_, 1)),
      lyapunov(std::max<Eigen::Index>(n_, 1)) {
  const Eigen::Index n2 = 2 * n, np = 2 * n + m;
  result.P.resize(n, n);
  result.K.resize(m, n);
  result.closed_loop_eigenvalues.resize(n);
  result.message.reserve(sizeof buffer);
  Qs.resize(n, n);
  Rs.resize(m, m);
  L.resize(m, m);
  Bh.resize(n, m);
  Nh.resize(n, m);
  Abar.resize(n, n);
  Qbar.resize(n, n);
  G.resize(n, n);
  d.resize(n);
  dinv.resize(n);
  At.resize(n, n);
  Bt.resize(n, m);
  Qt.resize(n, n);
  Nt.resize(n, m);
  Rt.resize(m, m);
  Gt.resize(n, n);
  Mbal.resize(np, np);
  bal_scale.resize(np);
  row_sum.resize(np);
  col_sum.resize(np);
  H.resize(n2, n2);
  U.resize(n2, n2);
  wr.resize(n2);
  wi.resize(n2);
  X2.resize(np, 2 * n2);
  Wq.resize(np, m);
  Hc.resize(n2, n2);
  Jc.resize(n2, n2);
  Z.resize(n2, n2);
  tau.resize(m);
  alphar.resize(n2);
  alphai.resize(n2);
  beta.resize(n2);
  LU.resize(n, n);
  Xt.resize(n, n);
  const Eigen::Index inv_size = m <= kExactRcondMax ? m : 0;
  Inv.resize(inv_size, inv_size);
  ipiv.resize(n);
  iwork.resize(std::max(n, m));
  bwork.resize(n2);
  evals.resize(n);
  select.resize(n2);
  order.resize(n2);
  lambda_re.resize(n2);
  Res.resize(n, n);
  ResC.resize(n, n);
  PC.resize(n, n);
  KC.resize(m, n);
  Ac.resize(n, n);
  C.resize(n, n);
  X.resize(n, n);

  // Workspace queries; one array serves every LAPACK call.
  int lwork = std::max<int>({1, to_int(4 * n), to_int(3 * m)});
  double q = 0;
  int sdim = 0;
  LAPACKE_dgees_work(LAPACK_COL_MAJOR, 'V', 'N', nullptr, to_int(n2), H.data(), to_int(n2), &sdim, wr.data(), wi.data(),
                     U.data(), to_int(n2), &q, -1, bwork.data());
  lwork = std::max(lwork, query_size(q));
  LAPACKE_dgges_work(LAPACK_COL_MAJOR, 'N', 'V', 'N', nullptr, to_int(n2), Hc.data(), to_int(n2), Jc.data(), to_int(n2),
                     &sdim, alphar.data(), alphai.data(), beta.data(), nullptr, 1, Z.data(), to_int(n2), &q, -1,
                     bwork.data());
  lwork = std::max(lwork, query_size(q));
  // dtrsen (JOB = 'N') needs n2 doubles; dtgsen (IJOB = 0) 4n2 + 16.
  lwork = std::max(lwork, to_int(4 * n2 + 16));
  iwork2.resize(std::max<Eigen::Index>(1, n2 + 6));
  LAPACKE_dgeqrf_work(LAPACK_COL_MAJOR, to_int(np), to_int(m), Wq.data(), to_int(np), tau.data(), &q, -1);
  lwork = std::max(lwork, query_size(q));
  LAPACKE_dormqr_work(LAPACK_COL_MAJOR, 'L', 'T', to_int(np), to_int(2 * n2), to_int(m), Wq.data(), to_int(np),
                      tau.data(), X2.data(), to_int(np), &q, -1);
  lwork = std::max(lwork, query_size(q));
  LAPACKE_dsyev_work(LAPACK_COL_MAJOR, 'N', 'L', to_int(n), Qbar.data(), to_int(n), evals.data(), &q, -1);
  lwork = std::max(lwork, query_size(q));
  work.resize(lwork);
}

bool CareSolver::Impl::refuse(CareStatus status, const char* format, ...) {
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof buffer, format, args);
  va_end(args);
  result.status = status;
  result.message.assign(buffer);
  // A refusal leaves nothing that could be mistaken for a gain.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  result.P.setConstant(nan);
  result.K.setConstant(nan);
  result.closed_loop_eigenvalues.setConstant({nan, nan});
  result.nres = nan;
  return false;
}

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
  const double hnorm = H.norm();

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
  const double hnorm = Hc.norm();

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

// After reordering, the first n eigenvalues are the selected half. Refuses if any eigenvalue
// lies within imaginary_axis_tolerance·‖H‖ of the axis, or if a selected one is not stable.
bool CareSolver::Impl::check_axis_distance(const Eigen::VectorXd& re, const Eigen::VectorXd& im, double hnorm,
                                           const char* what) {
  double closest = std::numeric_limits<double>::infinity();
  Eigen::Index at = 0;
  for (Eigen::Index i = 0; i < 2 * n; ++i) {
    if (std::abs(re(i)) < closest) {
      closest = std::abs(re(i));
      at = i;
    }
  }
  if (closest <= options.imaginary_axis_tolerance * hnorm) {
    return refuse(CareStatus::imaginary_axis_eigenvalues,
                  "the %s has the eigenvalue %.6g%+.6gi within %.3g·‖H‖_F of the imaginary axis "
                  "(‖H‖_F = %.3g)",
                  what, re(at), im(at), options.imaginary_axis_tolerance, hnorm);
  }
  return true;
}

bool CareSolver::Impl::recover_p(const ConstMatrixRef& Ub, double rho) {
  // Ub = [U₁₁; U₂₁] (2n×n). P̃ = U₂₁U₁₁⁻¹, i.e. P̃U₁₁ = U₂₁, from U₁₁ = ΠLU.
  LU = Ub.topRows(n);
  const double anorm = norm1(LU);
  // rcond₁(U₁₁) against the tolerance: false (refused) below it.
  const auto accept_rcond = [&](double rcond) {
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

void CareSolver::Impl::compute(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                               const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                               const Eigen::Ref<const Eigen::MatrixXd>* N) {
  check_input("A", A, n, n);
  check_input("B", B, n, m);
  check_input("Q", Q, n, n);
  check_input("R", R, m, m);
  if (N != nullptr) check_input("N", *N, n, m);
  check_symmetric("Q", Q);
  check_symmetric("R", R);
  has_n = N != nullptr;

  result.status = CareStatus::success;
  result.message.clear();
  result.refinement_steps = 0;
  result.nres = result.nres_direct = std::numeric_limits<double>::quiet_NaN();
  result.rcond_u11 = result.rcond_r = 0;

  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) Qs(i, j) = 0.5 * (Q(i, j) + Q(j, i));
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index i = 0; i < m; ++i) Rs(i, j) = 0.5 * (R(i, j) + R(j, i));
  }

  // R = LLᵀ.
  L = Rs;
  const double rnorm = norm1(Rs);
  int info = riccati_internal::cholesky_lower(L);
  if (info > 0) {
    refuse(CareStatus::r_not_positive_definite,
           "R is not positive definite (its Cholesky factorization fails at pivot %d)", info);
    return;
  }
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
  result.rcond_r = rcond_r;
  if (!(rcond_r >= kEps)) {
    refuse(CareStatus::r_not_positive_definite, "R is singular to working precision (rcond = %.3g)", rcond_r);
    return;
  }

  // B̂ = BL⁻ᵀ, N̂ = NL⁻ᵀ; Ā = A − B̂N̂ᵀ, Q̄ = Q − N̂N̂ᵀ (= A, Q when N = 0).
  Bh = B;
  riccati_internal::right_solve_lower_transposed(L, Bh);
  Abar = A;
  Qbar = Qs;
  if (has_n) {
    Nh = *N;
    riccati_internal::right_solve_lower_transposed(L, Nh);
    gemm(false, true, -1.0, Bh, Nh, 1.0, Abar);
    syrk_full(-1.0, Nh, 1.0, Qbar);
  }

  if (!options.allow_indefinite_q) {
    // Q̄ ⪰ −δI with δ = psd_tolerance·‖Q̄‖₁ iff Q̄ + δI has a Cholesky factor (the factorization's
    // backward error, about nε‖Q̄‖, is far below δ). Only a refusal pays for the eigenvalue.
    const double qnorm = norm1(Qbar);
    C = Qbar;
    C.diagonal().array() += options.psd_tolerance * qnorm;
    if (qnorm > 0 && riccati_internal::cholesky_lower(C) != 0) {
      C = Qbar;
      LAPACKE_dsyev_work(LAPACK_COL_MAJOR, 'N', 'L', to_int(n), C.data(), to_int(n), evals.data(), work.data(),
                         to_int(work.size()));
      refuse(CareStatus::q_not_positive_semidefinite,
             has_n ? "Q - N R^-1 N^T is not positive semidefinite (eigenvalue %.6g, 1-norm %.6g)"
                   : "Q is not positive semidefinite (eigenvalue %.6g, 1-norm %.6g)",
             evals(0), qnorm);
      return;
    }
  }

  CareMethod method = options.method;
  if (method == CareMethod::automatic) {
    method = rcond_r < options.auto_pencil_rcond ? CareMethod::pencil : CareMethod::hamiltonian;
  }
  result.method = method;
  const bool ok = method == CareMethod::pencil ? solve_pencil(A, B, N) : solve_hamiltonian();
  if (!ok) {
    diagnose(A, B);
    return;
  }

  const Eigen::Ref<const Eigen::MatrixXd>& Nr = has_n ? *N : Eigen::Ref<const Eigen::MatrixXd>(Nzero);
  // Res is the right-hand side of the first refinement step.
  result.nres = result.nres_direct =
      residual.evaluate(A, B, Qs, Rs, Nr, result.P, options.refine ? &Res : nullptr, &result.K);
  closed_loop_current = false;
  if (options.refine) refine(A, B, Nr);
  if (!closed_loop_current) check_closed_loop(A, B);

  double abscissa = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < n; ++i) {
    abscissa = std::max(abscissa, result.closed_loop_eigenvalues(i).real());
  }
  if (!(abscissa < 0)) {
    refuse(CareStatus::not_stabilizing, "the computed solution does not stabilize: max Re eig(A - BK) = %.3g",
           abscissa);
    diagnose(A, B);
  }
}

void CareSolver::Impl::refine(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                              const Eigen::Ref<const Eigen::MatrixXd>& Nr) {
  // Newton–Kleinman: Res(P + X) = Res(P) + AcᵀX + XAc − XGX with Ac = A − BK, so
  // AcᵀX + XAc = −Res(P) removes the first-order part. Res comes from the long-double
  // evaluation, which is what lets the step improve on the direct solution's rounding errors.
  // The Lyapunov equation is solved in the balanced coordinates x = Dx̃.
  bool stale = false;  // the reported eigenvalues are not yet those of the current A − BK
  const double b_norm = B.norm();
  for (int step = 0; step < options.max_refinement_steps; ++step) {
    if (!(result.nres > options.refinement_target)) break;
    Ac = A;
    gemm(false, false, -1.0, B, result.K, 1.0, Ac);
    const double ac_norm = Ac.norm();
    scale_similar(Ac);
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < n; ++i) C(i, j) = Res(i, j) * (d(i) * d(j));
    }
    if (lyapunov.factor(Ac) != LyapunovSolver::Status::success) break;
    copy_lyapunov_eigenvalues();
    stale = false;
    closed_loop_current = true;
    // From a non-stabilizing P the Newton iteration does not converge to the stabilizing root.
    if (!(lyapunov.spectral_abscissa() < 0)) break;
    if (lyapunov.solve(C, &X) != LyapunovSolver::Status::success) break;
    double step_norm2 = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index i = 0; i < n; ++i) {
        const double x = X(i, j) * (dinv(i) * dinv(j));
        PC(i, j) = result.P(i, j) + x;
        step_norm2 += x * x;
      }
    }
    symmetrize(PC);
    const double nres = residual.evaluate(A, B, Qs, Rs, Nr, PC, &ResC, &KC);
    if (!(nres < result.nres)) break;  // rejected
    // ‖B(K_new − K)‖_F bounds the distance from the factored closed loop to the new one.
    stale = b_norm * (KC - result.K).norm() > kEigenvalueBackwardError * ac_norm;
    closed_loop_current = !stale;
    result.P.swap(PC);
    result.K.swap(KC);
    Res.swap(ResC);
    result.nres = nres;
    ++result.refinement_steps;
    // Newton converges quadratically: after a step at the rounding level of P the next one can
    // only move P by rounding errors.
    if (std::sqrt(step_norm2) <= 4 * kEps * result.P.norm()) break;
  }
  if (stale) factor_closed_loop(A, B);
}

// The Hamiltonian's stable eigenvalues are those of A − BK only if P = U₂₁U₁₁⁻¹ represents the
// stable subspace. When it does not — (A, B) not stabilizable: U₁₁ is singular in exact
// arithmetic, and a rounded U₁₁ yields a P whose closed loop keeps the uncontrollable unstable
// mode — their sum misses trace(A − BK) by the size of that mode. The O(nm) trace test decides
// whether to pay for the Schur form of A − BK, whose eigenvalues are then reported.
void CareSolver::Impl::check_closed_loop(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                         const Eigen::Ref<const Eigen::MatrixXd>& B) {
  double reported = 0, magnitude = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double re = result.closed_loop_eigenvalues(i).real();
    const double im = result.closed_loop_eigenvalues(i).imag();
    reported += re;
    magnitude += std::sqrt(re * re + im * im);  // no hypot: only a scale for the tolerance
  }
  double trace = A.trace(), scale = magnitude + std::abs(trace);
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const double bk = B(i, j) * result.K(j, i);
      trace -= bk;
      scale += std::abs(bk);
    }
  }
  if (!(std::abs(reported - trace) <= kTraceTolerance * scale)) factor_closed_loop(A, B);  // NaN too
}

// The Schur form of A − BK (balanced coordinates) for the reported closed-loop eigenvalues.
void CareSolver::Impl::factor_closed_loop(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                          const Eigen::Ref<const Eigen::MatrixXd>& B) {
  Ac = A;
  gemm(false, false, -1.0, B, result.K, 1.0, Ac);
  scale_similar(Ac);
  if (lyapunov.factor(Ac) == LyapunovSolver::Status::success) {
    copy_lyapunov_eigenvalues();
    closed_loop_current = true;
  }
}

// X ← D⁻¹XD (the closed loop in the balanced coordinates x = Dx̃).
void CareSolver::Impl::scale_similar(Eigen::MatrixXd& M) const {
  if (!scaled) return;
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) M(i, j) *= d(j) * dinv(i);
  }
}

void CareSolver::Impl::copy_lyapunov_eigenvalues() {
  for (Eigen::Index i = 0; i < n; ++i) {
    result.closed_loop_eigenvalues(i) = {lyapunov.eigenvalues_real()(i), lyapunov.eigenvalues_imag()(i)};
  }
}

// Runs after a refusal that a missing stabilizability can explain, and names it: the PBH test
// rank [A − λI, B] < n for an eigenvalue λ of A with Re λ ≥ 0. Allocates (refusal path only).
void CareSolver::Impl::diagnose(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                const Eigen::Ref<const Eigen::MatrixXd>& B) {
  if (result.status != CareStatus::singular_u11 && result.status != CareStatus::not_stabilizing &&
      result.status != CareStatus::imaginary_axis_eigenvalues) {
    return;
  }
  const double scale = std::max(A.norm() + B.norm(), std::numeric_limits<double>::min());
  Eigen::EigenSolver<Eigen::MatrixXd> eig(A, false);
  if (eig.info() != Eigen::Success) return;
  Eigen::MatrixXcd M(n, n + m);
  for (Eigen::Index k = 0; k < n; ++k) {
    const std::complex<double> lambda = eig.eigenvalues()(k);
    if (lambda.real() < -1e-8 * scale) continue;
    M.leftCols(n) = A.cast<std::complex<double>>();
    M.leftCols(n).diagonal().array() -= lambda;
    M.rightCols(m) = B.cast<std::complex<double>>();
    Eigen::JacobiSVD<Eigen::MatrixXcd> svd(M);
    const double sigma = svd.singularValues()(n - 1);
    if (sigma <= 1e-10 * scale) {
      const std::string previous = result.message;
      refuse(CareStatus::not_stabilizable,
             "(A, B) is not stabilizable: the mode %.6g%+.6gi of A is uncontrollable "
             "(PBH: sigma_min[A - lambda I, B] = %.3g relative to %.3g)",
             lambda.real(), lambda.imag(), sigma / scale, 1e-10);
      result.message += " [" + previous + "]";
      return;
    }
  }
}

CareSolver::CareSolver(Eigen::Index n, Eigen::Index m, const CareOptions& options) {
  if (n < 1 || m < 1) {
    throw InvalidArgument("CareSolver: n and m must be positive, got n = " + std::to_string(n) +
                          ", m = " + std::to_string(m));
  }
  impl_ = std::make_unique<Impl>(n, m, options);
}

CareSolver::~CareSolver() = default;
CareSolver::CareSolver(CareSolver&&) noexcept = default;
CareSolver& CareSolver::operator=(CareSolver&&) noexcept = default;

CareSolver& CareSolver::compute(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                                const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                const Eigen::Ref<const Eigen::MatrixXd>& R) {
  impl_->compute(A, B, Q, R, nullptr);
  return *this;
}

CareSolver& CareSolver::compute(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                                const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                                const Eigen::Ref<const Eigen::MatrixXd>& N) {
  impl_->compute(A, B, Q, R, &N);
  return *this;
}

CareStatus CareSolver::info() const { return impl_->result.status; }
const CareResult& CareSolver::result() const { return impl_->result; }
const CareOptions& CareSolver::options() const { return impl_->options; }
void CareSolver::set_options(const CareOptions& options) { impl_->options = options; }
Eigen::Index CareSolver::n() const { return impl_->n; }
Eigen::Index CareSolver::m() const { return impl_->m; }

CareResult solve_care(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                      const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                      const CareOptions& options) {
  if (A.rows() < 1 || B.cols() < 1) {
    throw InvalidArgument("solve_care: A is " + size_string(A) + " and B is " + size_string(B) +
                          "; both must be nonempty");
  }
  CareSolver solver(A.rows(), B.cols(), options);
  if (solver.compute(A, B, Q, R).info() != CareStatus::success) {
    throw NoSolution("solve_care fails: " + solver.result().message);
  }
  return solver.result();
}

CareResult solve_care(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                      const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                      const Eigen::Ref<const Eigen::MatrixXd>& N, const CareOptions& options) {
  if (A.rows() < 1 || B.cols() < 1) {
    throw InvalidArgument("solve_care: A is " + size_string(A) + " and B is " + size_string(B) +
                          "; both must be nonempty");
  }
  CareSolver solver(A.rows(), B.cols(), options);
  if (solver.compute(A, B, Q, R, N).info() != CareStatus::success) {
    throw NoSolution("solve_care fails: " + solver.result().message);
  }
  return solver.result();
}

}  // namespace bipedlqr
