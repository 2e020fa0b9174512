#include "generator/emit/tree_sums.h"

namespace bipedlqr::gen {

Expr Congruence::memo(std::map<std::pair<int, int>, Expr>& cache, int a, int b, const char* kind,
                      const std::function<std::vector<Expr>()>& terms) {
  const auto it = cache.find({a, b});
  if (it != cache.end()) return it->second;
  std::vector<Expr> t;
  for (Expr e : terms())
    if (e != fb_.pool().zero()) t.push_back(e);
  Expr e = fb_.pool().zero();
  if (t.size() == 1) e = t[0];
  if (t.size() > 1) {
    const std::string name = kind + tag_ + "_" + std::to_string(a) + "_" + std::to_string(b);
    temps_.push_back({"const S " + name, fb_.pool().add(t)});
    e = fb_.symbol("tmp:" + name, name);
  }
  return cache[{a, b}] = e;
}

std::vector<Expr> subtree_exprs(FunctionBuilder& fb, const KernelModel& km, const std::vector<Expr>& v,
                                const std::string& tag, NamedTemps& temps) {
  const int n = km.n;
  std::vector<Expr> out(n, nullptr);
  std::function<Expr(int)> at = [&](int i) -> Expr {
    if (out[i]) return out[i];
    std::vector<Expr> t;
    if (v[i] != fb.pool().zero()) t.push_back(v[i]);
    for (int c : km.body_children[i])
      if (Expr e = at(c); e != fb.pool().zero()) t.push_back(e);
    Expr e = fb.pool().zero();
    if (t.size() == 1) e = t[0];
    if (t.size() > 1) {
      const std::string name = tag + "_" + std::to_string(i);
      temps.push_back({"const S " + name, fb.pool().add(t)});
      e = fb.symbol("tmp:" + name, name);
    }
    return out[i] = e;
  };
  for (int i = 0; i < n; ++i) at(i);
  return out;
}

}  // namespace bipedlqr::gen
