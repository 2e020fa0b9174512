// The default model against the thesis' own closed forms (Leines 2010, eq. 9–16, Table 3, Table 4).
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include <Eigen/Dense>

#include "leines2010/right_ssp.h"

namespace rs = bipedlqr::generated::leines2010::right_ssp;
using Mat = Eigen::Matrix<double, 5, 5, Eigen::RowMajor>;
using Vec = Eigen::Matrix<double, 5, 1>;

namespace {

// Table 3 with the shank CoM misprint corrected (l_4a = 0.1935) and the torso as eq. (16) uses it.
constexpr double m1 = 10.9, m2 = 46.4, m3 = 10.9, m4 = 4.38, m5 = 4.38;
constexpr double i1 = 0.1778, i2 = 11.075, i3 = 0.1778, i4 = 0.0739, i5 = 0.0739;
constexpr double l1 = 0.4222, l2 = 0.8462, l3 = 0.4222, l4 = 0.4403, l5 = 0.4403;
constexpr double l1a = 0.1729, l3a = 0.1729, l4a = 0.1935, l5a = 0.1935, g = 9.81;

// Eq. (16); D with l3² (the printed l3³ is a misprint).
constexpr double A = m1 + m2 + m3 + m4 + m5, B = m1 * l1a * l1a + i1 + m4 * l1 * l1, C = m2 * l2 * l2 + i2,
                 D = m3 * l3a * l3a + i3 + m5 * l3 * l3, E = m4 * l4a * l4a + i4, F = m5 * l5a * l5a + i5,
                 G = -(m4 * l1 + m1 * l1a), H = m2 * l2, I = -(m5 * l3 + m3 * l3a), J = m4 * l4a, K = m5 * l5a,
                 L = m4 * l4a * l1, M = m5 * l5a * l3, N = A * g, O = m1 * l1a * g + m4 * l1 * g, P = m2 * l2 * g,
                 Q = m3 * l3a * g + m5 * l3 * g, R = m4 * l4a * g, S = m5 * l5a * g;

// Thesis absolute link angles θ = (right thigh, torso, left thigh, right shank, left shank) from our
// relative coordinates q = (right knee, right hip, left hip, right ankle, left knee): θ = T q.
Mat absolute_map() {
  Mat T = Mat::Zero();
  T.row(3) << 0, 0, 0, 1, 0;  // right shank = ankle
  T.row(0) << 1, 0, 0, 1, 0;  // right thigh = ankle + knee
  T.row(1) << 1, 1, 0, 1, 0;  // torso = … + right hip
  T.row(2) << 1, 1, 1, 1, 0;  // left thigh = torso + left hip
  T.row(4) << 1, 1, 1, 1, 1;  // left shank = left thigh + left knee
  return T;
}

// Eq. (9) with the α of eq. (15).
Mat thesis_mass_matrix(const Vec& th) {
  double a[5][5] = {};
  a[0][0] = B + 2 * G * l1 + A * l1 * l1, a[0][1] = H * l1, a[0][2] = I * l1,
  a[0][3] = G * l4 + L + A * l1 * l4 - J * l1, a[0][4] = -K * l1;
  a[1][1] = C, a[1][3] = H * l4;
  a[2][2] = D, a[2][3] = I * l4, a[2][4] = M;
  a[3][3] = E - 2 * J * l4 + A * l4 * l4, a[3][4] = -K * l4;
  a[4][4] = F;
  Mat Dm;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      double alpha = i <= j ? a[i][j] : a[j][i];
      Dm(i, j) = i == j ? alpha : alpha * std::cos(th[i] - th[j]);
    }
  return Dm;
}

// Eq. (11) and the centripetal part of eq. (14): (C θ̇)_i = Σ_j α_ij sin(θ_i − θ_j) θ̇_j².
Vec thesis_bias(const Vec& th, const Vec& thd) {
  Mat Dm = thesis_mass_matrix(th);
  Vec b;
  const double beta[5] = {O - N * l1, -P, Q, R - N * l4, S};
  for (int i = 0; i < 5; ++i) {
    b[i] = beta[i] * std::sin(th[i]);
    for (int j = 0; j < 5; ++j)
      if (j != i && std::cos(th[i] - th[j]) != 0) {
        double alpha = Dm(i, j) / std::cos(th[i] - th[j]);
        b[i] += alpha * std::sin(th[i] - th[j]) * thd[j] * thd[j];
      }
  }
  return b;
}

}  // namespace

TEST_CASE("the right SSP in absolute link angles is the thesis' closed form, eq. (9)-(16)") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  const Mat T = absolute_map();
  const Mat Tinv = T.inverse();  // exact: T is unimodular
  for (int trial = 0; trial < 200; ++trial) {
    Vec q, qd;
    for (int i = 0; i < 5; ++i) q[i] = u(rng), qd[i] = u(rng);
    Mat Drel;
    Vec brel;
    rs::mass_matrix(q.data(), Drel.data());
    rs::bias(q.data(), qd.data(), brel.data());
    // q = T⁻¹θ: D_abs = T⁻ᵀ D T⁻¹, and generalized forces map as τ_abs = T⁻ᵀ τ_rel.
    Mat Dabs = Tinv.transpose() * Drel * Tinv;
    Vec babs = Tinv.transpose() * brel;
    Vec th = T * q, thd = T * qd;
    CHECK((Dabs - thesis_mass_matrix(th)).norm() <= 1e-10 * Dabs.norm());
    CHECK((babs - thesis_bias(th, thd)).norm() <= 1e-10 * std::max(1.0, babs.norm()));
  }
}

TEST_CASE("motor torques map to the thesis' link-wise forces of eq. (12)") {
  // U1 = right ankle, U2 = right knee, U3 = right hip, U4 = −left hip, U5 = −left knee (README).
  const Mat T = absolute_map();
  Vec tau;  // motor torques in our coordinate order (right knee, right hip, left hip, right ankle, left knee)
  tau << 3, 5, 7, 11, 13;
  const double U1 = tau[3], U2 = tau[0], U3 = tau[1], U4 = -tau[2], U5 = -tau[4];
  Vec eq12;
  eq12 << U2 - U3, U3 + U4, U5 - U4, U1 - U2, -U5;
  Vec tau_abs = T.inverse().transpose() * tau;
  CHECK((tau_abs - eq12).norm() <= 1e-12);
}

TEST_CASE("Table 4 start and end poses: torso upright, swing foot about 4 mm above / below ground") {
  const double q0[5] = {0.6632, -0.6632, 0, 0, -0.6632}, qf[5] = {0.6632, 0, 0.6632, -0.6632, -0.6632};
  double P[2 * rs::num_points], E[4 * rs::num_links];
  rs::joint_positions(q0, P);
  CHECK(std::string(rs::point_names[5]) == "left_ankle");
  CHECK(P[11] == doctest::Approx(0.004).epsilon(0.1));
  rs::link_endpoints(q0, E);
  CHECK(std::string(rs::link_names[0]) == "torso");
  CHECK(E[0] == doctest::Approx(E[2]).epsilon(1e-12));  // torso top straight above its bottom
  rs::joint_positions(qf, P);
  CHECK(P[11] == doctest::Approx(-0.004).epsilon(0.1));
  CHECK(P[10] > 0.5);  // the swing foot moved forward (+x)
}

TEST_CASE("gravity torques at the Table 4 start pose equal a hand computation") {
  const double q0[5] = {0.6632, -0.6632, 0, 0, -0.6632};
  double gq[5], com[2];
  rs::gravity(q0, gq);
  rs::center_of_mass(q0, com);
  // Hand computation: positions from the geometry of Table 3 (right foot at the origin).
  const double c = std::cos(0.6632), s = std::sin(0.6632);
  const double knee_x = 0, knee_y = l4;                           // right shank vertical
  const double hip_x = knee_x - l1 * s, hip_y = knee_y + l1 * c;  // right thigh tilted by +0.6632
  const double x_rshank = 0, x_rthigh = knee_x - (l1 - l1a) * s, x_torso = hip_x;
  const double x_lthigh = hip_x, lknee_x = hip_x, x_lshank = lknee_x + l5a * std::sin(-0.6632);
  (void)hip_y;
  const double moment = m4 * x_rshank + m1 * x_rthigh + m2 * x_torso + m3 * x_lthigh + m5 * x_lshank;
  CHECK(gq[3] == doctest::Approx(g * moment).epsilon(1e-12));  // ankle: total weight × CoM x-offset
  CHECK(com[0] == doctest::Approx(moment / A).epsilon(1e-12));
  // Left knee: the left shank's weight times its CoM's x-offset from the left knee.
  CHECK(gq[4] == doctest::Approx(m5 * g * (x_lshank - lknee_x)).epsilon(1e-12));
  // Left hip: left thigh (vertical: no moment) and left shank about the hip.
  CHECK(gq[2] == doctest::Approx(m5 * g * (x_lshank - hip_x)).epsilon(1e-12));
}
