#include "generator/symbolic/trig_poly.h"

#include <cmath>
#include <stdexcept>

namespace bipedlqr::gen::sym {

namespace {

// Makes the first non-zero entry positive; returns the sign flip applied (+1 or −1).
int canonicalize(std::vector<std::int8_t>& combo) {
  for (std::int8_t c : combo) {
    if (c == 0) continue;
    if (c > 0) return 1;
    for (std::int8_t& d : combo) d = static_cast<std::int8_t>(-d);
    return -1;
  }
  return 0;  // all zero
}

std::vector<std::int8_t> combine(const std::vector<std::int8_t>& a, const std::vector<std::int8_t>& b, int sign) {
  std::vector<std::int8_t> r(a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    int v = a[i] + sign * b[i];
    if (v > 127 || v < -127) throw std::overflow_error("TrigPoly: angle coefficient overflow");
    r[i] = static_cast<std::int8_t>(v);
  }
  return r;
}

}  // namespace

void TrigPoly::add_term(TermKey key, double c) {
  if (c == 0.0) return;
  if (key.trig != Trig::one) {
    int s = canonicalize(key.combo);
    if (s == 0) {  // cos(0) = 1, sin(0) = 0
      if (key.trig == Trig::sin) return;
      key.trig = Trig::one;
    } else if (s < 0 && key.trig == Trig::sin) {
      c = -c;
    }
  }
  auto it = terms_.find(key);
  if (it == terms_.end()) {
    terms_.emplace(std::move(key), c);
  } else {
    it->second += c;
    if (it->second == 0.0) terms_.erase(it);
  }
}

TrigPoly TrigPoly::constant(const TrigSpace& s, double c) {
  TrigPoly p(s);
  p.add_term(TermKey{std::vector<std::int8_t>(s.num_vars, 0), Trig::one, std::vector<std::int8_t>(s.num_angles, 0)}, c);
  return p;
}

TrigPoly TrigPoly::variable(const TrigSpace& s, int var, double c) {
  TrigPoly p(s);
  TermKey k{std::vector<std::int8_t>(s.num_vars, 0), Trig::one, std::vector<std::int8_t>(s.num_angles, 0)};
  k.exps.at(var) = 1;
  p.add_term(std::move(k), c);
  return p;
}

TrigPoly TrigPoly::trig(const TrigSpace& s, Trig kind, const std::vector<int>& combo, double c) {
  TrigPoly p(s);
  TermKey k{std::vector<std::int8_t>(s.num_vars, 0), kind, std::vector<std::int8_t>(s.num_angles, 0)};
  for (size_t i = 0; i < combo.size(); ++i) k.combo.at(i) = static_cast<std::int8_t>(combo[i]);
  if (kind == Trig::one) k.combo.assign(s.num_angles, 0);
  p.add_term(std::move(k), c);
  return p;
}

TrigPoly& TrigPoly::operator+=(const TrigPoly& o) {
  for (const auto& [k, c] : o.terms_) add_term(k, c);
  return *this;
}

TrigPoly& TrigPoly::operator-=(const TrigPoly& o) {
  for (const auto& [k, c] : o.terms_) add_term(k, -c);
  return *this;
}

TrigPoly& TrigPoly::operator*=(double c) {
  if (c == 0.0) {
    terms_.clear();
    return *this;
  }
  for (auto& [k, v] : terms_) v *= c;
  return *this;
}

TrigPoly operator*(const TrigPoly& a, const TrigPoly& b) {
  TrigPoly r(a.space());
  for (const auto& [ka, ca] : a.terms()) {
    for (const auto& [kb, cb] : b.terms()) {
      TermKey k;
      k.exps.resize(ka.exps.size());
      for (size_t i = 0; i < k.exps.size(); ++i) k.exps[i] = static_cast<std::int8_t>(ka.exps[i] + kb.exps[i]);
      double c = ca * cb;
      const Trig ta = ka.trig, tb = kb.trig;
      if (ta == Trig::one || tb == Trig::one) {
        k.trig = ta == Trig::one ? tb : ta;
        k.combo = ta == Trig::one ? kb.combo : ka.combo;
        r.add_term(std::move(k), c);
        continue;
      }
      auto sum = combine(ka.combo, kb.combo, +1), diff = combine(ka.combo, kb.combo, -1);
      TermKey k2 = k;
      if (ta == Trig::cos && tb == Trig::cos) {  // cos a cos b = ½[cos(a−b) + cos(a+b)]
        k.trig = Trig::cos, k.combo = diff, k2.trig = Trig::cos, k2.combo = sum;
        r.add_term(std::move(k), 0.5 * c);
        r.add_term(std::move(k2), 0.5 * c);
      } else if (ta == Trig::sin && tb == Trig::sin) {  // sin a sin b = ½[cos(a−b) − cos(a+b)]
        k.trig = Trig::cos, k.combo = diff, k2.trig = Trig::cos, k2.combo = sum;
        r.add_term(std::move(k), 0.5 * c);
        r.add_term(std::move(k2), -0.5 * c);
      } else if (ta == Trig::sin) {  // sin a cos b = ½[sin(a+b) + sin(a−b)]
        k.trig = Trig::sin, k.combo = sum, k2.trig = Trig::sin, k2.combo = diff;
        r.add_term(std::move(k), 0.5 * c);
        r.add_term(std::move(k2), 0.5 * c);
      } else {  // cos a sin b = ½[sin(a+b) − sin(a−b)]
        k.trig = Trig::sin, k.combo = sum, k2.trig = Trig::sin, k2.combo = diff;
        r.add_term(std::move(k), 0.5 * c);
        r.add_term(std::move(k2), -0.5 * c);
      }
    }
  }
  return r;
}

TrigPoly TrigPoly::diff_var(int v) const {
  TrigPoly r(*space_);
  for (const auto& [k, c] : terms_) {
    if (k.exps[v] == 0) continue;
    TermKey d = k;
    double f = d.exps[v];
    d.exps[v] = static_cast<std::int8_t>(d.exps[v] - 1);
    r.add_term(std::move(d), c * f);
  }
  return r;
}

TrigPoly TrigPoly::diff_angle(int a) const {
  TrigPoly r(*space_);
  for (const auto& [k, c] : terms_) {
    if (k.trig == Trig::one || k.combo[a] == 0) continue;
    TermKey d = k;
    double f = k.combo[a];
    if (k.trig == Trig::cos) {  // d cos(u) = −sin(u) du
      d.trig = Trig::sin;
      r.add_term(std::move(d), -c * f);
    } else {
      d.trig = Trig::cos;
      r.add_term(std::move(d), c * f);
    }
  }
  return r;
}

TrigPoly TrigPoly::substitute(int v, double value) const {
  std::vector<double> values(space_->num_vars, 0.0);
  std::vector<bool> has(space_->num_vars, false);
  values[v] = value;
  has[v] = true;
  return substitute(values, has);
}

TrigPoly TrigPoly::substitute(const std::vector<double>& values, const std::vector<bool>& has) const {
  TrigPoly r(*space_);
  for (const auto& [k, c] : terms_) {
    TermKey d = k;
    double f = c;
    for (int v = 0; v < space_->num_vars; ++v) {
      if (!has[v] || d.exps[v] == 0) continue;
      for (int e = 0; e < d.exps[v]; ++e) f *= values[v];
      d.exps[v] = 0;
    }
    r.add_term(std::move(d), f);
  }
  return r;
}

double TrigPoly::evaluate(const std::vector<double>& vars, const std::vector<double>& angles) const {
  double sum = 0;
  for (const auto& [k, c] : terms_) {
    double t = c;
    for (int v = 0; v < space_->num_vars; ++v)
      for (int e = 0; e < k.exps[v]; ++e) t *= vars[v];
    if (k.trig != Trig::one) {
      double arg = 0;
      for (int a = 0; a < space_->num_angles; ++a) arg += k.combo[a] * angles[a];
      t *= (k.trig == Trig::cos) ? std::cos(arg) : std::sin(arg);
    }
    sum += t;
  }
  return sum;
}

}  // namespace bipedlqr::gen::sym
