// The downstream consumer of the walker kernels: checks the generated compass-walker dynamics
// against hand-derived values, in double and float, directly and through the registry.
// Prints "walker_consumer: OK" and exits 0 when every check passes.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "walker/registry.h"
#include "walker/right_ssp.h"

namespace walker = bipedlqr::generated::walker;
namespace rs = walker::right_ssp;

namespace {

int failures = 0;

void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "walker_consumer: FAILED: %s\n", what);
    ++failures;
  }
}

bool near(double a, double b, double tol) { return std::fabs(a - b) <= tol * (1.0 + std::fabs(b)); }

// walker.toml: legs of mass m, length l, CoM c below the hip, inertia I about the CoM.
constexpr double m = 6.0, l = 0.9, c = 0.35, I = 0.4, g = 9.81;

// x = [q; q̇], x' = [q̇; q̈] with q̈ from the generated kernel.
void rhs(const double* x, double* dx) {
  const double u[2] = {0.0, 0.0};
  dx[0] = x[2];
  dx[1] = x[3];
  rs::forward_dynamics(x, x + 2, u, dx + 2);
}

double energy(const double* x) { return rs::kinetic_energy(x, x + 2) + rs::potential_energy(x); }

}  // namespace

int main() {
  static_assert(rs::num_q == 2 && rs::num_u == 2 && rs::num_x == 4 && rs::num_p == 0, "two actuated coordinates");
  check(std::strcmp(rs::coordinate_names[0], "right_ankle") == 0, "q[0] is the stance ankle");
  check(std::strcmp(rs::coordinate_names[1], "hip") == 0, "q[1] is the hip");

  // Home pose (both legs vertical): q = 0. Stance leg about the foot: I + m (l − c)²; swing leg
  // about the foot: I + m (l − c)²; D01 = I + m c (c − l); D11 = I + m c².
  const double q0[2] = {0.0, 0.0}, zero[2] = {0.0, 0.0};
  double D[4];
  rs::mass_matrix(q0, D);
  check(near(D[0], 2 * (I + m * (l - c) * (l - c)), 1e-12), "D00 at the home pose");
  check(near(D[1], I + m * c * (c - l), 1e-12), "D01 at the home pose");
  check(D[1] == D[2], "D symmetric");
  check(near(D[3], I + m * c * c, 1e-12), "D11 at the home pose");
  check(near(rs::potential_energy(q0), 2 * m * g * (l - c), 1e-12), "V at the home pose");
  double qdd[2];
  rs::forward_dynamics(q0, zero, zero, qdd);
  check(std::fabs(qdd[0]) < 1e-12 && std::fabs(qdd[1]) < 1e-12, "the home pose is an equilibrium");

  // A general state, double: forward then inverse dynamics give back the torques.
  const double q[2] = {0.2, -0.4}, qd[2] = {0.3, -0.5}, u[2] = {1.5, -2.0};
  rs::forward_dynamics(q, qd, u, qdd);
  double tau[2];
  rs::inverse_dynamics(q, qd, qdd, tau);
  check(near(tau[0], u[0], 1e-12) && near(tau[1], u[1], 1e-12), "inverse_dynamics(forward_dynamics(u)) == u");

  // The same state in float.
  const float qf[2] = {0.2f, -0.4f}, qdf[2] = {0.3f, -0.5f}, uf[2] = {1.5f, -2.0f};
  float qddf[2];
  rs::forward_dynamics(qf, qdf, uf, qddf);
  check(near(qddf[0], qdd[0], 1e-4) && near(qddf[1], qdd[1], 1e-4), "float forward_dynamics agrees with double");

  // Through the registry: both phases, and the same numbers as the direct call.
  const bipedlqr::generated::Model& model = walker::model();
  check(std::strcmp(model.name, "walker") == 0, "the registry's model name");
  // Joints in table order (the links' joints, then the ankles) with the table's torque limits.
  check(model.num_joints == 3, "three joints: hip, right_ankle, left_ankle");
  check(model.num_joints == 3 && std::strcmp(model.joint_names[0], "hip") == 0 && model.torque_limits[0] == 40.0,
        "the hip's torque limit from the table");
  check(
      model.num_joints == 3 && std::strcmp(model.joint_names[1], "right_ankle") == 0 && model.torque_limits[1] == 25.0,
      "the right ankle's torque limit from the table");
  check(model.num_joints == 3 && model.torque_limits[2] == 0.0, "no limit given: 0");
  check(model.num_variants == 2, "SINGLE_JOINT_VARIANTS OFF: the two full models only");
  const bipedlqr::generated::Variant* right = nullptr;
  for (int i = 0; i < model.num_variants; ++i) {
    const auto& v = model.variants[i];
    check(v.kind == bipedlqr::generated::VariantKind::full && v.num_q == 2 && v.num_u == 2, "a full 2-link variant");
    if (std::strcmp(v.name, "right_ssp") == 0) right = &v;
    std::printf("variant %-10s phase %-10s num_q %d num_u %d\n", v.name, v.phase, v.num_q, v.num_u);
  }
  check(right != nullptr, "the registry lists right_ssp");
  if (right) {
    double r[2];
    right->forward_dynamics(q, qd, u, nullptr, r);
    check(r[0] == qdd[0] && r[1] == qdd[1], "registry forward_dynamics == direct call");
  }

  // Unforced motion conserves T + V (RK4, 1 s from a swing-like state).
  double x[4] = {0.15, -0.3, -0.8, 1.6};
  const double e0 = energy(x), h = 1e-3;
  for (int step = 0; step < 1000; ++step) {
    double k1[4], k2[4], k3[4], k4[4], t[4];
    rhs(x, k1);
    for (int i = 0; i < 4; ++i) t[i] = x[i] + 0.5 * h * k1[i];
    rhs(t, k2);
    for (int i = 0; i < 4; ++i) t[i] = x[i] + 0.5 * h * k2[i];
    rhs(t, k3);
    for (int i = 0; i < 4; ++i) t[i] = x[i] + h * k3[i];
    rhs(t, k4);
    for (int i = 0; i < 4; ++i) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
  check(near(energy(x), e0, 1e-8), "energy is conserved without torques");

  std::printf("D(0) = [%.4f %.4f; %.4f %.4f], V(0) = %.4f J\n", D[0], D[1], D[2], D[3], rs::potential_energy(q0));
  std::printf("qdd(double) = (%.9f, %.9f), qdd(float) = (%.6f, %.6f)\n", qdd[0], qdd[1], qddf[0], qddf[1]);
  std::printf("energy %.9f J -> %.9f J after 1 s\n", e0, energy(x));
  if (failures) {
    std::fprintf(stderr, "walker_consumer: %d checks failed\n", failures);
    return 1;
  }
  std::printf("walker_consumer: OK\n");
  return 0;
}
