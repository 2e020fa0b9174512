// Every variant of the walker (full, and each single-joint free and locked variant of both phases)
// through the registry: with two coordinates per phase a free variant keeps both with one input,
// a locked one keeps one. Prints each variant and "walker_all_variants: OK".
#include <cmath>
#include <cstdio>
#include <cstring>

#include "walker/registry.h"

using bipedlqr::generated::Variant;
using bipedlqr::generated::VariantKind;

int main() {
  const auto& model = bipedlqr::generated::walker::model();
  int failures = 0;
  const auto check = [&](bool ok, const Variant& v, const char* what) {
    if (!ok) {
      std::fprintf(stderr, "walker_all_variants: FAILED: %s: %s\n", v.name, what);
      ++failures;
    }
  };
  if (model.num_variants != 2 * (1 + 2 + 2)) {
    std::fprintf(stderr, "walker_all_variants: FAILED: %d variants, expected 10\n", model.num_variants);
    ++failures;
  }
  int kinds[3] = {0, 0, 0};
  for (int i = 0; i < model.num_variants; ++i) {
    const Variant& v = model.variants[i];
    ++kinds[static_cast<int>(v.kind)];
    switch (v.kind) {
      case VariantKind::full:
        check(v.num_q == 2 && v.num_u == 2 && v.num_p == 0, v, "full: 2 q, 2 u");
        break;
      case VariantKind::free:
        check(v.num_q == 2 && v.num_u == 1 && v.num_p == 0, v, "free: 2 q, 1 u");
        break;
      case VariantKind::locked:
        check(v.num_q == 1 && v.num_u == 1 && v.num_p == 1, v, "locked: 1 q, 1 u, 1 p");
        break;
    }
    const double q[2] = {0.1, -0.2}, qd[2] = {0.2, 0.1}, u[2] = {0.5, -0.5}, p[1] = {0.3};
    double qdd[2] = {NAN, NAN}, tau[2];
    v.forward_dynamics(q, qd, u, v.num_p ? p : nullptr, qdd);
    v.inverse_dynamics(q, qd, qdd, v.num_p ? p : nullptr, tau);
    // Inverse dynamics returns the generalized torque on every kept coordinate: the motor torque
    // where an input drives it, zero on a free joint.
    double want[2] = {0.0, 0.0};
    for (int k = 0; k < v.num_u; ++k) want[v.input_coordinates[k]] = u[k];
    for (int k = 0; k < v.num_q; ++k)
      check(std::isfinite(qdd[k]) && std::fabs(tau[k] - want[k]) < 1e-9, v, "round trip");
    std::printf("%-28s num_q %d num_u %d num_p %d  q:", v.name, v.num_q, v.num_u, v.num_p);
    for (int k = 0; k < v.num_q; ++k) std::printf(" %s", v.coordinate_names[k]);
    std::printf("\n");
  }
  if (kinds[0] != 2 || kinds[1] != 4 || kinds[2] != 4) {
    std::fprintf(stderr, "walker_all_variants: FAILED: %d full, %d free, %d locked\n", kinds[0], kinds[1], kinds[2]);
    ++failures;
  }
  if (failures) return 1;
  std::printf("walker_all_variants: OK\n");
  return 0;
}
