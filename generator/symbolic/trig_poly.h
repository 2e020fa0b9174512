// The canonical form of planar revolute-tree dynamics: a finite sum of terms
//     coefficient × (monomial in polynomial variables) × trig(integer combination of angles),
// trig ∈ {1, cos, sin}. Polynomial variables are link parameters, joint velocities and
// accelerations; angles are joint coordinates. Products are turned into sums (product-to-sum
// identities) and like terms merged, so simplification is exact: sin a·sin b + cos a·cos b becomes
// cos(a − b) and sin² + cos² becomes 1 by construction. Canonical trig arguments have their first
// non-zero coefficient positive (cos(−x) = cos x, sin(−x) = −sin x).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace bipedlqr::gen::sym {

enum class Trig : std::int8_t { one = 0, cos = 1, sin = 2 };

/// Sizes shared by every TrigPoly of one derivation.
struct TrigSpace {
  int num_vars = 0;    ///< polynomial variables
  int num_angles = 0;  ///< angles
};

/// One term's identity: exponents of the polynomial variables, the trig kind, the angle combination.
struct TermKey {
  std::vector<std::int8_t> exps;  ///< size num_vars
  Trig trig = Trig::one;
  std::vector<std::int8_t> combo;  ///< size num_angles; all zero iff trig == One
  bool operator<(const TermKey& o) const {
    if (trig != o.trig) return trig < o.trig;
    if (combo != o.combo) return combo < o.combo;
    return exps < o.exps;
  }
  bool operator==(const TermKey& o) const { return trig == o.trig && combo == o.combo && exps == o.exps; }
};

class TrigPoly {
 public:
  explicit TrigPoly(const TrigSpace& space) : space_(&space) {}

  static TrigPoly constant(const TrigSpace& s, double c);
  static TrigPoly variable(const TrigSpace& s, int var, double c = 1.0);
  /// c·cos(combo·angles) or c·sin(combo·angles).
  static TrigPoly trig(const TrigSpace& s, Trig kind, const std::vector<int>& combo, double c = 1.0);

  const std::map<TermKey, double>& terms() const { return terms_; }
  const TrigSpace& space() const { return *space_; }
  bool is_zero() const { return terms_.empty(); }
  std::size_t size() const { return terms_.size(); }

  TrigPoly& operator+=(const TrigPoly& o);
  TrigPoly& operator-=(const TrigPoly& o);
  TrigPoly& operator*=(double c);
  friend TrigPoly operator+(TrigPoly a, const TrigPoly& b) { return a += b; }
  friend TrigPoly operator-(TrigPoly a, const TrigPoly& b) { return a -= b; }
  friend TrigPoly operator*(TrigPoly a, double c) { return a *= c; }
  friend TrigPoly operator*(double c, TrigPoly a) { return a *= c; }
  friend TrigPoly operator*(const TrigPoly& a, const TrigPoly& b);

  /// ∂/∂(polynomial variable v).
  TrigPoly diff_var(int v) const;
  /// ∂/∂(angle a).
  TrigPoly diff_angle(int a) const;
  /// Replaces polynomial variable v by the constant c (e.g. a parameter by its value, a velocity by 0).
  TrigPoly substitute(int v, double c) const;
  /// Replaces several at once: values[v] is used where has_value[v].
  TrigPoly substitute(const std::vector<double>& values, const std::vector<bool>& has_value) const;

  /// Numeric value at the given polynomial variables and angles.
  double evaluate(const std::vector<double>& vars, const std::vector<double>& angles) const;

  /// Adds c × key, canonicalizing the trig argument; drops exact zeros.
  void add_term(TermKey key, double c);

 private:
  const TrigSpace* space_;
  std::map<TermKey, double> terms_;
};

}  // namespace bipedlqr::gen::sym
