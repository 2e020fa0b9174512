// sin_cos.h as emitted for the default model: the inline double evaluation against long double
// sinl/cosl (error below 1.25 ulp of the result, the bound sin_cos.h states), its table, its
// fallback to std::sin / std::cos outside |x| < 2^15, and the std path for float; and the kernels
// against the same model generated with --libm-trig into another namespace (both linked here).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "leines2010/right_ssp.h"
#include "leines2010/sin_cos.h"
#include "leines2010_libm_trig/right_ssp.h"

namespace {

using bipedlqr::generated::leines2010::sin_cos;
namespace detail = bipedlqr::generated::leines2010::sin_cos_detail;

/// |y − exact| in units of the last place of exact (as a double); exact ≠ 0.
double ulps(double y, long double exact) {
  const double e = static_cast<double>(exact);
  const long double ulp = std::ldexp(1.0L, std::ilogb(e) - 52);
  return static_cast<double>(std::fabs(static_cast<long double>(y) - exact) / ulp);
}

struct Worst {
  double sin = 0, cos = 0;
  double sin_at = 0, cos_at = 0;
  void add(double x) {
    const auto sc = sin_cos(x);
    const long double s = sinl(x), c = cosl(x);
    if (s != 0) {
      const double u = ulps(sc.sin, s);
      if (u > sin) sin = u, sin_at = x;
    }
    if (c != 0) {
      const double u = ulps(sc.cos, c);
      if (u > cos) cos = u, cos_at = x;
    }
  }
};

}  // namespace

TEST_CASE("sin_cos: below 1.25 ulp of long double sinl/cosl") {
  // The reference must be more precise than double (x87 or quad long double).
  REQUIRE(std::numeric_limits<long double>::digits >= 64);
  std::mt19937_64 rng(20261214);
  // Within one table step (no reduction), joint-angle range, many turns, up to the fast path's bound.
  for (double range : {0.0245, 3.5, 100.0, 32767.0}) {
    CAPTURE(range);
    std::uniform_real_distribution<double> x(-range, range);
    Worst w;
    for (int i = 0; i < 200000; ++i) w.add(x(rng));
    CAPTURE(w.sin_at);
    CAPTURE(w.cos_at);
    MESSAGE("|x| <= " << range << ": max error sin " << w.sin << " ulp, cos " << w.cos << " ulp");
    CHECK(w.sin < 1.25);
    CHECK(w.cos < 1.25);
  }
  // Next to the table's nodes k·π/64, where the reduced argument cancels (and next to the zeros of
  // sin and cos, where the result is tiny), for small and large k.
  Worst w;
  const long double h = 3.14159265358979323846264338327950288L / 64;
  std::uniform_int_distribution<int> big(1, 667000);
  for (int i = 0; i < 20000; ++i) {
    const int k = i < 2000 ? i - 1000 : (i % 2 ? 1 : -1) * big(rng);
    double x = static_cast<double>(k * h);
    for (int step = 0; step < 4; ++step) x = std::nextafter(x, step % 2 ? 1e9 : -1e9);
    for (int step = 0; step < 8; ++step) {
      w.add(x);
      x = std::nextafter(x, 1e9);
    }
  }
  CAPTURE(w.sin_at);
  CAPTURE(w.cos_at);
  MESSAGE("next to k·pi/64: max error sin " << w.sin << " ulp, cos " << w.cos << " ulp");
  CHECK(w.sin < 1.25);
  CHECK(w.cos < 1.25);
}

TEST_CASE("sin_cos: the table holds sin(k·pi/64) as hi + lo") {
  const long double h = 3.14159265358979323846264338327950288L / 64;
  for (int k = 0; k < 128; ++k) {
    CAPTURE(k);
    const double hi = detail::sin_table[k][0], lo = detail::sin_table[k][1];
    // sin(k·π/64) from a first-quadrant argument (sin(π − y) = sin y, sin(π + y) = −sin y), so that
    // long double's error in k·π/64 stays below 2^-64.
    const int m = k % 64, j = m <= 32 ? m : 64 - m;
    const long double exact = (k < 64 ? 1 : -1) * sinl(j * h);
    // hi is the double nearest the value, lo is below half an ulp of hi, and hi + lo matches the
    // value to long double precision (whose own error is about 2^-64).
    CHECK(hi == static_cast<double>(static_cast<long double>(hi) + lo));
    CHECK(std::fabs(static_cast<long double>(hi) + lo - exact) <= 0x1p-62L);
    if (hi != 0) CHECK(std::fabs(lo) <= std::ldexp(1.0, std::ilogb(hi) - 53));
    // cos(k·π/64) is entry k + 32.
    CHECK(std::fabs(static_cast<long double>(detail::sin_table[(k + 32) % 128][0]) - cosl(k * h)) <= 0x1p-54L);
  }
  CHECK(detail::sin_table[0][0] == 0.0);
  CHECK(detail::sin_table[32][0] == 1.0);
  CHECK(detail::sin_table[64][0] == 0.0);
  CHECK(detail::sin_table[96][0] == -1.0);
}

TEST_CASE("sin_cos: special arguments and the libm fallback") {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (double x : {nan, inf, -inf}) {
    CAPTURE(x);
    const auto sc = sin_cos(x);
    CHECK(std::isnan(sc.sin));
    CHECK(std::isnan(sc.cos));
  }
  // |x| >= 2^15: exactly std::sin / std::cos.
  for (double x : {32768.0, -32768.0, 1e6, -7.5e22, 1e300}) {
    CAPTURE(x);
    const auto sc = sin_cos(x);
    CHECK(sc.sin == std::sin(x));
    CHECK(sc.cos == std::cos(x));
  }
  // Just inside the bound: the inline path, still accurate.
  const double inside = std::nextafter(32768.0, 0.0);
  CHECK(ulps(sin_cos(inside).sin, sinl(inside)) < 1.25);
  CHECK(ulps(sin_cos(-inside).cos, cosl(-inside)) < 1.25);
  for (double zero : {0.0, -0.0}) {
    const auto sc = sin_cos(zero);
    CHECK(sc.sin == 0.0);
    CHECK(sc.cos == 1.0);
  }
  CHECK(sin_cos(1e-300).sin == 1e-300);
  CHECK(sin_cos(std::numeric_limits<double>::denorm_min()).sin == std::numeric_limits<double>::denorm_min());
}

TEST_CASE("sin_cos: float goes to std::sin / std::cos") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> x(-10.0f, 10.0f);
  for (int i = 0; i < 1000; ++i) {
    const float v = x(rng);
    const auto sc = sin_cos(v);
    static_assert(std::is_same_v<decltype(sc.sin), float>);
    CHECK(sc.sin == std::sin(v));
    CHECK(sc.cos == std::cos(v));
  }
}

TEST_CASE("sin_cos: the double kernels use the inline sin_cos; --libm-trig kernels agree to rounding") {
  namespace inl = bipedlqr::generated::leines2010::right_ssp;
  namespace lib = bipedlqr::generated::leines2010_libm_trig::right_ssp;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(-3.2, 3.2), rate(-4, 4), torque(-100, 100);
  int differ = 0;
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    double q[inl::num_q], qd[inl::num_q], u[inl::num_u], a[inl::num_q], b[inl::num_q];
    for (double& v : q) v = angle(rng);
    for (double& v : qd) v = rate(rng);
    for (double& v : u) v = torque(rng);
    inl::forward_dynamics(q, qd, u, a);
    lib::forward_dynamics(q, qd, u, b);
    double diff = 0, scale = 0;
    for (int j = 0; j < inl::num_q; ++j)
      diff = std::max(diff, std::fabs(a[j] - b[j])), scale = std::max(scale, std::fabs(b[j]));
    worst = std::max(worst, diff / scale);
    differ += diff != 0;
  }
  MESSAGE("forward_dynamics inline vs --libm-trig: " << differ << " of 2000 states differ, max " << worst
                                                     << " relative");
  CHECK(differ > 0);     // the inline overload is the one the double kernels call
  CHECK(worst < 1e-13);  // and it changes nothing but rounding
}
