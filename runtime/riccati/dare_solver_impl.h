// Internal to bipedlqr_riccati: the state of DareSolver (its Impl) and the helpers its files share.
// One file per mechanism:
//   dare.cpp          the public front: enum names, workspace sizing, input checks, compute()'s
//                     sequence, DareSolver and solve_dare;
//   dare_pencil.cpp   balancing, the extended symplectic pencil compressed by QR, QZ (dgges,
//                     dtgsen) with the modulus-ranked selection, and P = Z₂₁Z₁₁⁻¹;
//   dare_residual.cpp the long-double residual and nres;
//   dare_refine.cpp   the Stein equation (Bartels–Stewart on a complex Schur form), Newton
//                     refinement, and the stabilizability diagnosis of a refusal.
#pragma once

#include <limits>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "runtime/riccati/blas_lapack.h"
#include "runtime/riccati/dare.h"

namespace bipedlqr {
namespace dare_internal {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// The DARE residual Res(P) and nres (DareResult::nres) in x87 long double, from the double data.
// Workspace sized in the constructor.
class DareResidual {
 public:
  DareResidual(Eigen::Index n, Eigen::Index m);
  // nres of P; N may be null (N = 0). Optionally writes Res rounded to double (n×n),
  // K = (R + BᵀPB)⁻¹(BᵀPA + Nᵀ) rounded to double (m×n) and the closed loop Ac = A − BK, formed
  // without cancellation as (I + BR⁻¹BᵀP)⁻¹(A − BR⁻¹Nᵀ), rounded to double (n×n), all of those
  // sizes already. Returns +inf if R + BᵀPB is singular in the elimination, NaN if P is not finite.
  double evaluate(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                  const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                  const Eigen::Ref<const Eigen::MatrixXd>* N, const Eigen::Ref<const Eigen::MatrixXd>& P,
                  Eigen::MatrixXd* residual, Eigen::MatrixXd* K, Eigen::MatrixXd* Ac);

 private:
  using MatrixXld = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  Eigen::Index n_, m_;
  MatrixXld A_, B_, P_, AtP_, APA_, PB_, W_, S_, F_, WF_, Ac_, T_, BRi_;
  Eigen::PartialPivLU<MatrixXld> lu_, lu_r_, lu_n_;
};

// The Stein equation AᵀXA − X + C = 0 (A real n×n, C = Cᵀ) by Bartels–Stewart on the complex
// Schur form A = UTUᴴ: TᴴYT − Y = −UᴴCU column by column (each a triangular solve), X = Re UYUᴴ.
// Uniquely solvable iff λᵢλ̄ⱼ ≠ 1 for all i, j, e.g. when A is Schur stable.
class SteinSolver {
 public:
  explicit SteinSolver(Eigen::Index n);
  // The complex Schur form of A; false if it did not converge.
  bool factor(const Eigen::Ref<const Eigen::MatrixXd>& A);
  // Solves for the A of the last successful factor(); false if the equation is singular (or the
  // solution not finite). X n×n, preallocated; may not alias C.
  bool solve(const Eigen::Ref<const Eigen::MatrixXd>& C, Eigen::MatrixXd* X);
  const Eigen::VectorXcd& eigenvalues() const { return eigenvalues_; }
  // max |λ(A)| of the last factored A (NaN before).
  double spectral_radius() const { return radius_; }

 private:
  Eigen::Index n_;
  Eigen::ComplexSchur<Eigen::MatrixXd> schur_;
  Eigen::MatrixXcd F_, Y_, W_;
  Eigen::VectorXcd eigenvalues_, g_, h_;
  double radius_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace dare_internal

// The state of one DareSolver: options, the last result and the workspace, sized in the
// constructor (dare.cpp).
struct DareSolver::Impl {
  Impl(Eigen::Index n, Eigen::Index m, const DareOptions& options);

  void compute(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
               const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
               const Eigen::Ref<const Eigen::MatrixXd>* N);

  bool refuse(DareStatus status, const char* format, ...);
  void balance(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
               const Eigen::Ref<const Eigen::MatrixXd>* N);
  void scale_cost_and_inputs();
  bool solve_pencil(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                    const Eigen::Ref<const Eigen::MatrixXd>* N);
  bool recover_p();
  void refine(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
              const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>* N);
  // Ac = D⁻¹(A − BK)D, the closed loop in the balanced coordinates, from Acl.
  void closed_loop();
  void diagnose(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B);
  // Turns a refusal of the method, or an inaccurate result, into badly_scaled when ‖A‖₁ lies more
  // than 1e12 above max(1, √(‖Q̄‖₁ tr BR⁻¹Bᵀ)) (dare_refine.cpp).
  void blame_scaling(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B);

  Eigen::Index n, m;
  DareOptions options;
  DareResult result;

  // Symmetrized weights, R's Cholesky factor, N̂ = NL⁻ᵀ, Q̄ = Q − N̂N̂ᵀ and the PSD test's copy.
  Eigen::MatrixXd Qs, Rs, L, Nh, Qbar, Cpsd;
  Eigen::VectorXd evals;
  // State scaling x = Dx̃, cost scaling ρ, input scaling u = Sũ (powers of 2) and the scaled data;
  // B̂ = B̃L⁻ᵀ and G̃ = B̂B̂ᵀ for ρ.
  Eigen::VectorXd d, dinv, s_in;
  bool scaled = false;
  double rho = 1;
  Eigen::MatrixXd At, Bt, Qt, Nt, Rt, Bh, G;
  Eigen::MatrixXd Mbal;
  Eigen::VectorXd bal_scale, row_sum, col_sum;
  // The extended pencil, its QR compression and QZ.
  Eigen::MatrixXd X2, Wq, Hc, Jc, Z;
  Eigen::VectorXd tau, alphar, alphai, beta, modulus;
  Eigen::VectorXi order, iwork, iwork2;
  Eigen::Matrix<lapack_logical, Eigen::Dynamic, 1> bwork, select;
  Eigen::VectorXd work;
  // P̃ = Z₂₁Z₁₁⁻¹.
  Eigen::MatrixXd LU, Xt;
  Eigen::VectorXi ipiv;
  // Residual, refinement, and the closed loop.
  dare_internal::DareResidual residual;
  dare_internal::SteinSolver stein;
  // Acl (AclC) is A − BK of result.P (of PC), without cancellation (DareResidual::evaluate).
  Eigen::MatrixXd Res, ResC, PC, KC, Acl, AclC, Ac, C, X;
  // stein holds the Schur form of the current (returned) A − BK.
  bool closed_loop_current = false;
  char buffer[512];
};

}  // namespace bipedlqr
