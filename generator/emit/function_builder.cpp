#include "generator/emit/function_builder.h"

#include <cctype>
#include <stdexcept>
#include <string_view>
#include <unordered_map>

namespace bipedlqr::gen {

Expr FunctionBuilder::to_expr(const TrigPoly& p0) {
  TrigPoly p = p0.substitute(km_.subst_value, km_.subst);
  const PhaseVariables& V = km_.phase->vars;
  auto var_expr = [&](int v) -> Expr {
    if (v < V.num_params()) return symbol("p:" + std::to_string(v), "p[" + std::to_string(km_.num_lock + v) + "]");
    if (v < V.qdd(0)) return qd(v - V.qd(0));
    if (v < V.omega(0)) return qdd(v - V.qdd(0));
    const bool is_omega = v < V.alpha(0);
    const int k = km_.kernel_of[v - (is_omega ? V.omega(0) : V.alpha(0))];
    if (k < 0) throw std::logic_error("to_expr: the rate of a locked body");
    return is_omega ? omega(k) : alpha(k);
  };
  // Split each term into (trig factor, parameter monomial, motion monomial).
  struct Part {
    Expr trig, motion, coef;
  };
  std::vector<Part> parts;
  for (const auto& [k, c] : p.terms()) {
    std::vector<Expr> params{pool_.constant(c)}, motion;
    for (int v = 0; v < static_cast<int>(k.exps.size()); ++v)
      if (k.exps[v]) (v < V.num_params() ? params : motion).push_back(pool_.pow(var_expr(v), k.exps[v]));
    Expr t = k.trig == Trig::one ? pool_.one() : trig_.value(k.trig, k.combo);
    parts.push_back({t, pool_.mul(motion), pool_.mul(params)});
  }
  std::map<std::size_t, std::vector<const Part*>> by_trig, by_motion;
  for (const Part& pt : parts) {
    by_trig[pt.trig->id].push_back(&pt);
    by_motion[pt.motion->id].push_back(&pt);
  }
  const bool trig_first = by_trig.size() <= by_motion.size();
  std::vector<Expr> sum;
  for (const auto& [id, group] : trig_first ? by_trig : by_motion) {
    std::vector<Expr> inner;
    for (const Part* pt : group) inner.push_back(pool_.mul(pt->coef, trig_first ? pt->motion : pt->trig));
    Expr common = trig_first ? group.front()->trig : group.front()->motion;
    sum.push_back(pool_.mul(common, pool_.add(inner)));
  }
  return pool_.add(sum);
}

CsePrinter& FunctionBuilder::begin() {
  std::map<int, std::string> text = text_;
  trig_.declare(text);
  printer_ = std::make_unique<CsePrinter>(pool_, text, "  ");
  trig_.emit(*printer_);
  emit_rates(used_omega_, "w", "qd");
  if (alpha_from_qdd_) emit_rates(used_alpha_, "a", "qdd");
  return *printer_;
}

void FunctionBuilder::emit_rates(std::set<int> used, const std::string& name, const std::string& input) {
  for (int k : std::set<int>(used))
    for (int b = km_.body_parent[k]; b >= 0; b = km_.body_parent[b]) used.insert(b);
  for (int k : km_.body_order) {
    if (!used.count(k)) continue;
    const int b = km_.body_parent[k];
    printer_->line("const S " + name + std::to_string(k) + " = " + (b >= 0 ? name + std::to_string(b) + " + " : "") +
                       input + "[" + std::to_string(k) + "];  // " + km_.body_links[k],
                   OpCount{b >= 0 ? 1 : 0, 0, 0, 0});
  }
}

std::vector<Expr> body_exprs(FunctionBuilder& fb, const std::vector<TrigPoly>& m) {
  std::vector<Expr> e;
  for (const TrigPoly& p : m) e.push_back(fb.to_expr(p));
  return e;
}

namespace {

bool identifier_char(char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'; }

}  // namespace

bool calls_plain_trig(const std::string& code) {
  for (const char* f : {"sin(", "cos("})
    for (size_t at = code.find(f); at != std::string::npos; at = code.find(f, at + 1))
      if (at == 0 || !identifier_char(code[at - 1])) return true;
  return false;
}

// One pass counts every identifier of the code, so it is linear in the code's length.
std::string unused_locals(const std::string& code) {
  std::unordered_map<std::string_view, int> uses;
  const std::string_view text(code);
  for (size_t i = 0; i < text.size();) {
    if (!identifier_char(text[i])) {
      ++i;
      continue;
    }
    size_t e = i;
    while (e < text.size() && identifier_char(text[e])) ++e;
    ++uses[text.substr(i, e - i)];
    i = e;
  }
  std::string out;
  const std::string decl = "\n  const S ";
  const std::string framed = "\n" + code;
  for (size_t pos = framed.find(decl); pos != std::string::npos; pos = framed.find(decl, pos + 1)) {
    const size_t b = pos + decl.size();
    size_t e = b;
    while (e < framed.size() && identifier_char(framed[e])) ++e;
    const std::string name = framed.substr(b, e - b);
    if (uses[name] <= 1) out += "  (void)" + name + ";\n";
  }
  return out;
}
}  // namespace bipedlqr::gen
