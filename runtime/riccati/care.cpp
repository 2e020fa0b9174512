#include "runtime/riccati/care.h"

#include <cstdarg>
#include <cstdio>
#include <string>

#include "runtime/common/enum_names.h"
#include "runtime/common/error.h"
#include "runtime/riccati/care_solver_impl.h"
#include "runtime/riccati/input_checks.h"

namespace bipedlqr {

using care_internal::kEps;
using care_internal::kExactRcondMax;
using care_internal::norm1;
using riccati_internal::ConstMatrixRef;
using riccati_internal::gemm;
using riccati_internal::query_size;
using riccati_internal::size_string;
using riccati_internal::syrk_full;
using riccati_internal::to_int;

namespace {

double max_abs(const ConstMatrixRef& X) {
  double best = 0;
  for (Eigen::Index j = 0; j < X.cols(); ++j) {
    for (Eigen::Index i = 0; i < X.rows(); ++i) best = std::max(best, std::abs(X(i, j)));
  }
  return best;
}

// The caller errors, named for this solver.
void check_input(const char* name, const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::Index rows, Eigen::Index cols) {
  riccati_internal::check_input("CareSolver::compute", name, X, rows, cols);
}
void check_symmetric(const char* name, const Eigen::Ref<const Eigen::MatrixXd>& X) {
  riccati_internal::check_symmetric("CareSolver::compute", name, X);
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
    {CareStatus::badly_scaled, "badly_scaled"},
    {CareStatus::not_stabilizing, "not_stabilizing"}};
constexpr EnumName<CareMethod> kCareMethodNames[] = {
    {CareMethod::automatic, "auto"}, {CareMethod::hamiltonian, "hamiltonian"}, {CareMethod::pencil, "pencil"}};
}  // namespace

const char* to_string(CareStatus status) { return enum_to_string(kCareStatusNames, status); }
const char* to_string(CareMethod method) { return enum_to_string(kCareMethodNames, method); }
CareMethod parse_care_method(std::string_view name, std::string_view what) {
  return parse_enum(kCareMethodNames, name, what);
}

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
  result.nres_floor = nan;
  result.accurate = false;
  return false;
}

bool CareSolver::Impl::attempt(CareMethod method, const Eigen::Ref<const Eigen::MatrixXd>& A,
                               const Eigen::Ref<const Eigen::MatrixXd>& B, const Eigen::Ref<const Eigen::MatrixXd>* N) {
  result.method = method;
  result.status = CareStatus::success;  // a second attempt starts afresh
  result.message.clear();
  result.refinement_steps = 0;
  const bool solved = method == CareMethod::pencil ? solve_pencil(A, B, N) : solve_hamiltonian();
  if (!solved) return false;
  const Eigen::Ref<const Eigen::MatrixXd>& Nr = has_n ? *N : Eigen::Ref<const Eigen::MatrixXd>(Nzero);
  // Res is the right-hand side of the first refinement step.
  result.nres = result.nres_direct =
      residual.evaluate(A, B, Qs, Rs, Nr, result.P, options.refine ? &Res : nullptr, &result.K);
  nres_denominator = residual.denominator();
  closed_loop_current = false;
  if (options.refine) refine(A, B, Nr);
  if (!closed_loop_current) check_closed_loop(A, B);

  double abscissa = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < n; ++i) {
    abscissa = std::max(abscissa, result.closed_loop_eigenvalues(i).real());
  }
  if (!(abscissa < 0)) {
    return refuse(CareStatus::not_stabilizing, "the computed solution does not stabilize: max Re eig(A - BK) = %.3g",
                  abscissa);
  }
  return true;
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
  result.nres = result.nres_direct = result.nres_floor = std::numeric_limits<double>::quiet_NaN();
  result.accurate = false;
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
  const double rcond_r = reciprocal_condition_r(rnorm);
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

  if (!measure_scales(A, B)) return;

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
  bool ok = attempt(method, A, B, N);
  // Automatic: a refusal of the Hamiltonian that is not the data's (R and Q were checked above) is
  // tried again on the pencil, which works on the unreduced data and balances it as a whole: on
  // data scaled over many orders of magnitude it can find the stabilizing solution where the
  // Hamiltonian's rounding does not. When both refuse, the Hamiltonian's reason is reported.
  if (!ok && options.method == CareMethod::automatic && method == CareMethod::hamiltonian &&
      result.status != CareStatus::badly_scaled) {
    const CareStatus first_status = result.status;
    const std::string first_message = result.message;  // a refusal may allocate
    ok = attempt(CareMethod::pencil, A, B, N);
    if (!ok) {
      result.status = first_status;
      result.message = first_message;
      result.method = CareMethod::hamiltonian;
    }
  }
  if (!ok) {
    diagnose(A, B);
    blame_scaling();
    return;
  }
  assess_accuracy(A, B);
  // Inaccurate on data this badly scaled: the digits lost are the scales' doing (CAREX 4.4, the
  // badly scaled CAREX case, lies within the limit and is returned as inaccurate).
  if (!result.accurate && scales_apart) {
    std::snprintf(buffer, sizeof buffer, "the solution's nres %.3g exceeds the tolerance %.3g", result.nres,
                  options.nres_tolerance);
    result.message.assign(buffer);
    blame_scaling();
  }
}

// The magnitudes the Hamiltonian is made of: A, Q̄ and G = B̂B̂ᵀ, whose trace ‖B̂‖_F² (within a factor
// n of ‖G‖₁) costs O(nm). G is formed in double by the Hamiltonian method, so a trace beyond the
// range of double is refused here, before any inf reaches LAPACK. After the cost scaling ρ the
// off-diagonal blocks have the size √(‖Q̄‖‖G‖), which sets the fastest closed-loop modes; rounding
// at that size swamps the modes of A when the two are more than 1e12 apart (of the 16 digits, 4
// are left for a backward error of 100ε), so a refusal of the method is then blamed on the scales.
bool CareSolver::Impl::measure_scales(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                      const Eigen::Ref<const Eigen::MatrixXd>& B) {
  a_norm = norm1(A);
  q_norm = norm1(Qbar);
  double big = 0;
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index i = 0; i < n; ++i) big = std::max(big, std::abs(Bh(i, j)));
  }
  double sum = 0;  // Σ (B̂ᵢⱼ/big)², so that the squares cannot overflow before the final product
  if (big > 0 && std::isfinite(big)) {
    for (Eigen::Index j = 0; j < m; ++j) {
      for (Eigen::Index i = 0; i < n; ++i) sum += (Bh(i, j) / big) * (Bh(i, j) / big);
    }
  }
  g_trace = big * big * sum;
  if (!std::isfinite(q_norm)) {
    return refuse(CareStatus::badly_scaled, "the data are beyond the range of double: ||Q - N R^-1 N^T||_1 overflows");
  }
  if (!std::isfinite(g_trace)) {
    double r_min = L(0, 0) * L(0, 0);  // R's smallest pivot squared, a bound on its smallest eigenvalue
    for (Eigen::Index j = 1; j < m; ++j) r_min = std::min(r_min, L(j, j) * L(j, j));
    return refuse(CareStatus::badly_scaled,
                  "the data are beyond the range of double: B R^-1 B^T overflows (max |B| = %.3g, the smallest "
                  "pivot of R's Cholesky factorization = %.3g)",
                  max_abs(B), r_min);
  }
  if (big > 0 && g_trace < std::numeric_limits<double>::min()) {
    // G would be formed as zeros or denormals: the Hamiltonian would lose B.
    return refuse(CareStatus::badly_scaled,
                  "the data are beyond the range of double: B R^-1 B^T underflows (max |B| = %.3g, trace %.3g)",
                  max_abs(B), g_trace);
  }
  scales_apart = false;
  if (a_norm > 0 && q_norm > 0 && g_trace > 0) {
    const double spread = 0.5 * (std::log10(q_norm) + std::log10(g_trace)) - std::log10(a_norm);
    scales_apart = std::abs(spread) > 12;
  }
  return true;
}

// After a refusal of the method: when the scales lie too far apart, they are the cause, and the
// method's refusal is its symptom (kept in brackets).
void CareSolver::Impl::blame_scaling() {
  if (!scales_apart) return;
  const std::string symptom = result.message;
  refuse(CareStatus::badly_scaled,
         "the data are too badly scaled for double precision: sqrt(||Q||_1 trace(B R^-1 B^T)) = %.3g against "
         "||A||_1 = %.3g (||Q||_1 = %.3g, trace(B R^-1 B^T) = %.3g; at most 1e12 apart)",
         std::sqrt(q_norm) * std::sqrt(g_trace), a_norm, q_norm, g_trace);
  result.message += " [" + symptom + "]";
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
