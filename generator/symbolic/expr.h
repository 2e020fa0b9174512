// A hash-consed expression DAG: constants, symbols, n-ary sums and products, integer powers, sin
// and cos. Structurally equal expressions are the same node, so common subexpressions are shared by
// construction. Constructors simplify locally: constant folding, flattening, like-term and
// like-factor collection, zero and one elimination, sin²x + cos²x → 1.
// Node ids follow creation order, which makes every traversal and printout deterministic.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

namespace bipedlqr::gen::sym {

enum class Op : std::uint8_t { constant, symbol, add, mul, pow, sin, cos };

struct Node {
  Op op;
  double value = 0;  ///< constant
  int symbol = -1;   ///< Symbol: index into Pool::symbol_name
  int exponent = 0;  ///< Pow
  std::vector<const Node*> args;
  std::size_t id = 0;
};
using Expr = const Node*;

class Pool {
 public:
  Pool();
  Pool(const Pool&) = delete;
  Pool& operator=(const Pool&) = delete;

  Expr constant(double v);
  Expr zero() const { return zero_; }
  Expr one() const { return one_; }
  /// The symbol of that name (created on first use).
  Expr symbol(const std::string& name);
  Expr add(std::vector<Expr> terms);
  Expr mul(std::vector<Expr> factors);
  Expr add(Expr a, Expr b) { return add(std::vector<Expr>{a, b}); }
  Expr sub(Expr a, Expr b) { return add(std::vector<Expr>{a, neg(b)}); }
  Expr mul(Expr a, Expr b) { return mul(std::vector<Expr>{a, b}); }
  Expr neg(Expr a) { return mul(std::vector<Expr>{constant(-1.0), a}); }
  Expr pow(Expr base, int exponent);
  Expr sin(Expr a);
  Expr cos(Expr a);

  /// ∂e/∂s for a symbol s, memoized per (e, s).
  Expr diff(Expr e, Expr s);
  /// Numeric value with symbol values given by index (symbol_values[node->symbol]).
  double evaluate(Expr e, const std::vector<double>& symbol_values) const;

  const std::string& symbol_name(int index) const { return symbol_names_[index]; }
  int num_symbols() const { return static_cast<int>(symbol_names_.size()); }
  std::size_t num_nodes() const { return nodes_.size(); }

 private:
  Expr intern(Node n);

  struct Key {
    Op op;
    std::uint64_t bits;
    int symbol, exponent;
    std::vector<std::size_t> args;
    bool operator==(const Key& o) const {
      return op == o.op && bits == o.bits && symbol == o.symbol && exponent == o.exponent && args == o.args;
    }
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const;
  };

  std::deque<Node> nodes_;
  std::unordered_map<Key, Expr, KeyHash> table_;
  std::vector<std::string> symbol_names_;
  std::unordered_map<std::string, Expr> symbols_;
  std::map<std::pair<std::size_t, std::size_t>, Expr> diff_cache_;
  Expr zero_ = nullptr;
  Expr one_ = nullptr;
};

}  // namespace bipedlqr::gen::sym
