#include "generator/emit/cse_printer.h"

#include <charconv>
#include <cmath>
#include <functional>
#include <stdexcept>

namespace bipedlqr::gen {

using sym::Expr;
using sym::Op;

std::string exact_literal(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

CsePrinter::CsePrinter(const sym::Pool& pool, std::map<int, std::string> symbol_text, std::string indent)
    : pool_(pool), symbol_text_(std::move(symbol_text)), indent_(std::move(indent)) {}

void CsePrinter::line(const std::string& text, OpCount ops) {
  code_ += indent_ + text + "\n";
  ops_ += ops;
}

bool CsePrinter::atomic(Expr e) const {
  return e->op == Op::constant || e->op == Op::symbol || temp_name_.count(e->id);
}

void CsePrinter::assign(const std::vector<std::pair<std::string, Expr>>& assignments) {
  // Use counts over the DAG below these expressions (each parent counted once).
  std::unordered_map<std::size_t, int> uses;
  std::unordered_set<std::size_t> visited;
  std::function<void(Expr)> count = [&](Expr e) {
    if (!visited.insert(e->id).second || temp_name_.count(e->id)) return;
    for (Expr a : e->args) {
      ++uses[a->id];
      count(a);
    }
  };
  for (const auto& [t, e] : assignments) {
    ++uses[e->id];
    count(e);
  }
  pending_temp_.clear();
  for (const auto& [id, n] : uses)
    if (n > 1) pending_temp_.insert(id);
  // Bases of powers become temporaries so that x*x never repeats a compound x.
  std::unordered_set<std::size_t> marked;
  std::function<void(Expr)> walk = [&](Expr e) {
    if (!marked.insert(e->id).second || temp_name_.count(e->id)) return;
    for (Expr a : e->args) walk(a);
    if (e->op == Op::pow && !(e->args[0]->op == Op::symbol || e->args[0]->op == Op::constant))
      pending_temp_.insert(e->args[0]->id);
  };
  for (const auto& [t, e] : assignments) walk(e);

  // Constant × symbol pairs shared by several products of this call (|c| ≠ 1; each product takes
  // its most shared pair, ties to the lower symbol id).
  std::map<std::pair<double, std::size_t>, int> pair_uses;
  std::vector<Expr> products;
  std::unordered_set<std::size_t> seen;
  std::function<void(Expr)> find_products = [&](Expr e) {
    if (!seen.insert(e->id).second || temp_name_.count(e->id)) return;
    for (Expr a : e->args) find_products(a);
    if (e->op != Op::mul || e->args.front()->op != Op::constant || std::abs(e->args.front()->value) == 1.0) return;
    products.push_back(e);
    for (size_t i = 1; i < e->args.size(); ++i)
      if (e->args[i]->op == Op::symbol) ++pair_uses[{std::abs(e->args.front()->value), e->args[i]->id}];
  };
  for (const auto& [t, e] : assignments) find_products(e);
  for (Expr e : products) {
    const double c = std::abs(e->args.front()->value);
    Expr best = nullptr;
    int best_uses = 1;
    for (size_t i = 1; i < e->args.size(); ++i) {
      Expr a = e->args[i];
      if (a->op != Op::symbol) continue;
      const int n = pair_uses[{c, a->id}];
      if (n > best_uses || (n == best_uses && best && a->id < best->id)) best = a, best_uses = n;
    }
    if (best) product_pair_[e->id] = {c, best};
  }

  // Emit temporaries in post-order before the assignment that first needs them.
  std::function<void(Expr)> emit_temps = [&](Expr e) {
    if (e->op == Op::constant || e->op == Op::symbol || temp_name_.count(e->id)) return;
    for (Expr a : e->args) emit_temps(a);
    if (product_pair_.count(e->id)) pair_temp(e);
    if (pending_temp_.count(e->id)) {
      std::string name = "t" + std::to_string(next_temp_++);
      std::string text = print(e, true);
      temp_name_.emplace(e->id, name);
      code_ += indent_ + "const S " + name + " = " + text + ";\n";
    }
  };
  for (const auto& [target, e] : assignments) {
    emit_temps(e);
    auto named = temp_name_.find(e->id);
    code_ += indent_ + target + " = " + (named != temp_name_.end() ? named->second : print(e, true)) + ";\n";
  }
}

// The temporary for the shared pair of product e (declared on first use).
std::string CsePrinter::pair_temp(Expr e) {
  const auto& [c, x] = product_pair_.at(e->id);
  auto [it, fresh] = pair_name_.try_emplace({c, x->id}, "");
  if (fresh) {
    it->second = "t" + std::to_string(next_temp_++);
    code_ += indent_ + "const S " + it->second + " = S(" + exact_literal(c) + ")*" + print(x, false) + ";\n";
    ++ops_.mul;
  }
  return it->second;
}

// A product without its sign: c·x·y as S(|c|)*x*y, or t*y when the pair (|c|, x) is the temporary t.
std::string CsePrinter::print_product(Expr e, bool& negative) {
  negative = e->args.front()->op == Op::constant && e->args.front()->value < 0;
  auto pair = product_pair_.find(e->id);
  Expr skip = pair == product_pair_.end() ? nullptr : pair->second.second;
  std::string s = pair == product_pair_.end() ? "" : pair_temp(e);
  for (size_t i = 0; i < e->args.size(); ++i) {
    Expr a = e->args[i];
    if (a == skip) continue;
    std::string p;
    if (i == 0 && a->op == Op::constant) {
      if (skip || std::abs(a->value) == 1.0) continue;
      p = "S(" + exact_literal(std::abs(a->value)) + ")";
    } else {
      p = print(a, false);
      if (a->op == Op::add && !temp_name_.count(a->id)) p = "(" + p + ")";
    }
    if (!s.empty()) {
      s += "*";
      ++ops_.mul;
    }
    s += p;
  }
  return s;
}

std::string CsePrinter::print_term(Expr e, bool& negative) {
  negative = false;
  if (e->op == Op::constant && e->value < 0) {
    negative = true;
    return "S(" + exact_literal(-e->value) + ")";
  }
  if (e->op == Op::mul && !temp_name_.count(e->id) && e->args.front()->op == Op::constant && e->args.front()->value < 0)
    return print_product(e, negative);
  return print(e, false);
}

std::string CsePrinter::print(Expr e, bool top) {
  if (!top) {
    auto it = temp_name_.find(e->id);
    if (it != temp_name_.end()) return it->second;
  }
  switch (e->op) {
    case Op::constant:
      return e->value < 0 ? "(-S(" + exact_literal(-e->value) + "))" : "S(" + exact_literal(e->value) + ")";
    case Op::symbol: {
      auto it = symbol_text_.find(e->symbol);
      if (it == symbol_text_.end())
        throw std::logic_error("CsePrinter: no spelling for symbol " + pool_.symbol_name(e->symbol));
      return it->second;
    }
    case Op::add: {
      std::string s;
      for (size_t i = 0; i < e->args.size(); ++i) {
        bool neg = false;
        std::string t = print_term(e->args[i], neg);
        if (i == 0) {
          s = neg ? "-" + t : t;
          if (neg) ++ops_.add;
        } else {
          s += neg ? " - " + t : " + " + t;
          ++ops_.add;
        }
      }
      return s;
    }
    case Op::mul: {
      bool neg = false;
      std::string t = print_product(e, neg);
      if (!neg) return t;
      ++ops_.add;
      return "-" + t;
    }
    case Op::pow: {
      std::string b = print(e->args[0], false);
      int n = std::abs(e->exponent);
      std::string s = b;
      for (int i = 1; i < n; ++i) {
        s += "*" + b;
        ++ops_.mul;
      }
      if (e->exponent < 0) {
        ++ops_.div;
        return "S(1)/(" + s + ")";
      }
      return s;
    }
    case Op::sin:
      ++ops_.call;
      return "sin(" + print(e->args[0], true) + ")";
    case Op::cos:
      ++ops_.call;
      return "cos(" + print(e->args[0], true) + ")";
  }
  return {};
}

}  // namespace bipedlqr::gen
