#include "generator/symbolic/expr.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <stdexcept>

namespace bipedlqr::gen::sym {

namespace {
std::uint64_t bits_of(double v) {
  if (v == 0.0) v = 0.0;  // one zero: +0 and −0 hash alike
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}
}  // namespace

std::size_t Pool::KeyHash::operator()(const Key& k) const {
  std::size_t h = static_cast<std::size_t>(k.op) * 0x9E3779B97F4A7C15ull;
  auto mix = [&h](std::uint64_t v) { h ^= v + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2); };
  mix(k.bits);
  mix(static_cast<std::uint64_t>(k.symbol));
  mix(static_cast<std::uint64_t>(k.exponent));
  for (std::size_t a : k.args) mix(a);
  return h;
}

Pool::Pool() {
  zero_ = constant(0.0);
  one_ = constant(1.0);
}

Expr Pool::intern(Node n) {
  Key key{n.op, bits_of(n.value), n.symbol, n.exponent, {}};
  key.args.reserve(n.args.size());
  for (Expr a : n.args) key.args.push_back(a->id);
  auto it = table_.find(key);
  if (it != table_.end()) return it->second;
  n.id = nodes_.size();
  nodes_.push_back(std::move(n));
  Expr e = &nodes_.back();
  table_.emplace(std::move(key), e);
  return e;
}

Expr Pool::constant(double v) {
  if (!std::isfinite(v)) throw std::domain_error("sym::Pool::constant: non-finite constant");
  Node n{Op::constant, 0, -1, 0, {}};
  n.value = (v == 0.0) ? 0.0 : v;
  return intern(std::move(n));
}

Expr Pool::symbol(const std::string& name) {
  auto it = symbols_.find(name);
  if (it != symbols_.end()) return it->second;
  Node n{Op::symbol, 0, -1, 0, {}};
  n.symbol = static_cast<int>(symbol_names_.size());
  symbol_names_.push_back(name);
  Expr e = intern(std::move(n));
  symbols_.emplace(name, e);
  return e;
}

Expr Pool::add(std::vector<Expr> terms) {
  // Flatten nested sums.
  std::vector<Expr> flat;
  flat.reserve(terms.size());
  for (Expr t : terms) {
    if (t->op == Op::add)
      flat.insert(flat.end(), t->args.begin(), t->args.end());
    else
      flat.push_back(t);
  }
  // Collect like terms: coefficient × rest, keyed by the rest's node.
  double constant_sum = 0;
  std::map<std::size_t, std::pair<Expr, double>> like;
  for (Expr t : flat) {
    if (t->op == Op::constant) {
      constant_sum += t->value;
      continue;
    }
    double c = 1.0;
    Expr rest = t;
    if (t->op == Op::mul && t->args.front()->op == Op::constant) {
      c = t->args.front()->value;
      std::vector<Expr> others(t->args.begin() + 1, t->args.end());
      rest = others.size() == 1 ? others.front() : intern(Node{Op::mul, 0, -1, 0, std::move(others)});
    }
    auto [it, fresh] = like.try_emplace(rest->id, rest, 0.0);
    it->second.second += c;
  }
  // sin²x + cos²x → 1 where both appear with the same coefficient.
  for (auto& [id, rc] : like) {
    Expr r = rc.first;
    if (rc.second == 0.0 || r->op != Op::pow || r->exponent != 2 || r->args[0]->op != Op::sin) continue;
    Expr partner = intern(Node{Op::pow, 0, -1, 2, {intern(Node{Op::cos, 0, -1, 0, {r->args[0]->args[0]}})}});
    auto jt = like.find(partner->id);
    if (jt == like.end() || jt->second.second != rc.second) continue;
    constant_sum += rc.second;
    rc.second = 0.0;
    jt->second.second = 0.0;
  }
  std::vector<Expr> out;
  for (auto& [id, rc] : like) {
    if (rc.second == 0.0) continue;
    out.push_back(rc.second == 1.0 ? rc.first : mul(constant(rc.second), rc.first));
  }
  if (constant_sum != 0.0) out.insert(out.begin(), constant(constant_sum));
  if (out.empty()) return zero_;
  if (out.size() == 1) return out.front();
  return intern(Node{Op::add, 0, -1, 0, std::move(out)});
}

Expr Pool::mul(std::vector<Expr> factors) {
  std::vector<Expr> flat;
  flat.reserve(factors.size());
  for (Expr f : factors) {
    if (f->op == Op::mul)
      flat.insert(flat.end(), f->args.begin(), f->args.end());
    else
      flat.push_back(f);
  }
  double c = 1.0;
  std::map<std::size_t, std::pair<Expr, int>> powers;  // base → exponent
  for (Expr f : flat) {
    if (f->op == Op::constant) {
      c *= f->value;
      continue;
    }
    Expr base = f;
    int e = 1;
    if (f->op == Op::pow) base = f->args[0], e = f->exponent;
    auto [it, fresh] = powers.try_emplace(base->id, base, 0);
    it->second.second += e;
  }
  if (c == 0.0) return zero_;
  std::vector<Expr> out;
  for (auto& [id, be] : powers) {
    if (be.second == 0) continue;
    out.push_back(pow(be.first, be.second));
  }
  if (out.empty()) return constant(c);
  if (c != 1.0) out.insert(out.begin(), constant(c));
  if (out.size() == 1) return out.front();
  return intern(Node{Op::mul, 0, -1, 0, std::move(out)});
}

Expr Pool::pow(Expr base, int exponent) {
  if (exponent == 0) return one_;
  if (exponent == 1) return base;
  if (base->op == Op::constant) return constant(std::pow(base->value, exponent));
  if (base->op == Op::pow) return pow(base->args[0], base->exponent * exponent);
  if (base->op == Op::mul) {  // (c·x·y)^n = c^n·x^n·y^n keeps products flat
    std::vector<Expr> f;
    for (Expr a : base->args) f.push_back(pow(a, exponent));
    return mul(std::move(f));
  }
  return intern(Node{Op::pow, 0, -1, exponent, {base}});
}

Expr Pool::sin(Expr a) {
  if (a->op == Op::constant) return constant(std::sin(a->value));
  return intern(Node{Op::sin, 0, -1, 0, {a}});
}

Expr Pool::cos(Expr a) {
  if (a->op == Op::constant) return constant(std::cos(a->value));
  return intern(Node{Op::cos, 0, -1, 0, {a}});
}

Expr Pool::diff(Expr e, Expr s) {
  if (s->op != Op::symbol) throw std::invalid_argument("sym::Pool::diff: not a symbol");
  auto key = std::make_pair(e->id, s->id);
  auto it = diff_cache_.find(key);
  if (it != diff_cache_.end()) return it->second;
  Expr d = zero_;
  switch (e->op) {
    case Op::constant:
      break;
    case Op::symbol:
      d = (e == s) ? one_ : zero_;
      break;
    case Op::add: {
      std::vector<Expr> t;
      for (Expr a : e->args) t.push_back(diff(a, s));
      d = add(std::move(t));
      break;
    }
    case Op::mul: {
      std::vector<Expr> t;
      for (size_t i = 0; i < e->args.size(); ++i) {
        Expr di = diff(e->args[i], s);
        if (di == zero_) continue;
        std::vector<Expr> f(e->args.begin(), e->args.end());
        f[i] = di;
        t.push_back(mul(std::move(f)));
      }
      d = add(std::move(t));
      break;
    }
    case Op::pow:
      d = mul({constant(e->exponent), pow(e->args[0], e->exponent - 1), diff(e->args[0], s)});
      break;
    case Op::sin:
      d = mul(cos(e->args[0]), diff(e->args[0], s));
      break;
    case Op::cos:
      d = mul({constant(-1.0), sin(e->args[0]), diff(e->args[0], s)});
      break;
  }
  diff_cache_.emplace(key, d);
  return d;
}

double Pool::evaluate(Expr e, const std::vector<double>& sv) const {
  std::unordered_map<std::size_t, double> memo;
  std::function<double(Expr)> ev = [&](Expr x) -> double {
    auto it = memo.find(x->id);
    if (it != memo.end()) return it->second;
    double v = 0;
    switch (x->op) {
      case Op::constant:
        v = x->value;
        break;
      case Op::symbol:
        v = sv.at(x->symbol);
        break;
      case Op::add:
        for (Expr a : x->args) v += ev(a);
        break;
      case Op::mul:
        v = 1;
        for (Expr a : x->args) v *= ev(a);
        break;
      case Op::pow:
        v = std::pow(ev(x->args[0]), x->exponent);
        break;
      case Op::sin:
        v = std::sin(ev(x->args[0]));
        break;
      case Op::cos:
        v = std::cos(ev(x->args[0]));
        break;
    }
    memo.emplace(x->id, v);
    return v;
  };
  return ev(e);
}

}  // namespace bipedlqr::gen::sym
