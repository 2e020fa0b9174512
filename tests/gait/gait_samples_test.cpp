#include "runtime/gait/gait_samples.h"
#include "runtime/preset/thesis.h"

#include <limits>

#include <doctest/doctest.h>

#include "runtime/common/error.h"
#include "tests/gait/table6.h"

namespace bipedlqr::gait {
namespace {

using testing::kTable6;
using testing::kTable6Columns;
using testing::matches_to_4_decimals;

TEST_CASE("Table 6: the right SSP sampled at 0.1 s, positions to 4 decimals") {
  const GaitSamples s = sample_gait(Gait(thesis::right_ssp_conditions(), 0.9), 0.1);
  REQUIRE(s.num_steps() == 9);
  REQUIRE(s.position.rows() == 10);
  REQUIRE(s.position.cols() == 5);
  for (int k = 0; k < 10; ++k) {
    CHECK(s.times[k] == doctest::Approx(kTable6[k][0]).epsilon(1e-15));
    for (int c = 0; c < 5; ++c) {
      CAPTURE(k);
      CAPTURE(c);
      const double x = s.position(k, kTable6Columns[c]);
      CAPTURE(x);
      CHECK(matches_to_4_decimals(x, kTable6[k][1 + c]));
    }
  }
}

TEST_CASE("Table 6: the tabulated velocities are backward differences, zero at t = 0") {
  const GaitSamples s = sample_gait(Gait(thesis::right_ssp_conditions(), 0.9), 0.1);
  for (int k = 0; k < 10; ++k) {
    for (int c = 0; c < 5; ++c) {
      CAPTURE(k);
      CAPTURE(c);
      const double v = s.backward_velocity(k, kTable6Columns[c]);
      CAPTURE(v);
      CHECK(matches_to_4_decimals(v, kTable6[k][6 + c]));
    }
  }
  // And they are not the analytic derivative: at t = 0 that is q̇0 of Table 4, and at t = 0.5 the
  // hip's analytic velocity 1.0773 differs from the tabulated 1.086.
  CHECK(s.analytic_velocity(0, 0) == doctest::Approx(0.03));
  CHECK(s.backward_velocity(0, 0) == 0.0);
  CHECK(std::abs(s.analytic_velocity(5, 1) - 1.086) > 1e-3);
}

TEST_CASE("The samples' derivatives are what the header says") {
  const Gait gait(thesis::right_ssp_conditions(), 0.9);
  const GaitSamples s = sample_gait(gait, 0.1);
  CHECK(s.backward_acceleration.row(0).norm() == 0.0);
  for (int k = 1; k <= 9; ++k) {
    CAPTURE(k);
    const Eigen::RowVectorXd v = (s.position.row(k) - s.position.row(k - 1)) / 0.1;
    CHECK((s.backward_velocity.row(k) - v).cwiseAbs().maxCoeff() < 1e-12);
    const Eigen::RowVectorXd a = (s.backward_velocity.row(k) - s.backward_velocity.row(k - 1)) / 0.1;
    CHECK((s.backward_acceleration.row(k) - a).cwiseAbs().maxCoeff() < 1e-10);
    const double t = 0.1 * k;
    CHECK((s.analytic_velocity.row(k).transpose() - gait.velocity(t)).cwiseAbs().maxCoeff() < 1e-14);
    CHECK((s.analytic_acceleration.row(k).transpose() - gait.acceleration(t)).cwiseAbs().maxCoeff() < 1e-13);
  }
  // Row 1 of the acceleration is the first velocity sample over Δ (row 0 of the velocities is 0).
  CHECK(s.backward_acceleration(1, 2) == doctest::Approx(s.backward_velocity(1, 2) / 0.1));
}

TEST_CASE("The 1.8 s SSP at 0.1 s has 19 instants ending on the final conditions") {
  const GaitSamples s = sample_gait(Gait(thesis::right_ssp_conditions(), 1.8), 0.1);
  CHECK(s.num_steps() == 18);
  CHECK(s.times.size() == 19);
  CHECK(s.times[18] == 1.8);
  CHECK((s.position.row(18).transpose() - thesis::right_ssp_conditions().qf).cwiseAbs().maxCoeff() < 1e-13);
  // A finer step: Δ = 0.05 s.
  CHECK(sample_gait(Gait(thesis::right_ssp_conditions(), 0.9), 0.05).num_steps() == 18);
}

TEST_CASE("make_step_grid accepts steps that divide t_f within the tolerance, rejects the rest") {
  const StepGrid g = make_step_grid(0.9, 0.1, "test");
  CHECK(g.count == 9);
  CHECK(g.time(0) == 0.0);
  CHECK(g.time(9) == 0.9);
  CHECK(g.time(3) == doctest::Approx(0.3).epsilon(1e-15));
  CHECK(make_step_grid(0.9, 0.3, "test").count == 3);
  CHECK(make_step_grid(0.9, 0.9, "test").count == 1);
  CHECK(make_step_grid(0.9, 0.1 * (1 + 1e-11), "test").count == 9);

  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH_AS(make_step_grid(0.9, 0.2, "Caller"), doctest::Contains("Caller: step = 0.2 s does not divide"),
                       InvalidArgument);
  CHECK_THROWS_AS(make_step_grid(0.9, 0.1 * (1 + 1e-6), "test"), InvalidArgument);
  CHECK_THROWS_AS(make_step_grid(0.9, 1.0, "test"), InvalidArgument);
  CHECK_THROWS_AS(make_step_grid(0.9, 0.0, "test"), InvalidArgument);
  CHECK_THROWS_AS(make_step_grid(0.9, -0.1, "test"), InvalidArgument);
  CHECK_THROWS_AS(make_step_grid(0.9, nan, "test"), InvalidArgument);
  CHECK_THROWS_AS(make_step_grid(0.0, 0.1, "test"), InvalidArgument);
  CHECK_THROWS_AS(make_step_grid(-0.9, 0.1, "test"), InvalidArgument);
  CHECK_THROWS_AS(make_step_grid(std::numeric_limits<double>::infinity(), 0.1, "test"), InvalidArgument);
}

TEST_CASE("make_step_grid caps the step count at kMaxStepCount, naming the count") {
  // Regression: Δ = 1e-9 s over 0.9 s asked for 9·10⁸ instants and ended in std::bad_alloc.
  CHECK(make_step_grid(1.0, 1.0 / kMaxStepCount, "test").count == kMaxStepCount);
  CHECK_THROWS_WITH_AS(make_step_grid(1.0, 1.0 / (kMaxStepCount + 1), "test"),
                       doctest::Contains("10001 steps, more than the 10000 allowed"), InvalidArgument);
  CHECK_THROWS_WITH_AS(make_step_grid(0.9, 1e-9, "--step"), doctest::Contains("--step: t_f/Δ = 0.9 s / 1e-09 s"),
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(make_step_grid(0.9, 1e-9, "--step"), doctest::Contains("900000000 steps"), InvalidArgument);
  // A quotient that overflows is refused too, not cast to int.
  CHECK_THROWS_AS(make_step_grid(1e300, 1e-300, "test"), InvalidArgument);
}

TEST_CASE("sample_gait rejects a bad step with InvalidArgument naming sample_gait") {
  const Gait gait(thesis::right_ssp_conditions(), 0.9);
  CHECK_THROWS_WITH_AS(sample_gait(gait, 0.0), doctest::Contains("sample_gait: step"), InvalidArgument);
  CHECK_THROWS_AS(sample_gait(gait, -0.1), InvalidArgument);
  CHECK_THROWS_AS(sample_gait(gait, 0.25), InvalidArgument);
}

}  // namespace
}  // namespace bipedlqr::gait
