// Exact zero-order-hold discretization of a linearization x' ≈ f₀ + A (x − x₀) + B (u − u₀) over one
// control period: the discrete model a time-varying LQR or an MPC is designed on.
#pragma once

#include <Eigen/Core>

namespace bipedlqr::tvlqr {

/// x(t + h) − x₀ = Ad (x(t) − x₀) + Bd (u − u₀) + d, for u held over [t, t + h) and the linearization
/// taken as exact over the period.
struct DiscreteAffine {
  Eigen::MatrixXd Ad;  ///< n×n, e^{Ah}
  Eigen::MatrixXd Bd;  ///< n×m, ∫₀ʰ e^{As} ds B
  Eigen::VectorXd d;   ///< n, ∫₀ʰ e^{As} ds f₀: where the drift f₀ carries the state in one period
};

/// Discretizes by the matrix exponential of the augmented generator (Van Loan, "Computing integrals
/// involving the matrix exponential", IEEE TAC 23(3), 1978):
///
///     exp(h [A B f₀; 0 0 0; 0 0 0]) = [Ad Bd d; 0 I 0; 0 0 1],
///
/// computed by Eigen's scaling and squaring with a degree-13 Padé approximant (Higham 2005), accurate
/// to a few ulps of ‖e^{Ah}‖ for the biped's ‖A‖h ≲ 10. Sizes: A n×n, B n×m, f0 n (empty: zero).
/// Throws InvalidArgument naming the argument for h ≤ 0 or non-finite, wrong sizes or non-finite
/// entries.
DiscreteAffine discretize(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::VectorXd& f0, double h);

}  // namespace bipedlqr::tvlqr
