// Discrete-time algebraic Riccati equation (DARE) by the Schur method on the extended symplectic
// pencil, with Newton (Hewer) refinement.
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

namespace bipedlqr {

/// The outcome of DareSolver::compute(). Every value but success is a refusal: there is no
/// (numerically) stabilizing solution, and DareResult::message says why. As for the CARE, how
/// accurate a returned solution is, is not a status but DareResult::accurate.
enum class DareStatus {
  success,
  /// R is not positive definite, or is singular to working precision (rcond₁(R) < ε).
  r_not_positive_definite,
  /// Q (or Q − N R⁻¹ Nᵀ when N ≠ 0) has an eigenvalue below −psd_tolerance·‖·‖₁.
  q_not_positive_semidefinite,
  /// (A, B) has an uncontrollable mode with |λ| ≥ 1 (discrete PBH test): no feedback stabilizes it.
  not_stabilizable,
  /// The pencil has an eigenvalue μ with ||μ| − 1| ≤ unit_circle_tolerance, or its spectrum
  /// cannot be split into n eigenvalues inside and n outside the unit circle.
  unit_circle_eigenvalues,
  /// Z₁₁ of the stable deflating subspace basis [Z₁₁; Z₂₁] is singular to working precision
  /// (rcond₁(Z₁₁) < u11_rcond_tolerance): P = Z₂₁Z₁₁⁻¹ does not exist numerically.
  singular_u11,
  /// The QZ iteration did not converge, or the generalized Schur form could not be reordered.
  schur_failed,
  /// Finite data whose scales lie too far apart for double precision: ‖A‖₁ more than 1e12 above
  /// max(1, √(‖Q̄‖₁ tr BR⁻¹Bᵀ)), Q̄ = Q − NR⁻¹Nᵀ, and the method refused (the message gives the norms
  /// and, in brackets, the method's refusal) or its solution is inaccurate (nres above
  /// DareOptions::nres_tolerance). The scalar a = 1e16, b = q = r = 1 is refused so.
  badly_scaled,
  /// A solution was computed but A − BK is not Schur stable: max |λ| ≥ 1 − unit_circle_tolerance.
  not_stabilizing,
};

/// The lower-case names the CLI and JSON use: "success", "not_stabilizable", …
const char* to_string(DareStatus status);

/// Options of DareSolver. Tolerances are relative and dimensionless.
struct DareOptions {
  /// Exact scalings by powers of 2 before the pencil is formed (undone on P): the state x = Dx̃,
  /// D chosen by balancing the magnitudes of the extended pencil |L| + |M| with the diagonal
  /// excluded (dgebal's algorithm, 1-norms), made symplectic, diag(D, D⁻¹), as
  /// CareOptions::balance does for the CARE's pencil; the cost (Q, N, R)/ρ, ρ = √(‖Q̃‖₁/‖G̃‖₁),
  /// G̃ = B̃R⁻¹B̃ᵀ, as CareOptions::scale; and the inputs u = Sũ, so that each column of
  /// [B̃; −Ñ; R̃] is as large in B̃ as in R̃ (else the QR compression rounds a small B away against
  /// a large R: CAREX 2.6 with ε = 1e8, sampled, has direct nres 0.14 without, 4e-9 with).
  bool balance = true;
  /// Newton refinement of the direct solution (Hewer, "An iterative technique for the computation
  /// of the steady state gains for the discrete optimal regulator", IEEE TAC 16(4), 1971):
  /// P ← P + X with (A − BK)ᵀX(A − BK) − X = −Res(P), Res evaluated in long double; a step is
  /// accepted only if it lowers nres.
  bool refine = true;
  /// At most this many refinement steps (accepted or not).
  int max_refinement_steps = 4;
  /// Refinement stops once nres ≤ this, when a step is rejected, or after a step at the rounding
  /// level of P (‖X‖_F ≤ 4ε‖P‖_F).
  double refinement_target = 1e-14;
  /// Refuse if a generalized eigenvalue μ of the pencil has ||μ| − 1| ≤ this. A defective
  /// eigenvalue on the circle (a controllable mode on it that the cost does not see) is split by
  /// rounding by about √ε and is not caught: the solution returned is then the limit of
  /// stabilizing ones, its closed loop within that splitting of the circle.
  double unit_circle_tolerance = 100 * 2.220446049250313e-16;
  /// Refuse if rcond₁(Z₁₁) < this.
  double u11_rcond_tolerance = 2.220446049250313e-16;
  /// Q (Q − N R⁻¹ Nᵀ) counts as positive semidefinite if λ_min ≥ −psd_tolerance · ‖·‖₁ (tested
  /// by a Cholesky factorization of the shifted matrix).
  double psd_tolerance = 1e-10;
  /// A returned solution with nres above this is flagged DareResult::accurate = false (it is still
  /// returned, with status success).
  double nres_tolerance = 1e-8;
};

/// The solution of the DARE and its diagnostics.
struct DareResult {
  /// Stabilizing solution, n×n, symmetric.
  Eigen::MatrixXd P;
  /// Optimal gain K = (R + BᵀPB)⁻¹(BᵀPA + Nᵀ), m×n; u = −Kx.
  Eigen::MatrixXd K;
  /// Eigenvalues of the returned A − BK (n), from its complex Schur form.
  Eigen::VectorXcd closed_loop_eigenvalues;
  /// Relative residual of P, computed in long double in the closed-loop form, whose terms are of
  /// the size of P (that of AᵀPA − P − (AᵀPB + N)K + Q cancels its first and third terms: for
  /// A = 1e15, B = Q = R = 1 they are 1e60 against P = 1e30, and a P 6% off had nres 5e-20):
  ///     nres = ‖Res‖_F / (‖Q‖_F + ‖AcᵀPAc‖_F + ‖P‖_F + ‖KᵀRK‖_F + 2‖NK‖_F),
  ///     Res  = AcᵀPAc − P + Q − NK − KᵀNᵀ + KᵀRK  (= AᵀPA − P − (AᵀPB + N)K + Q),
  /// K = (R + BᵀPB)⁻¹(BᵀPA + Nᵀ) and Ac = A − BK formed as (I + BR⁻¹BᵀP)⁻¹(A − BR⁻¹Nᵀ), which
  /// does not cancel. Near the solution ‖P − P*‖ ≈ ‖Stein⁻¹(Res)‖, so nres bounds the relative
  /// error of P times the Stein equation's condition.
  double nres = 0;
  /// nres of the direct (unrefined) solution.
  double nres_direct = 0;
  /// status == success and nres ≤ DareOptions::nres_tolerance.
  bool accurate = false;
  /// Reciprocal condition number (1-norm) of Z₁₁, in scaled coordinates (LAPACK dgecon's
  /// estimate).
  double rcond_u11 = 0;
  /// Reciprocal condition number (1-norm) of R (dpocon's estimate).
  double rcond_r = 0;
  /// Accepted Newton steps.
  int refinement_steps = 0;
  DareStatus status = DareStatus::success;
  /// Empty on success; otherwise the cause, with numbers (solve_dare prefixes its name when it
  /// throws it).
  std::string message;
};

/// Solves the discrete-time algebraic Riccati equation
///
///     AᵀPA − P − (AᵀPB + N)(R + BᵀPB)⁻¹(BᵀPA + Nᵀ) + Q = 0
///
/// for the stabilizing solution P = Pᵀ (spectral radius of A − BK below 1,
/// K = (R + BᵀPB)⁻¹(BᵀPA + Nᵀ), u = −Kx). Sizes: A n×n, B n×m, Q = Qᵀ n×n, R = Rᵀ m×m positive
/// definite, N n×m; Q − N R⁻¹ Nᵀ positive semidefinite. The stabilizing solution exists iff
/// (A, B) is stabilizable and the pencil below has no eigenvalue on the unit circle. A may be
/// singular (the pencil then has eigenvalues at 0 and ∞).
///
/// Method (SLICOT SB02OD, discrete case; Van Dooren, "A generalized eigenvalue approach for
/// solving Riccati equations", SIAM J. Sci. Stat. Comput. 2(2), 1981), in the balanced
/// coordinates of DareOptions::balance:
///  * the extended symplectic pencil L − μM,
///        L = [A 0 B; −Q I −N; Nᵀ 0 R],   M = [I 0 0; 0 Aᵀ 0; 0 −Bᵀ 0],
///    is compressed to 2n×2n by the QR factorization of its last block column [B; −N; R]
///    (dgeqrf, dormqr); R⁻¹ is never formed;
///  * the ordered generalized Schur form (dgges, then dtgsen) puts first the n eigenvalues of
///    smallest modulus |α/β| (ranked, complex pairs together, infinite ones last: the inside half
///    of a spectrum symmetric about the unit circle even when rounding moves one near the circle
///    across it);
///  * P = Z₂₁Z₁₁⁻¹ by an LU solve (dgetrf, dgetrs), symmetrized;
///  * Newton refinement (on by default, DareOptions::refine), the Stein equation solved by
///    Bartels–Stewart on the complex Schur form of A − BK, O(n³).
///
/// Errors, in two tiers as for the CARE: wrong sizes, non-finite entries and non-symmetric Q or R
/// (relative asymmetry > 1e-10) throw InvalidArgument from compute(); every property of the data
/// that leaves no stabilizing solution is reported by info() (and result().message), never
/// thrown; P, K and the eigenvalues are then NaN. solve_dare() turns those into NoSolution. A
/// refusal that a missing stabilizability explains (singular Z₁₁, eigenvalues on the circle, a
/// non-stabilizing result) is diagnosed by the PBH test, rank [A − λI, B] < n for an eigenvalue
/// |λ| ≥ 1 of A (with A − λI and B each scaled to norm 1), and reported as not_stabilizable,
/// naming the mode; one that the scales of the data explain is reported as badly_scaled.
///
/// Workspace (pencil, QZ, LU, the long-double residual) is sized in the constructor; compute()
/// is not promised to be allocation-free (the complex Schur forms of A − BK are Eigen's), and a
/// refusal allocates to build its message and to diagnose stabilizability.
/// Cost: the QZ of the 2n×2n pencil (about 66(2n)³ flops), plus per refinement step a complex
/// Schur form of A − BK and O(n³) long-double work.
class DareSolver {
 public:
  /// Sizes the workspace for n states and m inputs. Throws InvalidArgument if n < 1 or m < 1.
  DareSolver(Eigen::Index n, Eigen::Index m, const DareOptions& options = DareOptions());
  ~DareSolver();
  DareSolver(DareSolver&&) noexcept;
  DareSolver& operator=(DareSolver&&) noexcept;
  DareSolver(const DareSolver&) = delete;
  DareSolver& operator=(const DareSolver&) = delete;

  /// Solves the DARE with N = 0.
  DareSolver& compute(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                      const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R);
  /// Solves the DARE with cross term N (n×m).
  DareSolver& compute(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                      const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                      const Eigen::Ref<const Eigen::MatrixXd>& N);

  /// Status of the last compute().
  DareStatus info() const;
  /// Result of the last compute(); P and K are meaningful only if info() == success.
  const DareResult& result() const;

  const DareOptions& options() const;
  void set_options(const DareOptions& options);
  Eigen::Index n() const;
  Eigen::Index m() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Convenience: solves the DARE with N = 0 and returns the result. Allocates. Throws NoSolution
/// ("solve_dare fails: " and the cause) on any refusal, InvalidArgument on caller errors.
DareResult solve_dare(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                      const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                      const DareOptions& options = DareOptions());

/// Convenience with cross term N (n×m); see solve_dare above.
DareResult solve_dare(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                      const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                      const Eigen::Ref<const Eigen::MatrixXd>& N, const DareOptions& options = DareOptions());

/// nres of P for the DARE with cross term N (n×m; a 0×0 N means N = 0), in long double (the
/// definition at DareResult::nres). Allocates; for tests. Returns +inf if R + BᵀPB is singular.
/// Throws InvalidArgument on mismatched sizes.
double dare_relative_residual(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                              const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                              const Eigen::Ref<const Eigen::MatrixXd>& N, const Eigen::Ref<const Eigen::MatrixXd>& P);

}  // namespace bipedlqr
