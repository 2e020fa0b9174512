// Kernels generated with --symbolic-parameters take the link parameters at run time: with the
// table's values they equal the numeric kernels; with other values they equal the independent
// numeric model of the table so modified.
#include <doctest/doctest.h>

#include <random>
#include <string>
#include <vector>

#include "generator/model/link_table.h"
#include "leines2010-symbolic/right_ssp.h"
#include "leines2010/right_ssp.h"
#include "reference_model.h"

namespace sym_k = bipedlqr::generated::leines2010_symbolic::right_ssp;
namespace num_k = bipedlqr::generated::leines2010::right_ssp;

namespace {
std::vector<double> params_of(const bipedlqr::gen::LinkTable& t) {
  std::vector<double> p;
  for (const auto& L : t.links) p.insert(p.end(), {L.mass, L.inertia, L.length, L.com});
  p.push_back(t.gravity);
  return p;
}
}  // namespace

TEST_CASE("symbolic-parameter kernels: parameter names, values and agreement") {
  auto table = bipedlqr::gen::read_link_table(MODELS_DIR "/leines2010.toml");
  REQUIRE(sym_k::num_p == 4 * 5 + 1);
  CHECK(std::string(sym_k::param_names[0]) == "mass_torso");
  CHECK(std::string(sym_k::param_names[sym_k::num_p - 1]) == "gravity");
  std::vector<double> p = params_of(table);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  for (int trial = 0; trial < 50; ++trial) {
    double q[5], qd[5], tau[5], a1[5], a2[5], D1[25], D2[25];
    for (int i = 0; i < 5; ++i) q[i] = u(rng), qd[i] = u(rng), tau[i] = 20 * u(rng);
    sym_k::mass_matrix(q, p.data(), D1);
    num_k::mass_matrix(q, D2);
    for (int i = 0; i < 25; ++i) CHECK(D1[i] == doctest::Approx(D2[i]).epsilon(1e-12));
    sym_k::forward_dynamics(q, qd, tau, p.data(), a1);
    num_k::forward_dynamics(q, qd, tau, a2);
    for (int i = 0; i < 5; ++i) CHECK(a1[i] == doctest::Approx(a2[i]).epsilon(1e-10));
  }
  // Heavier torso, longer thighs: the run-time parameters change the dynamics like a new table.
  table.links[0].mass = 60.0;
  table.links[1].length = table.links[3].length = 0.5;
  table.links[1].com = table.links[3].com = 0.2;
  std::vector<std::string> coords(num_k::coordinate_names, num_k::coordinate_names + 5);
  reference::PlanarTree ref(table, 0, coords);
  p = params_of(table);
  for (int trial = 0; trial < 20; ++trial) {
    double q[5], D1[25], g1[5];
    for (int i = 0; i < 5; ++i) q[i] = u(rng);
    sym_k::mass_matrix(q, p.data(), D1);
    sym_k::gravity(q, p.data(), g1);
    auto D2 = ref.mass_matrix(q);
    auto g2 = ref.gravity(q);
    for (int i = 0; i < 25; ++i) CHECK(D1[i] == doctest::Approx(D2[i]).epsilon(1e-10));
    for (int i = 0; i < 5; ++i) CHECK(g1[i] == doctest::Approx(g2[i]).epsilon(1e-10));
  }
}
