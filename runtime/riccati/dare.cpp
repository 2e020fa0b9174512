#include "runtime/riccati/dare.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <string>

#include "runtime/common/enum_names.h"
#include "runtime/common/error.h"
#include "runtime/riccati/dare_solver_impl.h"
#include "runtime/riccati/input_checks.h"

namespace bipedlqr {

using dare_internal::kEps;
using riccati_internal::query_size;
using riccati_internal::size_string;
using riccati_internal::to_int;

namespace {

double norm1(const Eigen::Ref<const Eigen::MatrixXd>& X) {
  return X.size() == 0 ? 0.0 : X.cwiseAbs().colwise().sum().maxCoeff();
}

// The caller errors, named for this solver.
void check_input(const char* name, const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::Index rows, Eigen::Index cols) {
  riccati_internal::check_input("DareSolver::compute", name, X, rows, cols);
}
void check_symmetric(const char* name, const Eigen::Ref<const Eigen::MatrixXd>& X) {
  riccati_internal::check_symmetric("DareSolver::compute", name, X);
}

constexpr EnumName<DareStatus> kDareStatusNames[] = {
    {DareStatus::success, "success"},
    {DareStatus::r_not_positive_definite, "r_not_positive_definite"},
    {DareStatus::q_not_positive_semidefinite, "q_not_positive_semidefinite"},
    {DareStatus::not_stabilizable, "not_stabilizable"},
    {DareStatus::unit_circle_eigenvalues, "unit_circle_eigenvalues"},
    {DareStatus::singular_u11, "singular_u11"},
    {DareStatus::schur_failed, "schur_failed"},
    {DareStatus::badly_scaled, "badly_scaled"},
    {DareStatus::not_stabilizing, "not_stabilizing"}};

}  // namespace

const char* to_string(DareStatus status) { return enum_to_string(kDareStatusNames, status); }

DareSolver::Impl::Impl(Eigen::Index n_, Eigen::Index m_, const DareOptions& options_)
    : n(n_), m(m_), options(options_), residual(n_, m_), stein(n_) {
  const Eigen::Index n2 = 2 * n, np = 2 * n + m;
  result.P.resize(n, n);
  result.K.resize(m, n);
  result.closed_loop_eigenvalues.resize(n);
  result.message.reserve(sizeof buffer);
  Qs.resize(n, n);
  Rs.resize(m, m);
  L.resize(m, m);
  Nh.resize(n, m);
  Qbar.resize(n, n);
  Cpsd.resize(n, n);
  evals.resize(n);
  d.resize(n);
  dinv.resize(n);
  At.resize(n, n);
  Bt.resize(n, m);
  Qt.resize(n, n);
  Nt.resize(n, m);
  Rt.resize(m, m);
  Bh.resize(n, m);
  G.resize(n, n);
  s_in.resize(m);
  Mbal.resize(np, np);
  bal_scale.resize(np);
  row_sum.resize(np);
  col_sum.resize(np);
  X2.resize(np, 2 * n2);
  Wq.resize(np, m);
  Hc.resize(n2, n2);
  Jc.resize(n2, n2);
  Z.resize(n2, n2);
  tau.resize(m);
  alphar.resize(n2);
  alphai.resize(n2);
  beta.resize(n2);
  modulus.resize(n2);
  order.resize(n2);
  iwork.resize(std::max(n, m));
  iwork2.resize(n2 + 6);
  bwork.resize(n2);
  select.resize(n2);
  LU.resize(n, n);
  Xt.resize(n, n);
  ipiv.resize(n);
  Res.resize(n, n);
  ResC.resize(n, n);
  PC.resize(n, n);
  KC.resize(m, n);
  Ac.resize(n, n);
  C.resize(n, n);
  X.resize(n, n);
  Acl.resize(n, n);
  AclC.resize(n, n);

  // Workspace queries; one array serves every LAPACK call.
  int lwork = std::max<int>({1, to_int(4 * n), to_int(3 * m), to_int(4 * n2 + 16)});
  double q = 0;
  int sdim = 0;
  LAPACKE_dgges_work(LAPACK_COL_MAJOR, 'N', 'V', 'N', nullptr, to_int(n2), Hc.data(), to_int(n2), Jc.data(), to_int(n2),
                     &sdim, alphar.data(), alphai.data(), beta.data(), nullptr, 1, Z.data(), to_int(n2), &q, -1,
                     bwork.data());
  lwork = std::max(lwork, query_size(q));
  LAPACKE_dgeqrf_work(LAPACK_COL_MAJOR, to_int(np), to_int(m), Wq.data(), to_int(np), tau.data(), &q, -1);
  lwork = std::max(lwork, query_size(q));
  LAPACKE_dormqr_work(LAPACK_COL_MAJOR, 'L', 'T', to_int(np), to_int(2 * n2), to_int(m), Wq.data(), to_int(np),
                      tau.data(), X2.data(), to_int(np), &q, -1);
  lwork = std::max(lwork, query_size(q));
  LAPACKE_dsyev_work(LAPACK_COL_MAJOR, 'N', 'L', to_int(n), Cpsd.data(), to_int(n), evals.data(), &q, -1);
  lwork = std::max(lwork, query_size(q));
  work.resize(lwork);
}

bool DareSolver::Impl::refuse(DareStatus status, const char* format, ...) {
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
  result.accurate = false;
  return false;
}

void DareSolver::Impl::compute(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                               const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                               const Eigen::Ref<const Eigen::MatrixXd>* N) {
  check_input("A", A, n, n);
  check_input("B", B, n, m);
  check_input("Q", Q, n, n);
  check_input("R", R, m, m);
  if (N != nullptr) check_input("N", *N, n, m);
  check_symmetric("Q", Q);
  check_symmetric("R", R);

  result.status = DareStatus::success;
  result.message.clear();
  result.refinement_steps = 0;
  result.nres = result.nres_direct = std::numeric_limits<double>::quiet_NaN();
  result.accurate = false;
  result.rcond_u11 = result.rcond_r = 0;
  closed_loop_current = false;

  Qs = 0.5 * (Q + Q.transpose());
  Rs = 0.5 * (R + R.transpose());

  // R = LLᵀ: the pencil never solves with R, but the optimal control problem needs R ≻ 0 (and the
  // PSD test of Q − NR⁻¹Nᵀ needs its factor).
  L = Rs;
  const int info = riccati_internal::cholesky_lower(L);
  if (info > 0) {
    refuse(DareStatus::r_not_positive_definite,
           "R is not positive definite (its Cholesky factorization fails at pivot %d)", info);
    return;
  }
  double rcond_r = 0;
  LAPACKE_dpocon_work(LAPACK_COL_MAJOR, 'L', to_int(m), L.data(), to_int(m), norm1(Rs), &rcond_r, work.data(),
                      iwork.data());
  result.rcond_r = rcond_r;
  if (!(rcond_r >= kEps)) {
    refuse(DareStatus::r_not_positive_definite, "R is singular to working precision (rcond = %.3g)", rcond_r);
    return;
  }

  // Q̄ = Q − N̂N̂ᵀ, N̂ = NL⁻ᵀ (= Q when N = 0).
  Qbar = Qs;
  if (N != nullptr) {
    Nh = *N;
    riccati_internal::right_solve_lower_transposed(L, Nh);
    riccati_internal::syrk_full(-1.0, Nh, 1.0, Qbar);
  }
  // Q̄ ⪰ −δI with δ = psd_tolerance·‖Q̄‖₁ iff Q̄ + δI has a Cholesky factor; only a refusal pays for
  // the eigenvalue.
  const double qnorm = norm1(Qbar);
  Cpsd = Qbar;
  Cpsd.diagonal().array() += options.psd_tolerance * qnorm;
  if (qnorm > 0 && riccati_internal::cholesky_lower(Cpsd) != 0) {
    Cpsd = Qbar;
    LAPACKE_dsyev_work(LAPACK_COL_MAJOR, 'N', 'L', to_int(n), Cpsd.data(), to_int(n), evals.data(), work.data(),
                       to_int(work.size()));
    refuse(DareStatus::q_not_positive_semidefinite,
           N != nullptr ? "Q - N R^-1 N^T is not positive semidefinite (eigenvalue %.6g, 1-norm %.6g)"
                        : "Q is not positive semidefinite (eigenvalue %.6g, 1-norm %.6g)",
           evals(0), qnorm);
    return;
  }

  if (!solve_pencil(A, B, N)) {
    diagnose(A, B);
    blame_scaling(A, B);
    return;
  }

  // Res is the right-hand side of the first refinement step.
  result.nres = result.nres_direct =
      residual.evaluate(A, B, Qs, Rs, N, result.P, options.refine ? &Res : nullptr, &result.K, &Acl);
  if (options.refine) refine(A, B, Qs, N);

  // The reported eigenvalues and the stability test are those of the returned A − BK itself.
  // A refusal that a missing stabilizability or the scales of the data explain is named so.
  const auto explain = [&] {
    diagnose(A, B);
    blame_scaling(A, B);
  };
  if (!closed_loop_current) {
    if (!result.K.allFinite() || !Acl.allFinite()) {
      refuse(DareStatus::not_stabilizing, "R + B^T P B is singular at the computed P: no gain");
      explain();
      return;
    }
    closed_loop();
    if (!stein.factor(Ac)) {
      refuse(DareStatus::schur_failed, "the Schur form of the closed loop A - BK did not converge");
      explain();
      return;
    }
  }
  result.closed_loop_eigenvalues = stein.eigenvalues();
  // On the circle to within its tolerance is not stable: a mode on it that no feedback reaches
  // (A a rotation, B = 0) gives a defective pencil eigenvalue that rounding splits by √ε, and P
  // grows without bound (6e7 direct, 2e15 refined) around a closed loop of modulus 1.
  const double radius = stein.spectral_radius();
  if (!(radius < 1 - options.unit_circle_tolerance)) {
    refuse(DareStatus::not_stabilizing,
           "the computed solution does not stabilize: the spectral radius of A - BK is %.17g (at least 1 - %.3g)",
           radius, options.unit_circle_tolerance);
    explain();
    return;
  }
  result.accurate = result.nres <= options.nres_tolerance;
  if (!result.accurate) {
    std::snprintf(buffer, sizeof buffer, "the solution's nres %.3g exceeds the tolerance %.3g", result.nres,
                  options.nres_tolerance);
    result.message.assign(buffer);
    blame_scaling(A, B);
    if (result.status == DareStatus::success) result.message.clear();
  }
}

DareSolver::DareSolver(Eigen::Index n, Eigen::Index m, const DareOptions& options) {
  if (n < 1 || m < 1) {
    throw InvalidArgument("DareSolver: n and m must be positive, got n = " + std::to_string(n) +
                          ", m = " + std::to_string(m));
  }
  impl_ = std::make_unique<Impl>(n, m, options);
}

DareSolver::~DareSolver() = default;
DareSolver::DareSolver(DareSolver&&) noexcept = default;
DareSolver& DareSolver::operator=(DareSolver&&) noexcept = default;

DareSolver& DareSolver::compute(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                                const Eigen::Ref<const Eigen::MatrixXd>& Q,
                                const Eigen::Ref<const Eigen::MatrixXd>& R) {
  impl_->compute(A, B, Q, R, nullptr);
  return *this;
}

DareSolver& DareSolver::compute(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                                const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                                const Eigen::Ref<const Eigen::MatrixXd>& N) {
  impl_->compute(A, B, Q, R, &N);
  return *this;
}

DareStatus DareSolver::info() const { return impl_->result.status; }
const DareResult& DareSolver::result() const { return impl_->result; }
const DareOptions& DareSolver::options() const { return impl_->options; }
void DareSolver::set_options(const DareOptions& options) { impl_->options = options; }
Eigen::Index DareSolver::n() const { return impl_->n; }
Eigen::Index DareSolver::m() const { return impl_->m; }

namespace {

DareResult solve(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                 const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                 const Eigen::Ref<const Eigen::MatrixXd>* N, const DareOptions& options) {
  if (A.rows() < 1 || B.cols() < 1) {
    throw InvalidArgument("solve_dare: A is " + size_string(A) + " and B is " + size_string(B) +
                          "; both must be nonempty");
  }
  DareSolver solver(A.rows(), B.cols(), options);
  if (N != nullptr) {
    solver.compute(A, B, Q, R, *N);
  } else {
    solver.compute(A, B, Q, R);
  }
  if (solver.info() != DareStatus::success) throw NoSolution("solve_dare fails: " + solver.result().message);
  return solver.result();
}

}  // namespace

DareResult solve_dare(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                      const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                      const DareOptions& options) {
  return solve(A, B, Q, R, nullptr, options);
}

DareResult solve_dare(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                      const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                      const Eigen::Ref<const Eigen::MatrixXd>& N, const DareOptions& options) {
  return solve(A, B, Q, R, &N, options);
}

double dare_relative_residual(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                              const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                              const Eigen::Ref<const Eigen::MatrixXd>& N, const Eigen::Ref<const Eigen::MatrixXd>& P) {
  const Eigen::Index n = A.rows(), m = B.cols();
  const bool has_n = N.size() != 0;
  if (n < 1 || m < 1 || A.cols() != n || B.rows() != n || Q.rows() != n || Q.cols() != n || R.rows() != m ||
      R.cols() != m || P.rows() != n || P.cols() != n || (has_n && (N.rows() != n || N.cols() != m))) {
    throw InvalidArgument("dare_relative_residual: mismatched sizes (A " + size_string(A) + ", B " + size_string(B) +
                          ", Q " + size_string(Q) + ", R " + size_string(R) + ", N " + size_string(N) + ", P " +
                          size_string(P) + ")");
  }
  dare_internal::DareResidual residual(n, m);
  return residual.evaluate(A, B, Q, R, has_n ? &N : nullptr, P, nullptr, nullptr, nullptr);
}

}  // namespace bipedlqr
