#include "runtime/gait/path_polynomial.h"

#include <cmath>
#include <limits>

#include <doctest/doctest.h>

#include "runtime/common/error.h"

namespace bipedlqr::gait {
namespace {

TEST_CASE("solve_cubic_path meets the four boundary conditions of eq. (3)") {
  struct Case {
    double q0, qf, qd0, qdf, tf;
  };
  const Case cases[] = {{0.6632, 0.6632, 0.03, 0.03, 0.9},
                        {-0.6632, 0.0, 0.03, 0.03, 0.9},
                        {0.0, -0.6632, -0.03, -0.03, 1.8},
                        {1.0, -2.0, 0.5, -3.0, 0.37},
                        {0.0, 0.0, 0.0, 0.0, 2.0}};
  for (const Case& c : cases) {
    CAPTURE(c.q0);
    CAPTURE(c.qf);
    CAPTURE(c.tf);
    const CubicPath p = solve_cubic_path(c.q0, c.qf, c.qd0, c.qdf, c.tf);
    CHECK(p.position(0.0) == doctest::Approx(c.q0).epsilon(1e-14));
    CHECK(p.velocity(0.0) == doctest::Approx(c.qd0).epsilon(1e-14));
    CHECK(std::abs(p.position(c.tf) - c.qf) < 1e-13);
    CHECK(std::abs(p.velocity(c.tf) - c.qdf) < 1e-12);
  }
}

TEST_CASE("The derivatives are those of the position (central differences)") {
  const CubicPath p = solve_cubic_path(1.0, -2.0, 0.5, -3.0, 0.7);
  const double h = 1e-5;
  for (double t : {0.0, 0.13, 0.35, 0.7, 1.1}) {
    CAPTURE(t);
    CHECK(p.velocity(t) == doctest::Approx((p.position(t + h) - p.position(t - h)) / (2 * h)).epsilon(1e-8));
    CHECK(p.acceleration(t) == doctest::Approx((p.velocity(t + h) - p.velocity(t - h)) / (2 * h)).epsilon(1e-8));
  }
}

TEST_CASE("Eq. (4) as printed (a3 with -tf(qdf + qd0)) misses q(tf) but the corrected a3 meets it") {
  // Regression pin for the thesis' sign error: the printed a3 differs from the corrected one by
  // 2(qd0 + qdf)/tf², so its q(tf) misses qf by 2·tf·(qd0 + qdf) = 0.108 rad here.
  const double q0 = -0.6632, qf = 0.0, qd0 = 0.03, qdf = 0.03, tf = 0.9;
  const CubicPath p = solve_cubic_path(q0, qf, qd0, qdf, tf);
  CubicPath printed = p;
  printed.a3 = (2.0 * (q0 - qf) - tf * (qdf + qd0)) / (tf * tf * tf);
  CHECK(printed.position(tf) - qf == doctest::Approx(-2.0 * tf * (qd0 + qdf)));
  CHECK(std::abs(p.position(tf) - qf) < 1e-14);
}

TEST_CASE("solve_cubic_path rejects tf <= 0 and non-finite arguments") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(solve_cubic_path(0, 1, 0, 0, 0.0), InvalidArgument);
  CHECK_THROWS_AS(solve_cubic_path(0, 1, 0, 0, -0.9), InvalidArgument);
  CHECK_THROWS_AS(solve_cubic_path(0, 1, 0, 0, inf), InvalidArgument);
  CHECK_THROWS_AS(solve_cubic_path(nan, 1, 0, 0, 0.9), InvalidArgument);
  CHECK_THROWS_AS(solve_cubic_path(0, inf, 0, 0, 0.9), InvalidArgument);
  CHECK_THROWS_AS(solve_cubic_path(0, 1, nan, 0, 0.9), InvalidArgument);
  CHECK_THROWS_AS(solve_cubic_path(0, 1, 0, nan, 0.9), InvalidArgument);
  CHECK_THROWS_WITH_AS(solve_cubic_path(0, 1, 0, 0, -1.0), doctest::Contains("solve_cubic_path: tf"), InvalidArgument);
}

}  // namespace
}  // namespace bipedlqr::gait
