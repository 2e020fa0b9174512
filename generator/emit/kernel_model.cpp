#include "generator/emit/kernel_model.h"

#include <set>
#include <stdexcept>

namespace bipedlqr::gen {

KernelModel make_kernel_model(const LinkTable& table, const SupportPhase& phase, const VariantSpec& spec,
                              const EmitOptions& opt) {
  const int pn = phase.n();
  // Validate the passive set against this phase.
  std::set<std::string> seen;
  for (const std::string& j : spec.passive) {
    if (phase.coordinate_index(j) < 0) {
      bool is_joint = false;
      for (const Foot& f : table.feet) is_joint |= (f.ankle == j);
      for (const Link& L : table.links) is_joint |= (L.joint == j);
      throw std::invalid_argument(is_joint ? "joint '" + j + "' is not a joint of the " + phase.name +
                                                 " support phase (the swing foot's ankle is not a joint)"
                                           : "unknown joint '" + j + "'");
    }
    if (!seen.insert(j).second) throw std::invalid_argument("joint '" + j + "' is listed twice in the passive set");
  }
  if (spec.kind != VariantKind::full && spec.passive.empty())
    throw std::invalid_argument("variant " + spec.name + ": a free or locked variant needs a passive joint");
  if (static_cast<int>(spec.passive.size()) >= pn)
    throw std::invalid_argument("variant " + spec.name + ": the passive set holds every joint; nothing is actuated");

  KernelModel km;
  km.phase = &phase;
  km.kernel_of.assign(pn, -1);
  km.lock_of.assign(pn, -1);
  std::vector<bool> passive(pn, false);
  for (const std::string& j : spec.passive) passive[phase.coordinate_index(j)] = true;
  for (int i = 0; i < pn; ++i) {
    if (spec.kind == VariantKind::locked && passive[i]) {
      km.lock_of[i] = km.num_lock++;
      continue;
    }
    km.kernel_of[i] = km.n++;
    km.coord.push_back(i);
  }
  for (int k = 0; k < km.n; ++k)
    if (!(spec.kind == VariantKind::free && passive[km.coord[k]])) km.input_coord.push_back(k);
  km.m = static_cast<int>(km.input_coord.size());
  for (int i = 0; i < pn; ++i)
    km.angle_text.push_back(km.lock_of[i] >= 0 ? "p[" + std::to_string(km.lock_of[i]) + "]"
                                               : "q[" + std::to_string(km.kernel_of[i]) + "]");
  const PhaseVariables& V = phase.vars;
  km.subst_value.assign(phase.space->num_vars, 0.0);
  km.subst.assign(phase.space->num_vars, false);
  if (!opt.symbolic_parameters)
    for (int v = 0; v < V.num_params(); ++v) km.subst_value[v] = V.param_values[v], km.subst[v] = true;
  km.locked_rate.assign(phase.space->num_vars, false);
  for (int i = 0; i < pn; ++i)
    if (km.lock_of[i] >= 0)  // a locked joint does not move
      km.subst[V.qd(i)] = km.subst[V.qdd(i)] = km.locked_rate[V.qd(i)] = km.locked_rate[V.qdd(i)] = true;

  // Bodies: each link belongs to the body of the nearest unlocked joint on its way to the stance
  // foot (the ground when the stance ankle is locked and no unlocked joint lies between).
  {
    const int nl = static_cast<int>(phase.links.size());
    std::vector<int>& body_of_link = km.body_of_link;
    body_of_link.assign(nl, -1);
    for (int l = 0; l < nl; ++l) {  // breadth-first: inner links first
      const PhaseLink& pl = phase.links[l];
      body_of_link[l] = km.lock_of[pl.joint] < 0 ? km.kernel_of[pl.joint] : pl.inner < 0 ? -1 : body_of_link[pl.inner];
    }
    km.body_parent.assign(km.n, -1);
    km.body_children.assign(km.n, {});
    km.body_links.assign(km.n, "");
    for (int l = 0; l < nl; ++l) {
      const PhaseLink& pl = phase.links[l];
      const int b = body_of_link[l];
      if (b >= 0) km.body_links[b] += (km.body_links[b].empty() ? "" : ", ") + table.links[pl.link].name;
      if (km.lock_of[pl.joint] >= 0) continue;
      const int k = km.kernel_of[pl.joint];
      km.body_order.push_back(k);
      km.body_parent[k] = pl.inner < 0 ? -1 : body_of_link[pl.inner];
      if (km.body_parent[k] >= 0) km.body_children[km.body_parent[k]].push_back(k);
    }
  }
  return km;
}

}  // namespace bipedlqr::gen
