// The symbolic core: hash-consing, local simplification, differentiation, the TrigPoly canonical
// form and the CSE printer.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "generator/emit/cse_printer.h"
#include "generator/symbolic/expr.h"
#include "generator/symbolic/trig_poly.h"

using namespace bipedlqr::gen;
using namespace bipedlqr::gen::sym;

TEST_CASE("hash-consing: structurally equal expressions are one node") {
  Pool p;
  Expr x = p.symbol("x"), y = p.symbol("y");
  CHECK(p.add(x, y) == p.add(y, x));
  CHECK(p.mul(x, p.sin(y)) == p.mul(p.sin(y), x));
  CHECK(p.symbol("x") == x);
  CHECK(p.add(x, y) != p.mul(x, y));
}

TEST_CASE("local simplification: constants, like terms, zero and one, sin^2 + cos^2") {
  Pool p;
  Expr x = p.symbol("x"), y = p.symbol("y");
  CHECK(p.add(p.constant(2), p.constant(3)) == p.constant(5));
  CHECK(p.add(x, x) == p.mul(p.constant(2), x));
  CHECK(p.sub(x, x) == p.zero());
  CHECK(p.mul(x, p.one()) == x);
  CHECK(p.mul(x, p.zero()) == p.zero());
  CHECK(p.mul(x, x) == p.pow(x, 2));
  CHECK(p.pow(p.pow(x, 2), 3) == p.pow(x, 6));
  CHECK(p.add(p.pow(p.sin(x), 2), p.pow(p.cos(x), 2)) == p.one());
  Expr three = p.mul(p.constant(3), p.add(p.pow(p.sin(y), 2), p.pow(p.cos(y), 2)));
  CHECK(three == p.constant(3));
  CHECK(p.add({p.mul(p.constant(2), p.pow(p.sin(x), 2)), p.mul(p.constant(2), p.pow(p.cos(x), 2)), y}) ==
        p.add(y, p.constant(2)));
}

TEST_CASE("differentiation matches finite differences") {
  Pool p;
  Expr x = p.symbol("x"), y = p.symbol("y");
  Expr f = p.add({p.mul({p.constant(3), p.pow(x, 3), p.sin(p.mul(x, y))}), p.cos(p.add(x, p.pow(y, 2))),
                  p.pow(p.add(x, p.constant(2)), -2)});
  Expr dfdx = p.diff(f, x), dfdy = p.diff(f, y);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 50; ++i) {
    double a = u(rng), b = u(rng), h = 1e-6;
    auto F = [&](double xa, double yb) { return p.evaluate(f, {xa, yb}); };
    CHECK(p.evaluate(dfdx, {a, b}) == doctest::Approx((F(a + h, b) - F(a - h, b)) / (2 * h)).epsilon(1e-6));
    CHECK(p.evaluate(dfdy, {a, b}) == doctest::Approx((F(a, b + h) - F(a, b - h)) / (2 * h)).epsilon(1e-6));
  }
  CHECK(p.diff(p.constant(4), x) == p.zero());
  CHECK(p.diff(y, x) == p.zero());
  CHECK(p.diff(p.sin(x), x) == p.cos(x));
}

TEST_CASE("TrigPoly: products become sums, so simplification is exact") {
  TrigSpace s{1, 2};
  auto cos_a = TrigPoly::trig(s, Trig::cos, {1, 0}), sin_a = TrigPoly::trig(s, Trig::sin, {1, 0});
  auto cos_b = TrigPoly::trig(s, Trig::cos, {0, 1}), sin_b = TrigPoly::trig(s, Trig::sin, {0, 1});
  // sin a sin b + cos a cos b = cos(a − b), one term.
  TrigPoly r = sin_a * sin_b + cos_a * cos_b;
  REQUIRE(r.size() == 1);
  CHECK(r.terms().begin()->first.trig == Trig::cos);
  CHECK(r.terms().begin()->first.combo == std::vector<std::int8_t>{1, -1});
  CHECK(r.terms().begin()->second == 1.0);
  // sin² + cos² = 1.
  TrigPoly one = sin_a * sin_a + cos_a * cos_a;
  REQUIRE(one.size() == 1);
  CHECK(one.terms().begin()->first.trig == Trig::one);
  CHECK(one.terms().begin()->second == 1.0);
  // cos(−x) = cos x, sin(−x) = −sin x: canonical arguments.
  auto neg = TrigPoly::trig(s, Trig::sin, {-1, 1});
  CHECK(neg.terms().begin()->first.combo == std::vector<std::int8_t>{1, -1});
  CHECK(neg.terms().begin()->second == -1.0);
  // Derivatives and evaluation agree with the closed forms.
  TrigPoly f = TrigPoly::variable(s, 0) * cos_a * sin_b;
  const std::vector<double> vars{2.0}, ang{0.3, -0.7};
  CHECK(f.evaluate(vars, ang) == doctest::Approx(2.0 * std::cos(0.3) * std::sin(-0.7)));
  CHECK(f.diff_angle(0).evaluate(vars, ang) == doctest::Approx(-2.0 * std::sin(0.3) * std::sin(-0.7)));
  CHECK(f.diff_var(0).evaluate(vars, ang) == doctest::Approx(std::cos(0.3) * std::sin(-0.7)));
  CHECK(f.substitute(0, 0.0).is_zero());
}

TEST_CASE("CSE printer: shared subexpressions become temporaries, exact literals") {
  Pool p;
  Expr x = p.symbol("x"), y = p.symbol("y");
  Expr shared = p.add(p.sin(x), y);  // a sum inside two products
  CsePrinter pr(p, {{x->symbol, "x"}, {y->symbol, "y"}}, "");
  pr.assign({{"a", p.mul(shared, x)}, {"b", p.mul(shared, p.constant(-2.5))}});
  const std::string& code = pr.code();
  CHECK(code.find("const S t0 = y + sin(x);") != std::string::npos);
  CHECK(code.find("a = x*t0;") != std::string::npos);
  CHECK(code.find("b = -S(2.5)*t0;") != std::string::npos);
  CHECK(pr.ops().call == 1);
  CHECK(pr.ops().add == 2);  // one sum and one negation
  CHECK(pr.ops().mul == 2);
  CHECK(exact_literal(0.1) == "0.1");
  CHECK(std::stod(exact_literal(1.0 / 3.0)) == 1.0 / 3.0);
}
