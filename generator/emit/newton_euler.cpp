#include "generator/emit/newton_euler.h"

#include <string>

namespace bipedlqr::gen {

std::vector<Expr> newton_euler(FunctionBuilder& fb, const KernelModel& km, const SupportPhase& phase,
                               bool with_acceleration, NamedTemps& temps) {
  sym::Pool& P = fb.pool();
  const int nl = static_cast<int>(phase.links.size());
  auto named = [&](const std::string& name, Expr e) {
    if (e->op == sym::Op::constant || e->op == sym::Op::symbol) return e;
    temps.push_back({"const S " + name, e});
    return fb.symbol("tmp:" + name, name);
  };
  auto cross = [&](Expr s, Expr c, Expr x, Expr y) { return P.add(P.mul(s, y), P.mul(c, x)); };  // u × (x, y)
  std::vector<Expr> ax(nl), ay(nl), Ax(nl), Ay(nl), s(nl), c(nl), alpha(nl);
  std::vector<std::vector<int>> children(nl);
  for (int l = 1; l < nl; ++l) children[phase.links[l].inner].push_back(l);
  for (int l = 0; l < nl; ++l) {
    const PhaseLink& pl = phase.links[l];
    const int B = km.body_of_link[l];
    s[l] = fb.trig(Trig::sin, pl.angle);
    c[l] = fb.trig(Trig::cos, pl.angle);
    const Expr w = B < 0 ? P.zero() : fb.omega(B);
    alpha[l] = B < 0 || !with_acceleration ? P.zero() : fb.alpha(B);
    const Expr w2 = P.mul(w, w);
    Ax[l] = P.sub(P.mul(alpha[l], c[l]), P.mul(w2, s[l]));
    Ay[l] = P.add(P.mul(alpha[l], s[l]), P.mul(w2, c[l]));
    if (B >= 0) Ax[l] = named("Ax" + std::to_string(l), Ax[l]), Ay[l] = named("Ay" + std::to_string(l), Ay[l]);
    if (pl.inner < 0) {
      ax[l] = P.zero(), ay[l] = fb.to_expr(*phase.gravity_constant);
    } else {
      const Expr e = fb.to_expr(phase.lever_joint[l]);
      ax[l] = named("ax" + std::to_string(l), P.add(ax[pl.inner], P.mul(e, Ax[pl.inner])));
      ay[l] = named("ay" + std::to_string(l), P.add(ay[pl.inner], P.mul(e, Ay[pl.inner])));
    }
  }
  std::vector<Expr> Fx(nl), Fy(nl), N(nl);
  for (int l = nl - 1; l >= 0; --l) {
    const Expr m = fb.to_expr(phase.link_mass[l]), lc = fb.to_expr(phase.lever_com[l]);
    const Expr acx = P.add(ax[l], P.mul(lc, Ax[l])), acy = P.add(ay[l], P.mul(lc, Ay[l]));
    std::vector<Expr> fx{P.mul(m, acx)}, fy{P.mul(m, acy)};
    std::vector<Expr> moment{P.mul(fb.to_expr(phase.link_inertia[l]), alpha[l]),
                             P.mul({lc, m, cross(s[l], c[l], acx, acy)})};
    for (int ch : children[l]) {
      fx.push_back(Fx[ch]);
      fy.push_back(Fy[ch]);
      moment.push_back(N[ch]);
      moment.push_back(P.mul(fb.to_expr(phase.lever_joint[ch]), cross(s[l], c[l], Fx[ch], Fy[ch])));
    }
    Fx[l] = named("Fx" + std::to_string(l), P.add(fx));
    Fy[l] = named("Fy" + std::to_string(l), P.add(fy));
    N[l] = named("N" + std::to_string(l), P.add(moment));
  }
  std::vector<Expr> tau(km.n, P.zero());
  for (int l = 0; l < nl; ++l)
    if (km.kernel_of[phase.links[l].joint] >= 0) tau[km.kernel_of[phase.links[l].joint]] = N[l];
  return tau;
}

}  // namespace bipedlqr::gen
