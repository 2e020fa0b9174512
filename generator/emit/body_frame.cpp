#include "generator/emit/body_frame.h"

namespace bipedlqr::gen {

using sym::Trig;
using sym::TrigPoly;

namespace {

std::vector<int> difference(const std::vector<int>& a, const std::vector<int>& b) {
  std::vector<int> d(a.size());
  for (size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  return d;
}

}  // namespace

BodyFrame::BodyFrame(const SupportPhase& phase, const KernelModel& km)
    : kinetic_energy(*phase.space), phase_(phase), km_(km), S_(*phase.space) {
  const int n = km.n, nl = static_cast<int>(phase.links.size());
  beyond_.assign(n * n, false);
  for (int G = 0; G < n; ++G)
    for (int k = G; k >= 0; k = km.body_parent[k]) beyond_[G * n + k] = true;
  M.assign(n * n, TrigPoly(S_));
  b.assign(n, TrigPoly(S_));
  g.assign(n, TrigPoly(S_));
  // The couplings with the link parameters folded into numbers once here (unless they stay
  // symbols), rather than in every polynomial the kernels are printed from.
  auto fold = [&](const TrigPoly& p) { return p.substitute(km.subst_value, km.subst); };
  // The links of the ground body (body −1: locked to the stance foot) do not move and carry no
  // coordinate; every other link adds its couplings to its body's row. M is filled for H ≤ G and
  // mirrored, so that it is exactly symmetric.
  for (int l = 0; l < nl; ++l) {
    const int G = km.body_of_link[l];
    if (G < 0) continue;
    const std::vector<int>& angle_l = phase.links[l].angle;
    g[G] += fold(phase.gravity_moment[l]) * TrigPoly::trig(S_, Trig::sin, angle_l);
    for (int h = 0; h < nl; ++h) {
      const int H = km.body_of_link[h];
      if (H < 0 || !phase.related[l][h]) continue;
      const TrigPoly K = fold(phase.coupling[l][h]);
      const std::vector<int> rel = difference(angle_l, phase.links[h].angle);
      if (H <= G) M[G * n + H] += K * TrigPoly::trig(S_, Trig::cos, rel);
      if (H != G) {  // within a body the terms cancel in pairs (sin is odd, K symmetric)
        const TrigPoly w = TrigPoly::variable(S_, omega_var(H));
        b[G] += (K * TrigPoly::trig(S_, Trig::sin, rel)) * (w * w);
      }
    }
  }
  for (int G = 0; G < n; ++G)
    for (int H = G + 1; H < n; ++H) M[G * n + H] = M[H * n + G];
  for (int G = 0; G < n; ++G) b[G] += g[G];
  // Christoffel symbols of M, Γ_GHK = ½(∂M_GH/∂φ_K + ∂M_GK/∂φ_H − ∂M_HK/∂φ_G): M_GH depends on φ_G
  // and φ_H only, so Γ_GHK vanishes unless K is G or H, and C_GH vanishes where M_GH does.
  C.assign(n * n, TrigPoly(S_));
  for (int G = 0; G < n; ++G)
    for (int H = 0; H < n; ++H) {
      if (M[G * n + H].is_zero()) continue;
      const std::vector<int> ks = G == H ? std::vector<int>{G} : std::vector<int>{G, H};
      for (int K : ks) {
        const TrigPoly chr =
            0.5 * (diff_angle(M[G * n + H], K) + diff_angle(M[G * n + K], H) - diff_angle(M[H * n + K], G));
        C[G * n + H] += chr * TrigPoly::variable(S_, omega_var(K));
      }
    }
  for (int G = 0; G < n; ++G)
    for (int H = 0; H < n; ++H)
      if (!M[G * n + H].is_zero())
        kinetic_energy +=
            0.5 * ((M[G * n + H] * TrigPoly::variable(S_, omega_var(G))) * TrigPoly::variable(S_, omega_var(H)));
}

TrigPoly BodyFrame::diff_angle(const TrigPoly& p, int h) const {
  TrigPoly d = p.diff_angle(km_.coord[h]);
  for (int c : km_.body_children[h]) d -= p.diff_angle(km_.coord[c]);
  return d;
}

TrigPoly BodyFrame::diff_coordinate(const TrigPoly& p, int k) const { return p.diff_angle(km_.coord[k]); }

std::vector<TrigPoly> BodyFrame::mass_partial(int k) const {
  const int n = km_.n;
  std::vector<TrigPoly> d(n * n, TrigPoly(S_));
  for (int G = 0; G < n; ++G)
    for (int H = 0; H < G; ++H)
      if (beyond(G, k) != beyond(H, k) && !M[G * n + H].is_zero())
        d[G * n + H] = d[H * n + G] = diff_coordinate(M[G * n + H], k);
  return d;
}

TrigPoly BodyFrame::alpha(int k) const { return TrigPoly::variable(S_, phase_.vars.alpha(km_.coord[k])); }

int BodyFrame::omega_var(int k) const { return phase_.vars.omega(km_.coord[k]); }

}  // namespace bipedlqr::gen
