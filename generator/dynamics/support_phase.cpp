#include "generator/dynamics/support_phase.h"

#include <deque>
#include <stdexcept>

namespace bipedlqr::gen {

using sym::Trig;
using sym::TrigPoly;

int SupportPhase::coordinate_index(const std::string& joint) const {
  for (size_t i = 0; i < coordinates.size(); ++i)
    if (coordinates[i] == joint) return static_cast<int>(i);
  return -1;
}

namespace {

struct Edge {
  int other;          // neighbouring table link
  std::string joint;  // joint name
  TrigPoly s_here;    // joint position on this link (from its upper end)
  TrigPoly s_there;   // joint position on the other link
};

}  // namespace

SupportPhase derive_support_phase(const LinkTable& table, int stance_foot) {
  SupportPhase ph;
  const Foot& foot = table.feet.at(stance_foot);
  ph.stance_foot = stance_foot;
  ph.swing_foot = 1 - stance_foot;
  ph.name = foot.name + "_ssp";
  const int nl = static_cast<int>(table.links.size());
  const int n = nl;  // a planar tree with one pinned foot has one coordinate per link

  // Variables: 4 parameters per link and gravity, then q̇, q̈ (and the emitter's ω, α).
  ph.vars.n = n;
  for (const Link& L : table.links) {
    for (auto [prefix, value] : {std::pair<const char*, double>{"mass_", L.mass},
                                 {"inertia_", L.inertia},
                                 {"length_", L.length},
                                 {"com_", L.com}}) {
      ph.vars.param_names.push_back(prefix + L.name);
      ph.vars.param_values.push_back(value);
    }
  }
  ph.vars.param_names.push_back("gravity");
  ph.vars.param_values.push_back(table.gravity);
  ph.space = std::make_shared<sym::TrigSpace>();
  ph.space->num_vars = ph.vars.num_vars();
  ph.space->num_angles = n;
  const sym::TrigSpace& S = *ph.space;
  auto param = [&](int link, int which) { return TrigPoly::variable(S, 4 * link + which); };
  enum { mass = 0, inertia = 1, length = 2, com = 3 };
  const TrigPoly gravity = TrigPoly::variable(S, 4 * nl);

  // Undirected adjacency of the table's tree.
  std::vector<std::vector<Edge>> adj(nl);
  for (int c = 0; c < nl; ++c) {
    const Link& L = table.links[c];
    if (L.parent.empty()) continue;
    int p = table.link_index(L.parent);
    TrigPoly on_child = TrigPoly::constant(S, L.joint_at);
    TrigPoly on_parent = L.parent_at ? TrigPoly::constant(S, *L.parent_at) : param(p, length);
    adj[c].push_back(Edge{p, L.joint, on_child, on_parent});
    adj[p].push_back(Edge{c, L.joint, on_parent, on_child});
  }

  // Re-root at the stance foot: breadth-first from the stance link.
  const int root = table.link_index(foot.link);
  std::vector<std::string> bfs_joints{foot.ankle};
  std::vector<int> phase_of(nl, -1);
  std::vector<TrigPoly> s_in;         // inner joint position on each phase link
  std::vector<TrigPoly> s_on_inner;   // that joint's position on the inner link
  std::vector<std::string> joint_of;  // joint name to the inner link
  {
    std::deque<int> queue{root};
    phase_of[root] = 0;
    ph.links.push_back(PhaseLink{root, -1, -1, {}});
    s_in.push_back(foot.at ? TrigPoly::constant(S, *foot.at) : param(root, length));
    s_on_inner.push_back(TrigPoly::constant(S, 0.0));
    joint_of.push_back(foot.ankle);
    while (!queue.empty()) {
      int l = queue.front();
      queue.pop_front();
      for (const Edge& e : adj[l]) {
        if (phase_of[e.other] >= 0) continue;
        phase_of[e.other] = static_cast<int>(ph.links.size());
        ph.links.push_back(PhaseLink{e.other, phase_of[l], -1, {}});
        s_in.push_back(e.s_there);
        s_on_inner.push_back(e.s_here);
        joint_of.push_back(e.joint);
        bfs_joints.push_back(e.joint);
        queue.push_back(e.other);
      }
    }
  }
  if (static_cast<int>(ph.links.size()) != nl) throw std::logic_error("derive_support_phase: tree is not connected");

  ph.coordinates = foot.coordinates.empty() ? bfs_joints : foot.coordinates;
  for (size_t k = 0; k < ph.links.size(); ++k) {
    PhaseLink& pl = ph.links[k];
    pl.joint = ph.coordinate_index(joint_of[k]);
    pl.angle = pl.inner < 0 ? std::vector<int>(n, 0) : ph.links[pl.inner].angle;
    pl.angle[pl.joint] += 1;
  }

  // Positions: p(s) = p(s_in) + (s − s_in)·(sin φ, −cos φ).
  std::vector<TrigPoly> in_x, in_y;  // inner joint position of each phase link
  auto point = [&](size_t k, const TrigPoly& s, TrigPoly& x, TrigPoly& y) {
    const PhaseLink& pl = ph.links[k];
    TrigPoly arm = s - s_in[k];
    x = in_x[k] + arm * TrigPoly::trig(S, Trig::sin, pl.angle);
    y = in_y[k] - arm * TrigPoly::trig(S, Trig::cos, pl.angle);
  };
  for (size_t k = 0; k < ph.links.size(); ++k) {
    const PhaseLink& pl = ph.links[k];
    TrigPoly x(S), y(S);
    if (pl.inner >= 0) point(static_cast<size_t>(pl.inner), s_on_inner[k], x, y);
    in_x.push_back(x);
    in_y.push_back(y);
  }

  // Levers on each link from its inner joint: to its centre of mass, and to each child's joint.
  std::vector<std::vector<int>> children(nl);
  for (size_t k = 1; k < ph.links.size(); ++k) children[ph.links[k].inner].push_back(static_cast<int>(k));
  std::vector<TrigPoly> to_com, to_joint;  // to_joint[c]: on c's inner link, to c's joint
  for (size_t k = 0; k < ph.links.size(); ++k) {
    to_com.push_back(param(ph.links[k].link, com) - s_in[k]);
    to_joint.push_back(ph.links[k].inner < 0 ? TrigPoly(S) : s_on_inner[k] - s_in[ph.links[k].inner]);
  }
  ph.lever_com = to_com;
  ph.lever_joint = to_joint;
  for (const PhaseLink& pl : ph.links) {
    ph.link_mass.push_back(param(pl.link, mass));
    ph.link_inertia.push_back(param(pl.link, inertia));
  }
  ph.gravity_constant = std::make_unique<TrigPoly>(gravity);
  // Subtree masses and first moments, outermost links first (breadth-first order reversed).
  std::vector<TrigPoly> subtree_mass(nl, TrigPoly(S)), moment(nl, TrigPoly(S));
  ph.coupling.assign(nl, std::vector<TrigPoly>(nl, TrigPoly(S)));
  for (int k = nl - 1; k >= 0; --k) {
    const int l = ph.links[k].link;
    TrigPoly m = param(l, mass), s1 = param(l, mass) * to_com[k];
    TrigPoly kk = param(l, inertia) + param(l, mass) * (to_com[k] * to_com[k]);
    for (int c : children[k]) {
      m += subtree_mass[c];
      s1 += to_joint[c] * subtree_mass[c];
      kk += (to_joint[c] * to_joint[c]) * subtree_mass[c];
    }
    subtree_mass[k] = m;
    moment[k] = s1;
    ph.coupling[k][k] = kk;
  }
  // K_gh = e_g,j S_h for every ancestor g of h (j: the child of g toward h), walking up from h.
  ph.related.assign(nl, std::vector<bool>(nl, false));
  for (int h = 0; h < nl; ++h) {
    ph.related[h][h] = true;
    for (int j = h, g = ph.links[h].inner; g >= 0; j = g, g = ph.links[g].inner) {
      ph.coupling[g][h] = ph.coupling[h][g] = to_joint[j] * moment[h];
      ph.related[g][h] = ph.related[h][g] = true;
    }
  }
  TrigPoly V(S), Mx(S), My(S), M(S);
  for (size_t k = 0; k < ph.links.size(); ++k) {
    const PhaseLink& pl = ph.links[k];
    ph.gravity_moment.push_back(gravity * moment[k]);
    V -= ph.gravity_moment.back() * TrigPoly::trig(S, Trig::cos, pl.angle);
    TrigPoly cx(S), cy(S);
    point(k, param(pl.link, com), cx, cy);
    Mx += param(pl.link, mass) * cx;
    My += param(pl.link, mass) * cy;
    M += param(pl.link, mass);
  }
  ph.potential_energy = std::make_unique<TrigPoly>(V);
  ph.mass_moment_x = std::make_unique<TrigPoly>(Mx);
  ph.mass_moment_y = std::make_unique<TrigPoly>(My);
  ph.total_mass = std::make_unique<TrigPoly>(M);

  // Named points: each coordinate's joint, then the swing foot's ankle.
  auto joint_point = [&](const std::string& joint, TrigPoly& x, TrigPoly& y) {
    for (size_t k = 0; k < ph.links.size(); ++k)
      if (joint_of[k] == joint) {
        x = in_x[k];
        y = in_y[k];
        return;
      }
    throw std::logic_error("derive_support_phase: no joint " + joint);
  };
  for (const std::string& j : ph.coordinates) {
    TrigPoly x(S), y(S);
    joint_point(j, x, y);
    ph.point_names.push_back(j);
    ph.point_x.push_back(x);
    ph.point_y.push_back(y);
  }
  {
    const Foot& swing = table.feet.at(ph.swing_foot);
    int sl = phase_of[table.link_index(swing.link)];
    TrigPoly x(S), y(S);
    point(sl, swing.at ? TrigPoly::constant(S, *swing.at) : param(ph.links[sl].link, length), x, y);
    ph.point_names.push_back(swing.ankle);
    ph.point_x.push_back(x);
    ph.point_y.push_back(y);
  }
  ph.link_top_x.assign(nl, TrigPoly(S));
  ph.link_top_y = ph.link_bottom_x = ph.link_bottom_y = ph.link_top_x;
  for (size_t k = 0; k < ph.links.size(); ++k) {
    int l = ph.links[k].link;
    point(k, TrigPoly::constant(S, 0.0), ph.link_top_x[l], ph.link_top_y[l]);
    point(k, param(l, length), ph.link_bottom_x[l], ph.link_bottom_y[l]);
  }
  return ph;
}

}  // namespace bipedlqr::gen
