// cos and sin of the integer angle combinations a kernel needs, computed from one cos/sin pair per
// coordinate by the angle-addition formulas along a prefix trie (combination c is reached from
// its prefix c restricted to the first k coordinates), so a kernel calls sin_cos (sin_cos.h) once
// per coordinate however many combinations it uses.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "generator/emit/cse_printer.h"
#include "generator/symbolic/expr.h"
#include "generator/symbolic/trig_poly.h"

namespace bipedlqr::gen {

class TrigTable {
 public:
  /// angle_text[i] spells coordinate i (e.g. "q[3]").
  TrigTable(sym::Pool& pool, std::vector<std::string> angle_text);

  /// The symbol standing for cos/sin(combo·q); registers the combination as needed.
  sym::Expr value(sym::Trig kind, const std::vector<std::int8_t>& combo);

  /// Statements that define every registered value (and the prefixes they need), in a
  /// deterministic order; adds their spellings to symbol_text.
  void emit(CsePrinter& out) const;
  /// Spellings of the symbols this table hands out (for the printer's constructor).
  std::map<int, std::string> symbol_text() const;
  void declare(std::map<int, std::string>& symbol_text) const;

  static std::string name(sym::Trig kind, const std::vector<std::int8_t>& combo);

 private:
  sym::Pool& pool_;
  std::vector<std::string> angle_text_;
  std::set<std::pair<std::vector<std::int8_t>, sym::Trig>> needed_;
  std::map<std::string, sym::Expr> symbols_;
};

}  // namespace bipedlqr::gen
