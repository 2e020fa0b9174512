#include "generator/dynamics/relabelling.h"

#include <deque>
#include <stdexcept>

namespace bipedlqr::gen {

PhaseTree phase_tree(const LinkTable& table, int stance_foot) {
  const Foot& foot = table.feet.at(stance_foot);
  const int nl = static_cast<int>(table.links.size());
  // The same adjacency, in the same order, as derive_support_phase's.
  struct Edge {
    int other;
    std::string joint;
  };
  std::vector<std::vector<Edge>> adj(nl);
  for (int c = 0; c < nl; ++c) {
    const Link& L = table.links[c];
    if (L.parent.empty()) continue;
    const int p = table.link_index(L.parent);
    adj[c].push_back(Edge{p, L.joint});
    adj[p].push_back(Edge{c, L.joint});
  }
  const int root = table.link_index(foot.link);
  std::vector<std::string> bfs_joints{foot.ankle};
  std::vector<int> outer{root}, inner{-1};
  std::vector<bool> seen(nl, false);
  seen[root] = true;
  std::deque<int> queue{root};
  while (!queue.empty()) {
    const int l = queue.front();
    queue.pop_front();
    for (const Edge& e : adj[l]) {
      if (seen[e.other]) continue;
      seen[e.other] = true;
      bfs_joints.push_back(e.joint);
      outer.push_back(e.other);
      inner.push_back(l);
      queue.push_back(e.other);
    }
  }
  if (static_cast<int>(bfs_joints.size()) != nl) throw std::logic_error("phase_tree: tree is not connected");
  PhaseTree t;
  t.coordinates = foot.coordinates.empty() ? bfs_joints : foot.coordinates;
  for (const std::string& j : t.coordinates)
    for (size_t k = 0; k < bfs_joints.size(); ++k)
      if (bfs_joints[k] == j) {
        t.outer.push_back(outer[k]);
        t.inner.push_back(inner[k]);
      }
  if (t.outer.size() != t.coordinates.size()) throw std::logic_error("phase_tree: a coordinate is not a joint");
  return t;
}

std::vector<int> relabelling(const SupportPhase& from, const PhaseTree& to) {
  const int n = from.n();
  if (static_cast<int>(to.coordinates.size()) != n) throw std::logic_error("relabelling: phases of different sizes");
  // φ of each table link as a combination of from's coordinates.
  std::vector<const std::vector<int>*> angle(from.links.size(), nullptr);
  for (const PhaseLink& pl : from.links) angle.at(static_cast<size_t>(pl.link)) = &pl.angle;
  std::vector<int> R(static_cast<size_t>(n) * n, 0);
  for (int j = 0; j < n; ++j)
    for (int c = 0; c < n; ++c)
      R[j * n + c] = (*angle[to.outer[j]])[c] - (to.inner[j] < 0 ? 0 : (*angle[to.inner[j]])[c]);
  return R;
}

}  // namespace bipedlqr::gen
