// Prints expressions of the hash-consed DAG as flat C++ statements. A node referenced more than
// once becomes a `const S tN = ...;` temporary (common-subexpression elimination over the DAG), and
// so does a constant × symbol pair that several products share (c·s1·x and −c·s1·y use one
// t = c·s1); everything else is printed inline. Counts the arithmetic operations it writes.
#pragma once

#include <map>
#include <ostream>
#include <set>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "generator/symbolic/expr.h"

namespace bipedlqr::gen {

/// Arithmetic operations in emitted code.
struct OpCount {
  long add = 0;   ///< additions, subtractions and negations
  long mul = 0;   ///< multiplications
  long div = 0;   ///< divisions
  long call = 0;  ///< sin, cos, sqrt calls
  long total() const { return add + mul + div + call; }
  OpCount& operator+=(const OpCount& o) {
    add += o.add, mul += o.mul, div += o.div, call += o.call;
    return *this;
  }
};

/// A literal that reads back as exactly the same double (shortest round-trip form).
std::string exact_literal(double v);

class CsePrinter {
 public:
  /// symbol_text maps a symbol index to its C++ spelling (e.g. "q[0]", "c0p1").
  CsePrinter(const sym::Pool& pool, std::map<int, std::string> symbol_text, std::string indent);

  /// Appends `target = value;` for each pair, preceded by the temporaries they need that were not
  /// emitted by an earlier call. Use counts are taken over this call's expressions only.
  void assign(const std::vector<std::pair<std::string, sym::Expr>>& assignments);
  /// Adds a line of text verbatim (already indented by the caller's choice).
  void line(const std::string& text, OpCount ops = {});

  const std::string& code() const { return code_; }
  const OpCount& ops() const { return ops_; }

 private:
  std::string print(sym::Expr e, bool top);
  std::string print_term(sym::Expr e, bool& negative);
  std::string print_product(sym::Expr e, bool& negative);
  std::string pair_temp(sym::Expr e);
  bool atomic(sym::Expr e) const;

  const sym::Pool& pool_;
  std::map<int, std::string> symbol_text_;
  std::string indent_;
  std::string code_;
  OpCount ops_;
  std::unordered_map<std::size_t, std::string> temp_name_;  // emitted temporaries
  std::unordered_set<std::size_t> pending_temp_;            // nodes to become temporaries in this call
  // Products c·x·… whose factor pair (|c|, symbol x) recurs: the pair becomes a temporary.
  std::unordered_map<std::size_t, std::pair<double, sym::Expr>> product_pair_;  // product → (|c|, x)
  std::map<std::pair<double, std::size_t>, std::string> pair_name_;             // (|c|, x) → temporary
  int next_temp_ = 0;
};

}  // namespace bipedlqr::gen
