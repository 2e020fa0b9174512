#include "generator/emit/unrolled_ldlt.h"

#include <algorithm>
#include <set>

namespace bipedlqr::gen {

std::string matrix_entry_name(const std::string& prefix, int i, int j, int n) {
  return prefix + std::to_string(i) + (n > 10 ? "_" : "") + std::to_string(j);
}

UnrolledLdlt::UnrolledLdlt(int n, std::function<std::string(int, int)> entry, std::function<bool(int, int)> zero)
    : n_(n),
      entry_(std::move(entry)),
      zero_(std::move(zero)),
      nz_(n, std::vector<bool>(n, false)),
      ld_(n, std::vector<std::string>(n)) {}

void UnrolledLdlt::factor(CsePrinter& pr) {
  order_pivots();
  std::string order;
  for (int r = 0; r < n_; ++r) order += (r ? ", " : "") + std::to_string(order_[r]);
  pr.line("// P M Pᵀ = L diag(d) Lᵀ, straight-line; pivot order " + order + ".");
  for (int c = 0; c < n_; ++c) {
    const int j = order_[c];
    std::string dj = entry_(j, j);
    OpCount ops;
    for (int k = 0; k < c; ++k)
      if (nz_[c][k]) {
        dj += " - " + l_name(c, k) + "*" + ld_[c][k];
        ++ops.add, ++ops.mul;
      }
    pr.line("const S d" + std::to_string(j) + " = " + dj + ";", ops);
    pr.line("const S inv_d" + std::to_string(j) + " = S(1)/d" + std::to_string(j) + ";", OpCount{0, 0, 1, 0});
    for (int r = c + 1; r < n_; ++r) {
      const int i = order_[r];
      std::string s = zero_at(r, c) ? "" : entry_(std::max(i, j), std::min(i, j));
      OpCount o;
      for (int k = 0; k < c; ++k)
        if (nz_[r][k] && nz_[c][k]) {
          s += (s.empty() ? "-" : " - ") + l_name(r, k) + "*" + ld_[c][k];
          ++o.add, ++o.mul;
        }
      if (s.empty()) continue;  // stays a structural zero
      nz_[r][c] = true;
      if (o.add > 0) {
        ld_[r][c] = name("Ld", i, j);
        pr.line("const S " + ld_[r][c] + " = " + s + ";", o);
      } else {
        ld_[r][c] = s;
      }
      pr.line("const S " + l_name(r, c) + " = " + ld_[r][c] + "*inv_d" + std::to_string(j) + ";", OpCount{0, 1, 0, 0});
    }
  }
}

std::pair<std::vector<std::string>, OpCount> UnrolledLdlt::solve(const std::vector<std::string>& r,
                                                                 const std::vector<std::string>& target,
                                                                 const std::vector<std::string>& ref,
                                                                 const std::string& tmp) const {
  std::vector<std::string> lines, y(n_), x(n_);  // by pivot position
  OpCount ops;
  for (int p = 0; p < n_; ++p) {  // L y = P r
    const int i = order_[p];
    std::string s = r[i];
    int terms = 0;
    for (int k = 0; k < p; ++k)
      if (nz_[p][k] && !y[k].empty()) {
        s += (s.empty() ? "-" : " - ") + l_name(p, k) + "*" + y[k];
        ++ops.add, ++ops.mul, ++terms;
      }
    if (terms == 0) {
      y[p] = s;
      continue;
    }
    y[p] = tmp + std::to_string(i);
    lines.push_back("const S " + y[p] + " = " + s + ";");
  }
  for (int p = n_ - 1; p >= 0; --p) {  // Lᵀ P x = diag(d)⁻¹ y
    const int i = order_[p];
    std::string s;
    if (!y[p].empty()) {
      s = y[p] + "*inv_d" + std::to_string(i);
      ++ops.mul;
    }
    for (int k = p + 1; k < n_; ++k)
      if (nz_[k][p] && !x[k].empty()) {
        s += (s.empty() ? "-" : " - ") + l_name(k, p) + "*" + x[k];
        ++ops.add, ++ops.mul;
      }
    lines.push_back(target[i] + " = " + (s.empty() ? "S(0)" : s) + ";");
    if (!s.empty()) x[p] = ref[i];
  }
  return {lines, ops};
}

std::string UnrolledLdlt::name(const std::string& prefix, int i, int j) const {
  return matrix_entry_name(prefix, i, j, n_);
}

std::string UnrolledLdlt::l_name(int r, int c) const { return name("L", order_[r], order_[c]); }

bool UnrolledLdlt::zero_at(int r, int c) const {
  const int i = order_[r], j = order_[c];
  return zero_(std::max(i, j), std::min(i, j));
}

// Minimum degree on the graph of the non-zeros, with the fill-in of each elimination. Among pivots
// of equal degree, one whose diagonal no earlier pivot has updated comes first: its d is M_jj
// itself, so it starts no chain of dependent divisions (and inv_d is a compile-time constant when
// M_jj is, as on the body-frame diagonal); then the lower index.
void UnrolledLdlt::order_pivots() {
  std::vector<std::set<int>> adj(n_);
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < i; ++j)
      if (!zero_(i, j)) adj[i].insert(j), adj[j].insert(i);
  std::vector<bool> done(n_, false), updated(n_, false);
  order_.clear();
  for (int step = 0; step < n_; ++step) {
    int best = -1;
    for (int v = 0; v < n_; ++v) {
      if (done[v]) continue;
      if (best < 0 || adj[v].size() < adj[best].size() ||
          (adj[v].size() == adj[best].size() && updated[best] && !updated[v]))
        best = v;
    }
    for (int a : adj[best])
      for (int b : adj[best])
        if (a != b) adj[a].insert(b);
    for (int a : adj[best]) adj[a].erase(best), updated[a] = true;
    done[best] = true;
    order_.push_back(best);
  }
}

}  // namespace bipedlqr::gen
