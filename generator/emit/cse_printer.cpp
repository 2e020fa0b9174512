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
  return e->op == Op::Const || e->op == Op::Symbol || temp_name_.count(e->id);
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
    if (e->op == Op::Pow && !(e->args[0]->op == Op::Symbol || e->args[0]->op == Op::Const))
      pending_temp_.insert(e->args[0]->id);
  };
  for (const auto& [t, e] : assignments) walk(e);

  // Emit temporaries in post-order before the assignment that first needs them.
  std::function<void(Expr)> emit_temps = [&](Expr e) {
    if (e->op == Op::Const || e->op == Op::Symbol || temp_name_.count(e->id)) return;
    for (Expr a : e->args) emit_temps(a);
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

std::string CsePrinter::print_term(Expr e, bool& negative) {
  negative = false;
  if (e->op == Op::Const && e->value < 0) {
    negative = true;
    return "S(" + exact_literal(-e->value) + ")";
  }
  if (e->op == Op::Mul && !temp_name_.count(e->id) && e->args.front()->op == Op::Const &&
      e->args.front()->value < 0) {
    negative = true;
    double c = -e->args.front()->value;
    std::string s = c == 1.0 ? "" : "S(" + exact_literal(c) + ")";
    for (size_t i = 1; i < e->args.size(); ++i) {
      Expr a = e->args[i];
      std::string p = print(a, false);
      if (a->op == Op::Add && !temp_name_.count(a->id)) p = "(" + p + ")";
      if (!s.empty()) {
        s += "*";
        ++ops_.mul;
      }
      s += p;
    }
    return s;
  }
  return print(e, false);
}

std::string CsePrinter::print(Expr e, bool top) {
  if (!top) {
    auto it = temp_name_.find(e->id);
    if (it != temp_name_.end()) return it->second;
  }
  switch (e->op) {
    case Op::Const:
      return e->value < 0 ? "(-S(" + exact_literal(-e->value) + "))" : "S(" + exact_literal(e->value) + ")";
    case Op::Symbol: {
      auto it = symbol_text_.find(e->symbol);
      if (it == symbol_text_.end()) throw std::logic_error("CsePrinter: no spelling for symbol " + pool_.symbol_name(e->symbol));
      return it->second;
    }
    case Op::Add: {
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
    case Op::Mul: {
      if (e->args.front()->op == Op::Const && e->args.front()->value < 0) {
        bool neg = false;
        std::string t = print_term(e, neg);
        ++ops_.add;
        return "-" + t;
      }
      std::string s;
      for (size_t i = 0; i < e->args.size(); ++i) {
        Expr a = e->args[i];
        std::string p = print(a, false);
        if (a->op == Op::Add && !temp_name_.count(a->id)) p = "(" + p + ")";
        if (i) {
          s += "*";
          ++ops_.mul;
        }
        s += p;
      }
      return s;
    }
    case Op::Pow: {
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
    case Op::Sin:
      ++ops_.call;
      return "sin(" + print(e->args[0], true) + ")";
    case Op::Cos:
      ++ops_.call;
      return "cos(" + print(e->args[0], true) + ")";
  }
  return {};
}

}  // namespace bipedlqr::gen
