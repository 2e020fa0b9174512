#include "generator/emit/body_frame.h"

#include <cmath>
#include <map>
#include <utility>

namespace bipedlqr::gen {

using sym::TrigPoly;

namespace {

// A sum of TrigPolys with signs. A term whose coefficient cancels to within the rounding of the
// parts that met in it (|sum| <= 1e-12 · Σ|part|) is dropped, as an exact cancellation would drop
// it; with the link parameters still symbols, coefficients are small dyadic numbers and cancel
// exactly, so this only matters for link positions given as numbers.
class TermSum {
 public:
  explicit TermSum(const sym::TrigSpace& s) : space_(&s) {}
  void add(const TrigPoly& p, double sign) {
    for (const auto& [k, c] : p.terms()) {
      auto& e = acc_[k];
      e.first += sign * c;
      e.second += std::abs(c);
    }
  }
  TrigPoly result() const {
    TrigPoly r(*space_);
    for (const auto& [k, e] : acc_)
      if (std::abs(e.first) > 1e-12 * e.second) r.add_term(k, e.first);
    return r;
  }

 private:
  const sym::TrigSpace* space_;
  std::map<sym::TermKey, std::pair<double, double>> acc_;  // key → (sum, Σ|part|)
};

}  // namespace

BodyFrame::BodyFrame(const SupportPhase& phase, const KernelModel& km) : phase_(phase), km_(km), S_(*phase.space) {
  const int n = km.n;
  const PhaseVariables& V = phase.vars;
  for (int k = 0; k < n; ++k) {
    const int b = km.body_parent[k];
    TrigPoly w = TrigPoly::variable(S_, V.omega(km.coord[k])), a = TrigPoly::variable(S_, V.alpha(km.coord[k]));
    if (b >= 0) {
      w -= TrigPoly::variable(S_, V.omega(km.coord[b]));
      a -= TrigPoly::variable(S_, V.alpha(km.coord[b]));
    }
    rate_w_.push_back(w);
    rate_a_.push_back(a);
  }
  const int pn = phase.n();
  auto with_children = [&](int g) {
    std::vector<std::pair<int, double>> v{{g, 1.0}};
    for (int c : km.body_children[g]) v.push_back({c, -1.0});
    return v;
  };
  for (int g = 0; g < n; ++g)
    for (int h = 0; h < n; ++h) {
      TermSum sum(S_);
      for (auto [i, si] : with_children(g))
        for (auto [j, sj] : with_children(h)) sum.add(phase.mass_matrix[km.coord[i] * pn + km.coord[j]], si * sj);
      M.push_back(sum.result());
    }
  std::vector<TrigPoly> bk;
  for (int i = 0; i < n; ++i) bk.push_back(kernel(phase.bias[km.coord[i]]));
  for (int g = 0; g < n; ++g) b.push_back(rates(force(bk, g)));
}

TrigPoly BodyFrame::kernel(const TrigPoly& p) const {
  return p.substitute(std::vector<double>(S_.num_vars, 0.0), km_.locked_rate);
}

TrigPoly BodyFrame::rates(const TrigPoly& p0) const {
  const PhaseVariables& V = phase_.vars;
  TermSum sum(S_);
  const TrigPoly p = kernel(p0);
  for (const auto& [key, c] : p.terms()) {
    sym::TermKey base = key;
    std::vector<std::pair<const TrigPoly*, int>> factors;
    for (int k = 0; k < km_.n; ++k) {
      const int pk = km_.coord[k];
      for (auto [var, lin] : {std::pair<int, const TrigPoly*>{V.qd(pk), &rate_w_[k]}, {V.qdd(pk), &rate_a_[k]}})
        if (base.exps[var]) {
          factors.push_back({lin, base.exps[var]});
          base.exps[var] = 0;
        }
    }
    TrigPoly t(S_);
    t.add_term(base, c);
    for (auto [lin, e] : factors)
      for (int r = 0; r < e; ++r) t = t * *lin;
    sum.add(t, 1.0);
  }
  return sum.result();
}

TrigPoly BodyFrame::force(const std::vector<TrigPoly>& f, int g) const {
  TermSum sum(S_);
  sum.add(f[g], 1.0);
  for (int c : km_.body_children[g]) sum.add(f[c], -1.0);
  return sum.result();
}

TrigPoly BodyFrame::diff_angle(const TrigPoly& p, int h) const {
  TermSum sum(S_);
  sum.add(p.diff_angle(km_.coord[h]), 1.0);
  for (int c : km_.body_children[h]) sum.add(p.diff_angle(km_.coord[c]), -1.0);
  return sum.result();
}

TrigPoly BodyFrame::alpha(int k) const { return TrigPoly::variable(S_, phase_.vars.alpha(km_.coord[k])); }

int BodyFrame::omega_var(int k) const { return phase_.vars.omega(km_.coord[k]); }

}  // namespace bipedlqr::gen
