// Linear-quadratic regulator for continuous-time linear systems.
#pragma once

#include <Eigen/Core>

#include "runtime/riccati/care.h"

namespace bipedlqr {

/// Infinite-horizon LQR for ẋ = Ax + Bu with cost ∫ xᵀQx + 2xᵀNu + uᵀRu dt.
///
/// Returns the CARE solution (see solve_care) with K = R⁻¹(BᵀP + Nᵀ), m×n. Sign convention
/// (thesis eq. 34): the control acts on the tracking error, u = K(r − x), i.e. u = −Kx for
/// r = 0, and the closed loop is ẋ = (A − BK)x + BKr. Sizes: A n×n, B n×m, Q n×n, R m×m,
/// N n×m. Throws InvalidArgument on caller errors (sizes, asymmetry, non-finite entries) and
/// NoSolution naming "lqr" and the cause when there is no stabilizing solution.
CareResult lqr(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
               const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
               const Eigen::Ref<const Eigen::MatrixXd>& N, const CareOptions& options = CareOptions());

/// LQR with N = 0.
CareResult lqr(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
               const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
               const CareOptions& options = CareOptions());

/// LQR with the thesis' weights Q = I (n×n), R = γI (m×m), N = 0. γ > 0 (dimensionless ratio of
/// the input to the state weight); throws InvalidArgument otherwise.
CareResult lqr_identity_weights(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                                double gamma, const CareOptions& options = CareOptions());

}  // namespace bipedlqr
