#include "generator/emit/trig_table.h"

#include <cstdlib>

namespace bipedlqr::gen {

using sym::Trig;

TrigTable::TrigTable(sym::Pool& pool, std::vector<std::string> angle_text)
    : pool_(pool), angle_text_(std::move(angle_text)) {}

std::string TrigTable::name(Trig kind, const std::vector<std::int8_t>& combo) {
  std::string s = kind == Trig::cos ? "c" : "s";
  bool first = true;
  for (size_t i = 0; i < combo.size(); ++i) {
    for (int r = 0; r < std::abs(combo[i]); ++r) {
      if (!first) s += combo[i] > 0 ? "p" : "m";
      s += std::to_string(i);
      first = false;
    }
  }
  return s;
}

sym::Expr TrigTable::value(Trig kind, const std::vector<std::int8_t>& combo) {
  needed_.insert({combo, kind});
  std::string n = name(kind, combo);
  sym::Expr e = pool_.symbol("trig:" + n);
  symbols_.emplace(n, e);
  return e;
}

void TrigTable::declare(std::map<int, std::string>& text) const {
  for (const auto& [n, e] : symbols_) text[e->symbol] = n;
}

std::map<int, std::string> TrigTable::symbol_text() const {
  std::map<int, std::string> t;
  declare(t);
  return t;
}

void TrigTable::emit(CsePrinter& out) const {
  // Every prefix along each needed combination's path, with the kinds each must provide.
  // A node needs both cos and sin if it has a child; otherwise only the kinds asked for.
  using Combo = std::vector<std::int8_t>;
  std::map<Combo, std::set<Trig>> need;           // kinds required at each trie node
  std::map<Combo, std::pair<Combo, int>> parent;  // node → (parent, signed step coordinate)
  for (const auto& [combo, kind] : needed_) {
    need[combo].insert(kind);
    Combo cur(combo.size(), 0);
    Combo prev = cur;
    bool started = false;
    for (size_t i = 0; i < combo.size(); ++i) {
      int steps = std::abs(combo[i]);
      for (int r = 0; r < steps; ++r) {
        cur[i] = static_cast<std::int8_t>(cur[i] + (combo[i] > 0 ? 1 : -1));
        if (started) {
          parent[cur] = {prev, combo[i] > 0 ? static_cast<int>(i) + 1 : -(static_cast<int>(i) + 1)};
          need[prev].insert(Trig::cos);
          need[prev].insert(Trig::sin);
        }
        started = true;
        prev = cur;
      }
    }
  }
  // A step from parent P by ±q_j needs cos and sin of q_j; a single coordinate is its own root.
  std::map<int, std::set<Trig>> joint_need;
  for (const auto& [node, kinds] : need) {
    auto pit = parent.find(node);
    if (pit == parent.end()) {  // a root: exactly one coordinate with coefficient 1
      int j = 0;
      while (node[j] == 0) ++j;
      for (Trig k : kinds) joint_need[j].insert(k);
    } else {
      int j = std::abs(pit->second.second) - 1;
      joint_need[j].insert(Trig::cos);
      joint_need[j].insert(Trig::sin);
    }
  }
  // One sin_cos call (sin_cos.h) per coordinate; a coordinate needing one kind only takes that member.
  for (const auto& [j, kinds] : joint_need) {
    Combo e(angle_text_.size(), 0);
    e[j] = 1;
    const std::string call = "sin_cos(" + angle_text_[j] + ")";
    if (kinds.size() == 2)
      out.line("const auto [" + name(Trig::sin, e) + ", " + name(Trig::cos, e) + "] = " + call + ";",
               OpCount{0, 0, 0, 1});
    else
      for (Trig k : kinds)
        out.line("const S " + name(k, e) + " = " + call + (k == Trig::cos ? ".cos;" : ".sin;"), OpCount{0, 0, 0, 1});
  }
  // Shorter combinations first (parents precede children), then lexicographic.
  std::vector<Combo> order;
  for (const auto& [node, kinds] : need)
    if (parent.count(node)) order.push_back(node);
  auto weight = [](const Combo& c) {
    int w = 0;
    for (auto v : c) w += std::abs(v);
    return w;
  };
  std::stable_sort(order.begin(), order.end(), [&](const Combo& a, const Combo& b) { return weight(a) < weight(b); });
  for (const Combo& node : order) {
    const auto& [p, step] = parent.at(node);
    int j = std::abs(step) - 1;
    bool plus = step > 0;
    Combo e(angle_text_.size(), 0);
    e[j] = 1;
    std::string cp = name(Trig::cos, p), sp = name(Trig::sin, p), cj = name(Trig::cos, e), sj = name(Trig::sin, e);
    for (Trig k : need.at(node)) {
      std::string rhs = k == Trig::cos ? cp + "*" + cj + (plus ? " - " : " + ") + sp + "*" + sj
                                       : sp + "*" + cj + (plus ? " + " : " - ") + cp + "*" + sj;
      out.line("const S " + name(k, node) + " = " + rhs + ";", OpCount{1, 2, 0, 0});
    }
  }
}

}  // namespace bipedlqr::gen
