// sin_cos.h compiled with -ffast-math: the inline evaluation, whose reduction relies on exact IEEE
// rounding, steps aside and every double goes to std::sin / std::cos.
#include <doctest/doctest.h>

#include <cmath>

#include "leines2010/sin_cos.h"

#ifndef __FAST_MATH__
#error "this test must be compiled with -ffast-math"
#endif

TEST_CASE("sin_cos under -ffast-math: std::sin / std::cos for double") {
  using bipedlqr::generated::leines2010::sin_cos;
  for (double x = -40.0; x <= 40.0; x += 0.37) {
    CAPTURE(x);
    const auto sc = sin_cos(x);
    CHECK(sc.sin == std::sin(x));
    CHECK(sc.cos == std::cos(x));
  }
}
