// The scale-free residual of a continuous-time algebraic Riccati equation, in extended precision.
#pragma once

#include <Eigen/Core>

namespace bipedlqr {

/// Evaluates, for a candidate solution P of the CARE
///
///     AᵀP + PA − (PB + N) R⁻¹ (BᵀP + Nᵀ) + Q = 0,
///
/// the relative residual
///
///     nres = ‖Res‖_F / (‖Q‖_F + ‖AᵀP + PA‖_F + ‖(PB + N) R⁻¹ (BᵀP + Nᵀ)‖_F),
///     Res  = AᵀP + PA − (PB + N) R⁻¹ (BᵀP + Nᵀ) + Q,
///
/// every product and the solve with R computed in x87 long double (64-bit mantissa) from the
/// double inputs. With N = 0 this is exactly the CAREX definition
/// ‖AᵀP + PA − PGP + Q‖_F / (‖Q‖_F + ‖AᵀP + PA‖_F + ‖PGP‖_F), G = BR⁻¹Bᵀ, used by
/// tests/data/carex (SLICOT BB01AD / SB02OD); with N ≠ 0 the three terms of the
/// denominator are the three terms of the equation as written. nres is 0 for an exact solution
/// and near 1 for a meaningless one; it is not a forward error.
///
/// R⁻¹ is applied by Gaussian elimination with partial pivoting (so R need only be
/// nonsingular). The workspace is sized in the constructor: evaluate() does not allocate.
/// Cost: at most n³ + 3n²m/2 + m²n + m³/3 long-double multiply-adds (n³ more if P is not exactly
/// symmetric); the products skip the zero leading and trailing rows of each column of A and B.
/// The long-double intermediates (PB + N)ᵀ and R⁻¹(BᵀP + Nᵀ) are kept as exact pairs hi + lo of
/// doubles, which load faster than 80-bit values; where an entry falls outside [2^-1000,
/// DBL_MAX] (a pair would lose bits) they are kept as long doubles instead. Either way the
/// products are the same long-double operations.
///
/// Sizes: A n×n, B n×m, Q n×n, R m×m, N n×m (or 0×0 for N = 0), P n×n.
class CareResidual {
 public:
  /// Sizes the workspace for n states and m inputs. Throws InvalidArgument if n < 1 or m < 1.
  CareResidual(Eigen::Index n, Eigen::Index m);

  /// Returns nres of P. Optionally writes the residual matrix Res rounded to double (n×n,
  /// symmetric when P is) and the gain K = R⁻¹(BᵀP + Nᵀ) rounded to double (m×n); both must
  /// already have those sizes. Returns +inf if R is singular in the elimination and NaN if an
  /// input is not finite. Throws InvalidArgument on mismatched sizes.
  double evaluate(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                  const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                  const Eigen::Ref<const Eigen::MatrixXd>& N, const Eigen::Ref<const Eigen::MatrixXd>& P,
                  Eigen::MatrixXd* residual = nullptr, Eigen::MatrixXd* K = nullptr);

  /// The denominator ‖Q‖_F + ‖AᵀP + PA‖_F + ‖(PB + N) R⁻¹ (BᵀP + Nᵀ)‖_F of the last evaluate()
  /// (NaN before the first, or when P was not finite; 0 or +inf where that evaluate() returned so).
  double denominator() const { return denominator_; }

  Eigen::Index n() const { return n_; }
  Eigen::Index m() const { return m_; }

 private:
  using MatrixXld = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  Eigen::Index n_, m_;
  double denominator_;
  Eigen::MatrixXd P_;                  // Pᵀ when P is not symmetric
  Eigen::MatrixXd Wh_, Wl_, Fh_, Fl_;  // W = PB + N and F = R⁻¹Wᵀ as exact pairs hi + lo
  Eigen::MatrixXd r_inv_;              // 1/R(j, j) as pairs, for a diagonal R
  MatrixXld W_, F_, R_, M_;
  Eigen::VectorXi a_lo_, a_hi_, b_lo_, b_hi_;  // nonzero spans of the columns of A and B
  Eigen::VectorXi pivot_;                      // row interchanges of the elimination of R
};

/// The rounding floor of nres at a solution P: the root-mean-square nres that rounding the exact
/// solution to double alone would give, to first order. Rounding moves each entry P(i, j), i ≤ j,
/// of the symmetric P by an independent error δP(i, j) = δP(j, i) uniform within half an ulp of it
/// (variance ulp²/12; exact zeros stay exact). To first order the residual moves by
/// AcᵀδP + δPAc, Ac = A − BK the closed loop, so
///
///     nres_floor = √(E‖AcᵀδP + δPAc‖_F²) / denominator,
///
/// with `denominator` that of nres at P (CareResidual::denominator()). The expectation is exact
/// under that model and costs O(n²): Σ_k ‖Ac(k, :)‖² Σ_j var δP(k, j) and two diagonal
/// corrections. An nres near nres_floor has no more digits to give in double precision; one far
/// above it may be improved (more refinement, another method). It is an expectation, not a lower
/// bound: a P chosen by refinement can sit below it. It is large where the products AᵀP, PA and
/// PGP cancel to a residual far smaller than their entries (CAREX 4.4: 1.6e-5), or where G is
/// huge (CAREX 2.2 with ε = 1e-12, R nearly singular: 2e-11); 4e-18 to 2e-14 on the other CAREX cases.
/// Sizes: Ac, P n×n, P symmetric. Does not allocate. Returns NaN for a non-finite input, +inf for
/// denominator 0.
double care_nres_floor(const Eigen::Ref<const Eigen::MatrixXd>& Ac, const Eigen::Ref<const Eigen::MatrixXd>& P,
                       double denominator);

/// nres of P for the CARE with N = 0 (see CareResidual). Allocates; for tests and benchmarks.
double care_relative_residual(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                              const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                              const Eigen::Ref<const Eigen::MatrixXd>& P);

/// nres of P for the CARE with cross term N (see CareResidual). Allocates.
double care_relative_residual(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                              const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
                              const Eigen::Ref<const Eigen::MatrixXd>& N, const Eigen::Ref<const Eigen::MatrixXd>& P);

}  // namespace bipedlqr
