// Continuous-time algebraic Riccati equation (CARE) by Schur methods, with Newton–Kleinman
// refinement.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include <Eigen/Core>

namespace bipedlqr {

/// Which direct method computes the stable invariant (deflating) subspace.
enum class CareMethod {
  /// Hamiltonian unless R is ill-conditioned for the Cholesky solves that form G = BR⁻¹Bᵀ:
  /// the extended pencil is chosen when the reciprocal condition number of R in the 1-norm is
  /// below CareOptions::auto_pencil_rcond (1e-8). R = γI has condition 1 for every γ: a small γ
  /// unbalances the Hamiltonian, which balancing and scaling repair (measured on the biped and
  /// its stand-in down to γ = 1e-14: the balanced Hamiltonian is as accurate as the pencil).
  /// A refusal of the Hamiltonian (but for data beyond double's range) is retried on the pencil,
  /// whose solution is then returned (CareResult::method says which): on data scaled over many
  /// orders of magnitude the pencil can find the stabilizing solution where the Hamiltonian's
  /// rounding does not.
  automatic,
  /// Laub's method on the 2n×2n Hamiltonian (LAPACK dgees), like SLICOT SB02MD.
  hamiltonian,
  /// Generalized Schur (QZ) method on the (2n+m) extended pencil compressed to 2n×2n
  /// (LAPACK dgeqrf + dgges); never forms R⁻¹. Like SLICOT SB02OD and SciPy.
  pencil,
};

/// The outcome of CareSolver::compute(). Every value but success is a refusal: there is no
/// (numerically) stabilizing solution, and CareResult::message says why. How accurate a returned
/// solution is, is not a status but CareResult::accurate (nres against CareOptions::nres_tolerance)
/// with CareResult::nres_floor beside it: an inaccurate solution is still the stabilizing solution
/// the method found, and callers that test status == success keep receiving it.
enum class CareStatus {
  success,
  /// R is not positive definite, or is singular to working precision (rcond₁(R) < ε).
  r_not_positive_definite,
  /// Q (or Q − N R⁻¹ Nᵀ when N ≠ 0) has an eigenvalue below −psd_tolerance·‖·‖₁.
  q_not_positive_semidefinite,
  /// (A, B) has an uncontrollable mode with Re λ ≥ 0 (PBH test): no feedback stabilizes it.
  not_stabilizable,
  /// The Hamiltonian (pencil) has an eigenvalue within imaginary_axis_tolerance·‖H‖_F of the
  /// imaginary axis, or its spectrum cannot be split into two halves: no stabilizing solution is
  /// computable in double precision.
  imaginary_axis_eigenvalues,
  /// U₁₁ of the stable subspace basis [U₁₁; U₂₁] is singular to working precision
  /// (rcond₁(U₁₁) < u11_rcond_tolerance): P = U₂₁U₁₁⁻¹ does not exist numerically.
  singular_u11,
  /// The QR (QZ) iteration did not converge, or the Schur form could not be reordered.
  schur_failed,
  /// The data's magnitudes are beyond what double precision solves: BR⁻¹Bᵀ overflows, or a
  /// method refused (any of the refusals above but R's and Q's) where the scales of A, BR⁻¹Bᵀ
  /// and Q lie so far apart (√(‖Q‖₁‖BR⁻¹Bᵀ‖₁)/‖A‖₁ outside [1e-12, 1e12]) that rounding at the
  /// largest swamps the smallest (R = 1e-300 on a double integrator: closed-loop eigenvalues
  /// −1 and −1e150). The message gives the three norms and the method's own refusal.
  badly_scaled,
  /// A solution was computed but A − BK is not Hurwitz (max Re λ ≥ 0).
  not_stabilizing,
};

/// The lower-case names the CLI and JSON use: "success", "not_stabilizable", …; "auto",
/// "hamiltonian", "pencil".
const char* to_string(CareStatus status);
const char* to_string(CareMethod method);
/// "auto", "hamiltonian" or "pencil"; throws InvalidArgument naming `what` (e.g. the option).
CareMethod parse_care_method(std::string_view name, std::string_view what = "CARE method");

/// Options of CareSolver. Tolerances are relative and dimensionless.
struct CareOptions {
  CareMethod method = CareMethod::automatic;
  /// CareMethod::automatic chooses the extended pencil when rcond₁(R) < this. At this threshold the
  /// Cholesky solves with R that form G may lose up to half of the 16 significant digits; below
  /// it the pencil, which never solves with R, is the accurate choice.
  double auto_pencil_rcond = 1e-8;
  /// Diagonal state scaling x = D x̃ (D a power-of-2 diagonal, so exact) chosen by balancing
  /// |H| (Hamiltonian) or |pencil| with the diagonal excluded (LAPACK dgebal's algorithm, 1-norms)
  /// and made symplectic, diag(D, D⁻¹) (Benner, "Symplectic balancing of Hamiltonian matrices",
  /// SIAM J. Sci. Comput. 22(5), 2001; as SciPy's solve_continuous_are). Needed for badly scaled
  /// data (CAREX 4.4) and for small γ in R = γI (the biped).
  bool balance = true;
  /// Scales P = ρP̃ (equivalently the cost Q, N, R by 1/ρ), after balancing, with
  /// ρ = √(‖Q‖₁/‖G‖₁) rounded to a power of 2, so that the off-diagonal blocks of the
  /// Hamiltonian have equal 1-norms. The pencil applies it only when ‖Q‖₁ > ‖G‖₁, the
  /// condition SLICOT SB02MD uses (SB02MD's factor is ‖Q‖₁/‖G‖₁ itself).
  bool scale = true;
  /// Newton–Kleinman refinement of the direct solution: P ← P + X with
  /// (A − BK)ᵀX + X(A − BK) = −Res(P), Res evaluated in long double (see CareResidual); a step is
  /// accepted only if it lowers nres (Kleinman, IEEE TAC 13(1), 1968; Benner & Byers,
  /// IEEE TAC 43(1), 1998, on Newton refinement of Schur-method solutions).
  bool refine = true;
  /// At most this many refinement steps (accepted or not).
  int max_refinement_steps = 4;
  /// Refinement stops once nres ≤ this (about 50ε, where most problems' rounding floor is), or
  /// when a step is rejected, or after a step at the rounding level of P (‖X‖_F ≤ 4ε‖P‖_F).
  /// Lower it (e.g. to 0) to squeeze out the last digits at the cost of more steps.
  double refinement_target = 1e-14;
  /// Refinement stops (or does not start) once nres ≤ this · nres_floor at the current P: the
  /// digits left are those rounding to double costs.
  double refinement_floor_factor = 2;
  /// Refinement stops after an accepted step that lowered nres by less than this factor: Newton's
  /// quadratic convergence is over and further steps gain only rounding noise. With the cap
  /// max_refinement_steps this bounds its cost to a few direct solves (bench_riccati, refinement
  /// cost rows).
  double refinement_min_gain = 0.5;
  /// Refuse if min |Re λ(H)| ≤ this · ‖H‖_F (H the scaled Hamiltonian, or the compressed pencil).
  /// A defective eigenvalue on the axis is split by rounding by about √ε‖H‖ and is not caught
  /// (CAREX 2.5: the solution returned is then the limit of stabilizing ones).
  double imaginary_axis_tolerance = 100 * 2.220446049250313e-16;
  /// Refuse if rcond₁(U₁₁) < this.
  double u11_rcond_tolerance = 2.220446049250313e-16;
  /// Q (Q − N R⁻¹ Nᵀ) counts as positive semidefinite if λ_min ≥ −psd_tolerance · ‖·‖₁ (tested
  /// by a Cholesky factorization of the shifted matrix).
  double psd_tolerance = 1e-10;
  /// Skip the positive-semidefiniteness test of Q, for indefinite-Q equations (H∞ design,
  /// CAREX 2.5). The solution is then not necessarily positive semidefinite.
  bool allow_indefinite_q = false;
  /// A returned solution with nres above this is flagged CareResult::accurate = false (it is still
  /// returned, with status success). Compare CareResult::nres_floor to see whether a smaller nres
  /// is to be had in double precision.
  double nres_tolerance = 1e-8;
};

/// The solution of the CARE and its diagnostics.
struct CareResult {
  /// Stabilizing solution, n×n, symmetric.
  Eigen::MatrixXd P;
  /// Optimal gain K = R⁻¹(BᵀP + Nᵀ), m×n; u = −Kx (u = K(r − x) for a reference r).
  Eigen::MatrixXd K;
  /// Eigenvalues of A − BK (n). When a refinement step was accepted: the exact eigenvalues of a
  /// matrix within relative Frobenius distance 1e-10 of the returned A − BK (from the real Schur
  /// form of the last factored closed loop). Otherwise: the stable eigenvalues of the
  /// Hamiltonian (pencil), those of A − BK up to the error of P (as SLICOT SB02MD/SB02OD report
  /// them).
  Eigen::VectorXcd closed_loop_eigenvalues;
  /// Relative residual nres of P, computed in long double (definition in care_residual.h).
  double nres = 0;
  /// nres of the direct (unrefined) solution.
  double nres_direct = 0;
  /// The rounding floor of nres at P: the root-mean-square nres that rounding the exact solution to
  /// double alone would give (first order, each entry rounded by an error uniform within half an
  /// ulp; definition and cost in care_residual.h, care_nres_floor). nres near it: no more digits
  /// are to be had in double precision; nres far above it: the exact solution rounded would do
  /// better. It is not a lower bound (refinement can land below it: CAREX 2.2 with ε = 1e-12, nres
  /// 2e-12 at a floor of 2e-11). Measured: 4e-18 to 3e-15 on most CAREX cases and the biped
  /// (2e-15), 2e-14 on 4.2, 1.6e-5 on 4.4. NaN on a refusal.
  double nres_floor = 0;
  /// status == success and nres ≤ CareOptions::nres_tolerance. A solution with accurate = false is
  /// returned all the same (status success): nres and nres_floor say how far to trust it.
  bool accurate = false;
  /// Reciprocal condition number (1-norm) of U₁₁, in scaled coordinates: exact for n ≤ 32,
  /// from the inverse U₁₁⁻¹ = U₁₁ᵀ + U₂₁ᵀP̃ that the orthonormal columns of [U₁₁; U₂₁] give
  /// (P̃ = U₂₁U₁₁⁻¹ from the LU solve; as accurate as an inverse from the LU factors, relative
  /// error O(ε·cond(U₁₁))); LAPACK dgecon's estimate above.
  double rcond_u11 = 0;
  /// Reciprocal condition number (1-norm) of R: exact for m ≤ 32, dpocon's estimate above.
  double rcond_r = 0;
  /// The direct method used (never automatic).
  CareMethod method = CareMethod::hamiltonian;
  /// Accepted Newton–Kleinman steps.
  int refinement_steps = 0;
  CareStatus status = CareStatus::success;
  /// Empty on success; otherwise the cause, with numbers (solve_care and lqr prefix their own
  /// name when they throw it).
  std::string message;
};

/// Solves the continuous-time algebraic Riccati equation
///
///     AᵀP + PA − (PB + N) R⁻¹ (BᵀP + Nᵀ) + Q = 0
///
/// for the stabilizing solution P = Pᵀ (A − BK Hurwitz, K = R⁻¹(BᵀP + Nᵀ)). Sizes: A n×n,
/// B n×m, Q = Qᵀ n×n, R = Rᵀ m×m positive definite, N n×m; Q − N R⁻¹ Nᵀ positive semidefinite.
/// The stabilizing solution exists iff (A, B) is stabilizable and the Hamiltonian has no
/// eigenvalue on the imaginary axis.
///
/// Method (all in scaled coordinates, see CareOptions):
///  * Hamiltonian (Laub, "A Schur method for solving algebraic Riccati equations", IEEE TAC
///    24(6), 1979; SLICOT SB02MD): R = LLᵀ (dpotrf); B̂ = BL⁻ᵀ, N̂ = NL⁻ᵀ (triangular solves,
///    R⁻¹ is never formed); Ā = A − B̂N̂ᵀ, Q̄ = Q − N̂N̂ᵀ, G = B̂B̂ᵀ;
///    H = [Ā −G; −Q̄ −Āᵀ]; ordered real Schur form UᵀHU = [T₁₁ T₁₂; 0 T₂₂] with the n stable
///    eigenvalues in T₁₁ (dgees, then dtrsen with the selection — what dgees does with a select
///    function, but choosing the n eigenvalues of smallest real part, the stable half of a
///    spectrum symmetric about the axis even when rounding moves one near the axis across it);
///    P = U₂₁U₁₁⁻¹ by an LU solve with partial pivoting (dgetrf, dgetrs; for n ≤ 32 the same
///    algorithm written out, as are the Cholesky factorization and the products with R's factor
///    for m, n ≤ 32, where LAPACK's call overhead exceeds the arithmetic), symmetrized.
///  * Pencil (Arnold & Laub, "Generalized eigenproblem algorithms and software for algebraic
///    Riccati equations", Proc. IEEE 72(12), 1984; Van Dooren, SIAM J. Sci. Stat. Comput. 2(2),
///    1981; SLICOT SB02OD): the pencil [A 0 B; −Q −Aᵀ −N; Nᵀ Bᵀ R] − λ diag(I, I, 0) is
///    compressed to 2n×2n by the QR factorization of its last block column [B; −N; R] (dgeqrf,
///    dormqr), then the ordered generalized Schur form (dgges, dtgsen) gives the deflating
///    subspace, P = Z₂₁Z₁₁⁻¹.
///  * Newton–Kleinman refinement (on by default), see CareOptions::refine.
///
/// Errors, in two tiers (as in Drake): wrong sizes, non-finite entries and non-symmetric Q or R
/// (relative asymmetry > 1e-10) are caller errors and throw InvalidArgument from compute();
/// every property of the data that leaves no stabilizing solution is reported by info() (and
/// result().message), never thrown; P, K and the eigenvalues are then NaN. solve_care() turns
/// those into NoSolution. A refusal that a missing stabilizability explains (singular U₁₁,
/// eigenvalues on the axis, a non-stabilizing result) is diagnosed by the PBH test and reported
/// as not_stabilizable, naming the uncontrollable mode.
///
/// Allocation: all workspace (both methods, refinement, the long-double residual) is sized in
/// the constructor; a compute() that succeeds does not allocate (tested with a counting
/// allocator). A refusal may allocate to build its message and to diagnose stabilizability.
/// Inputs must be Eigen::MatrixXd (or blocks with unit inner stride) to avoid a copy by
/// Eigen::Ref.
///
/// Cost: about 25(2n)³ flops for the Hamiltonian Schur form, roughly 2–3× that for the pencil's
/// QZ; each refinement step adds a real Schur form of the n×n closed loop (about 1/8 of the
/// Hamiltonian's) and O(n³) long-double work for the residual. Measured on the linearized biped
/// (bench/riccati --system; the 10/5 model and the reduced 8/4 model of a free variant, Q = I,
/// R = γI, γ = 1, 1e-7, 1e-10): the direct solution 1.02–1.13× bare dgees on the Hamiltonian,
/// refined 1.2–1.35× SLICOT SB02MD.
class CareSolver {
 public:
  /// Sizes the workspace for n states and m inputs. Throws InvalidArgument if n < 1 or m < 1.
  CareSolver(Eigen::Index n, Eigen::Index m, const CareOptions& options = CareOptions());
  ~CareSolver();
  CareSolver(CareSolver&&) noexcept;
  CareSolver& operator=(CareSolver&&) noexcept;
  CareSolver(const CareSolver&) = delete;
  CareSolver& operator=(const CareSolver&) = delete;

  /// Solves the CARE with N = 0.
  CareSolver& compute(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                      const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R);
  /// Solves the CARE with cross term N (n×m).
  CareSolver& compute(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                      const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                      const Eigen::Ref<const Eigen::MatrixXd>& N);

  /// Status of the last compute().
  CareStatus info() const;
  /// Result of the last compute(); P and K are meaningful only if info() == success.
  const CareResult& result() const;

  const CareOptions& options() const;
  void set_options(const CareOptions& options);
  Eigen::Index n() const;
  Eigen::Index m() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Convenience: solves the CARE with N = 0 and returns the result. Allocates. Throws
/// NoSolution (message names the function and the cause) on any refusal, InvalidArgument on
/// caller errors.
CareResult solve_care(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                      const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                      const CareOptions& options = CareOptions());

/// Convenience with cross term N (n×m); see solve_care above.
CareResult solve_care(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                      const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                      const Eigen::Ref<const Eigen::MatrixXd>& N, const CareOptions& options = CareOptions());

}  // namespace bipedlqr
