#include "tests/riccati/test_systems.h"

#include <array>
#include <cmath>

#include <Eigen/Dense>

namespace bipedlqr::testing {

LinearSystem biped_like_10x5() {
  // Link table (models/leines2010.toml). com is measured from the link's upper end in the home
  // pose; for the stance shank, which is traversed from its lower end (the ankle), the distance
  // from the proximal joint is length − com.
  struct Link {
    double length, com_from_proximal, mass, inertia;
  };
  const std::array<Link, 5> links = {{
      {0.4403, 0.4403 - 0.1935, 4.38, 0.0739},  // stance shank, from the ankle up
      {0.4222, 0.4222 - 0.1729, 10.9, 0.1778},  // stance thigh, from the knee up
      {0.8462, 0.8462, 46.4, 11.075},           // torso, from the hip up (CoM at its top)
      {0.4222, 0.1729, 10.9, 0.1778},           // swing thigh, hanging from the hip
      {0.4403, 0.1935, 4.38, 0.0739},           // swing shank, hanging from the knee
  }};
  const double pi = std::acos(-1.0), g = 9.81;
  const std::array<double, 5> theta = {0.08, -0.06, 0.12, pi - 0.35, pi - 0.15};
  // The torso's and the swing thigh's proximal joint is the hip, the far end of the stance thigh;
  // the swing thigh hangs from the hip too, so its chain of ancestors skips the torso.
  const std::array<std::array<int, 5>, 5> ancestors = {{
      {-1, -1, -1, -1, -1},
      {0, -1, -1, -1, -1},
      {0, 1, -1, -1, -1},
      {0, 1, -1, -1, -1},
      {0, 1, 3, -1, -1},
  }};

  // Link k's CoM: Σ_{j ∈ ancestors(k)} l_j u(θ_j) + c_k u(θ_k), u(θ) = (sin θ, cos θ).
  Eigen::Matrix<double, 5, 5> M = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Matrix<double, 5, 5> hessian = Eigen::Matrix<double, 5, 5>::Zero();
  for (int k = 0; k < 5; ++k) {
    Eigen::Matrix<double, 2, 5> J = Eigen::Matrix<double, 2, 5>::Zero();  // ∂c_k/∂θ
    for (int a : ancestors[k]) {
      if (a < 0) continue;
      J.col(a) << links[a].length * std::cos(theta[a]), -links[a].length * std::sin(theta[a]);
      hessian(a, a) += -g * links[k].mass * links[a].length * std::cos(theta[a]);
    }
    J.col(k) << links[k].com_from_proximal * std::cos(theta[k]), -links[k].com_from_proximal * std::sin(theta[k]);
    hessian(k, k) += -g * links[k].mass * links[k].com_from_proximal * std::cos(theta[k]);
    M += links[k].mass * J.transpose() * J;
    M(k, k) += links[k].inertia;
  }
  // Generalized forces of the joint torques: +u on the distal link, −u on the proximal one.
  Eigen::Matrix<double, 5, 5> St = Eigen::Matrix<double, 5, 5>::Zero();
  const std::array<std::array<int, 2>, 5> joints = {{{-1, 0}, {0, 1}, {1, 2}, {2, 3}, {3, 4}}};
  for (int i = 0; i < 5; ++i) {
    St(joints[i][1], i) += 1;
    if (joints[i][0] >= 0) St(joints[i][0], i) -= 1;
  }

  const Eigen::LLT<Eigen::Matrix<double, 5, 5>> llt(M);
  LinearSystem s;
  s.A = Eigen::MatrixXd::Zero(10, 10);
  s.A.topRightCorner(5, 5).setIdentity();
  s.A.bottomLeftCorner(5, 5) = llt.solve(-hessian);
  s.B = Eigen::MatrixXd::Zero(10, 5);
  s.B.bottomRows(5) = llt.solve(St);
  return s;
}

LinearSystem double_integrator(double b) {
  LinearSystem s;
  s.A = (Eigen::MatrixXd(2, 2) << 0, 1, 0, 0).finished();
  s.B = (Eigen::MatrixXd(2, 1) << 0, b).finished();
  return s;
}

}  // namespace bipedlqr::testing
