// An independent numeric model of a planar tree, written for the tests from the link table alone:
// it re-roots the tree at the stance foot by itself, places every point by walking from the foot,
// and forms D = Σ m JᵥᵀJᵥ + I J_ωᵀJ_ω from the planar point Jacobian ∂p/∂q_k = e_z × (p − p_k)
// (composite-rigid-body style), g_i = Σ m g ∂y/∂q_i. Templated so that the complex-step method
// gives exact first derivatives (for C q̇ = Ḋ q̇ − ½ ∂(q̇ᵀ D q̇)/∂q).
#pragma once

#include <array>
#include <cmath>
#include <complex>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "generator/model/link_table.h"

namespace reference {

using bipedlqr::gen::LinkTable;
using std::cos;
using std::sin;

template <typename T>
struct Vec2 {
  T x, y;
};

class PlanarTree {
 public:
  PlanarTree(const LinkTable& t, int stance_foot, const std::vector<std::string>& coordinates)
      : table_(t), coords_(coordinates) {
    const auto& foot = t.feet[stance_foot];
    n_ = static_cast<int>(t.links.size());
    // Neighbours: (link, joint name, position on this link, position on the neighbour).
    struct Nb {
      int other;
      std::string joint;
      double here, there;
    };
    std::vector<std::vector<Nb>> nb(n_);
    for (int c = 0; c < n_; ++c) {
      const auto& L = t.links[c];
      if (L.parent.empty()) continue;
      int p = t.link_index(L.parent);
      double on_parent = L.parent_at ? *L.parent_at : t.links[p].length;
      nb[c].push_back({p, L.joint, L.joint_at, on_parent});
      nb[p].push_back({c, L.joint, on_parent, L.joint_at});
    }
    inner_.assign(n_, -1);
    joint_.assign(n_, -1);
    s_in_.assign(n_, 0);
    s_on_inner_.assign(n_, 0);
    int root = t.link_index(foot.link);
    s_in_[root] = foot.at ? *foot.at : t.links[root].length;
    joint_[root] = index_of(foot.ankle);
    order_.push_back(root);
    std::vector<bool> seen(n_, false);
    seen[root] = true;
    for (size_t k = 0; k < order_.size(); ++k) {
      int l = order_[k];
      for (const Nb& e : nb[l]) {
        if (seen[e.other]) continue;
        seen[e.other] = true;
        inner_[e.other] = l;
        joint_[e.other] = index_of(e.joint);
        s_in_[e.other] = e.there;
        s_on_inner_[e.other] = e.here;
        order_.push_back(e.other);
      }
    }
    const auto& swing = t.feet[1 - stance_foot];
    swing_link_ = t.link_index(swing.link);
    swing_at_ = swing.at ? *swing.at : t.links[swing_link_].length;
  }

  int n() const { return n_; }

  // Absolute angle of each link and whether coordinate k lies on its path from the foot.
  template <typename T>
  void angles(const T* q, std::vector<T>& phi, std::vector<std::vector<bool>>& on_path) const {
    phi.assign(n_, T(0));
    on_path.assign(n_, std::vector<bool>(n_, false));
    for (int l : order_) {
      if (inner_[l] >= 0) {
        phi[l] = phi[inner_[l]];
        on_path[l] = on_path[inner_[l]];
      }
      phi[l] += q[joint_[l]];
      on_path[l][joint_[l]] = true;
    }
  }

  // Position of the point at distance s from the upper end of link l; also the joints' positions.
  template <typename T>
  Vec2<T> point(const T* q, int l, double s, std::vector<Vec2<T>>* joint_pos = nullptr) const {
    std::vector<T> phi;
    std::vector<std::vector<bool>> on;
    angles(q, phi, on);
    std::vector<Vec2<T>> in(n_, Vec2<T>{T(0), T(0)});
    for (int k : order_) {
      if (inner_[k] >= 0) {
        int i = inner_[k];
        T arm = T(s_on_inner_[k] - s_in_[i]);
        in[k] = {in[i].x + arm * sin(phi[i]), in[i].y - arm * cos(phi[i])};
      }
    }
    if (joint_pos) {
      joint_pos->assign(n_, Vec2<T>{T(0), T(0)});
      for (int k : order_) (*joint_pos)[joint_[k]] = in[k];
    }
    T arm = T(s - s_in_[l]);
    return {in[l].x + arm * sin(phi[l]), in[l].y - arm * cos(phi[l])};
  }

  template <typename T>
  std::vector<T> mass_matrix(const T* q) const {
    std::vector<T> D(n_ * n_, T(0));
    std::vector<T> phi;
    std::vector<std::vector<bool>> on;
    angles(q, phi, on);
    std::vector<Vec2<T>> jp;
    for (int l = 0; l < n_; ++l) {
      const auto& L = table_.links[l];
      Vec2<T> c = point(q, l, L.com, &jp);
      std::vector<Vec2<T>> J(n_, Vec2<T>{T(0), T(0)});
      for (int k = 0; k < n_; ++k)
        if (on[l][k]) J[k] = {-(c.y - jp[k].y), c.x - jp[k].x};  // e_z × (c − p_k)
      for (int i = 0; i < n_; ++i)
        for (int j = 0; j < n_; ++j)
          D[i * n_ + j] += L.mass * (J[i].x * J[j].x + J[i].y * J[j].y) + (on[l][i] && on[l][j] ? T(L.inertia) : T(0));
    }
    return D;
  }

  template <typename T>
  T potential(const T* q) const {
    T V(0);
    for (int l = 0; l < n_; ++l) V += table_.links[l].mass * table_.gravity * point(q, l, table_.links[l].com).y;
    return V;
  }

  // g = ∂V/∂q and C q̇ by the complex step (exact to rounding).
  std::vector<double> gravity(const double* q) const {
    std::vector<double> g(n_);
    for (int k = 0; k < n_; ++k) {
      std::vector<std::complex<double>> qc(q, q + n_);
      qc[k] += std::complex<double>(0, kStep);
      g[k] = potential(qc.data()).imag() / kStep;
    }
    return g;
  }
  std::vector<double> coriolis_times_qd(const double* q, const double* qd) const {
    std::vector<double> out(n_, 0.0);
    for (int k = 0; k < n_; ++k) {
      std::vector<std::complex<double>> qc(q, q + n_);
      qc[k] += std::complex<double>(0, kStep);
      auto Dk = mass_matrix(qc.data());
      // (∂D/∂q_k q̇_k) q̇ and −½ q̇ᵀ ∂D/∂q_k q̇
      double quad = 0;
      for (int i = 0; i < n_; ++i)
        for (int j = 0; j < n_; ++j) {
          double dDij = Dk[i * n_ + j].imag() / kStep;
          out[i] += dDij * qd[k] * qd[j];
          quad += qd[i] * dDij * qd[j];
        }
      out[k] -= 0.5 * quad;
    }
    return out;
  }
  Vec2<double> swing_foot(const double* q) const { return point(q, swing_link_, swing_at_); }

 private:
  static constexpr double kStep = 1e-30;
  int index_of(const std::string& joint) const {
    for (size_t i = 0; i < coords_.size(); ++i)
      if (coords_[i] == joint) return static_cast<int>(i);
    throw std::runtime_error("reference::PlanarTree: joint " + joint + " is not a coordinate");
  }
  const LinkTable& table_;
  std::vector<std::string> coords_;
  int n_ = 0;
  std::vector<int> order_, inner_, joint_;
  std::vector<double> s_in_, s_on_inner_;
  int swing_link_ = -1;
  double swing_at_ = 0;
};

}  // namespace reference
