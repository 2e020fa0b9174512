#include "runtime/riccati/lqr.h"

#include <cmath>
#include <string>

#include "runtime/common/error.h"

namespace bipedlqr {
namespace {

CareResult run(const char* name, const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
               const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
               const Eigen::Ref<const Eigen::MatrixXd>* N, const CareOptions& options) {
  if (A.rows() < 1 || B.cols() < 1) {
    throw InvalidArgument(std::string(name) + ": A is " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()) +
                          " and B is " + std::to_string(B.rows()) + "x" + std::to_string(B.cols()) +
                          "; both must be nonempty");
  }
  CareSolver solver(A.rows(), B.cols(), options);
  if (N != nullptr) {
    solver.compute(A, B, Q, R, *N);
  } else {
    solver.compute(A, B, Q, R);
  }
  if (solver.info() != CareStatus::success) {
    throw NoSolution(std::string(name) + " fails: " + solver.result().message);
  }
  return solver.result();
}

}  // namespace

CareResult lqr(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
               const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
               const Eigen::Ref<const Eigen::MatrixXd>& N, const CareOptions& options) {
  return run("lqr", A, B, Q, R, &N, options);
}

CareResult lqr(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
               const Eigen::Ref<const Eigen::MatrixXd>& Q, const Eigen::Ref<const Eigen::MatrixXd>& R,
               const CareOptions& options) {
  return run("lqr", A, B, Q, R, nullptr, options);
}

CareResult lqr_identity_weights(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B,
                                double gamma, const CareOptions& options) {
  if (!(gamma > 0) || !std::isfinite(gamma)) {
    throw InvalidArgument("lqr_identity_weights: gamma must be positive and finite, got " + std::to_string(gamma));
  }
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(A.rows(), A.rows());
  const Eigen::MatrixXd R = gamma * Eigen::MatrixXd::Identity(B.cols(), B.cols());
  return run("lqr_identity_weights", A, B, Q, R, nullptr, options);
}

}  // namespace bipedlqr
