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

  auto time_derivative = [&](const TrigPoly& p) {
    TrigPoly d(S);
    for (int i = 0; i < n; ++i) d += p.diff_angle(i) * TrigPoly::variable(S, ph.vars.qd(i));
    return d;
  };

  TrigPoly T(S), V(S), Mx(S), My(S), M(S);
  for (size_t k = 0; k < ph.links.size(); ++k) {
    const PhaseLink& pl = ph.links[k];
    const int l = pl.link;
    TrigPoly cx(S), cy(S);
    point(k, param(l, com), cx, cy);
    TrigPoly vx = time_derivative(cx), vy = time_derivative(cy);
    TrigPoly omega(S);
    for (int i = 0; i < n; ++i)
      if (pl.angle[i]) omega += TrigPoly::variable(S, ph.vars.qd(i), pl.angle[i]);
    T += 0.5 * (param(l, mass) * (vx * vx + vy * vy) + param(l, inertia) * (omega * omega));
    V += param(l, mass) * gravity * cy;
    Mx += param(l, mass) * cx;
    My += param(l, mass) * cy;
    M += param(l, mass);
  }

  // D(q) = ∂²T/∂q̇², Christoffel C, g = ∂V/∂q (thesis eq. 8).
  ph.mass_matrix.assign(n * n, TrigPoly(S));
  for (int i = 0; i < n; ++i) {
    TrigPoly dTi = T.diff_var(ph.vars.qd(i));
    for (int j = 0; j <= i; ++j) {
      ph.mass_matrix[i * n + j] = dTi.diff_var(ph.vars.qd(j));
      ph.mass_matrix[j * n + i] = ph.mass_matrix[i * n + j];
    }
  }
  std::vector<std::vector<TrigPoly>> dD(n);  // dD[k][i*n+j] = ∂D_ij/∂q_k
  for (int k = 0; k < n; ++k)
    for (int e = 0; e < n * n; ++e) dD[k].push_back(ph.mass_matrix[e].diff_angle(k));
  ph.coriolis_matrix.assign(n * n, TrigPoly(S));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        TrigPoly c = 0.5 * (dD[k][i * n + j] + dD[j][i * n + k] - dD[i][j * n + k]);
        ph.coriolis_matrix[i * n + j] += c * TrigPoly::variable(S, ph.vars.qd(k));
      }
  for (int i = 0; i < n; ++i) {
    ph.gravity.push_back(V.diff_angle(i));
    TrigPoly b = ph.gravity[i];
    for (int j = 0; j < n; ++j) b += ph.coriolis_matrix[i * n + j] * TrigPoly::variable(S, ph.vars.qd(j));
    ph.bias.push_back(b);
  }
  ph.kinetic_energy = std::make_unique<TrigPoly>(T);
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
