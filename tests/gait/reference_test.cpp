#include "runtime/gait/reference.h"
#include "runtime/preset/thesis.h"

#include <limits>

#include <doctest/doctest.h>

#include "runtime/common/error.h"

namespace bipedlqr::gait {
namespace {

Reference make_reference(ReferenceMode mode) { return Reference(Gait(thesis::right_ssp_conditions(), 0.9), 0.1, mode); }

// Row k of the samples as r = [q; q̇_backward].
Eigen::VectorXd sample_row(const GaitSamples& s, int k) {
  Eigen::VectorXd r(2 * s.num_joints());
  r << s.position.row(k).transpose(), s.backward_velocity.row(k).transpose();
  return r;
}

double max_diff(const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return (a - b).cwiseAbs().maxCoeff(); }

TEST_CASE("Reference modes parse and print") {
  CHECK(parse_reference_mode("interpolated") == ReferenceMode::interpolated);
  CHECK(parse_reference_mode("held") == ReferenceMode::held);
  CHECK(parse_reference_mode("polynomial") == ReferenceMode::polynomial);
  CHECK(std::string(to_string(ReferenceMode::held)) == "held");
  CHECK_THROWS_WITH_AS(parse_reference_mode("spline"), doctest::Contains("'spline'"), InvalidArgument);
  CHECK(make_reference(ReferenceMode::interpolated).mode() == ReferenceMode::interpolated);
  CHECK(Reference(Gait(thesis::right_ssp_conditions(), 0.9), 0.1).mode() == ReferenceMode::interpolated);
}

TEST_CASE("interpolated: the samples at t_k, straight lines between them") {
  const Reference ref = make_reference(ReferenceMode::interpolated);
  const GaitSamples& s = ref.samples();
  for (int k = 0; k <= 9; ++k) {
    CAPTURE(k);
    CHECK(max_diff(ref.evaluate(0.1 * k), sample_row(s, k)) < 1e-14);
    CHECK(max_diff(ref.evaluate(s.times[k]), sample_row(s, k)) < 1e-14);
  }
  for (int k = 0; k < 9; ++k) {
    for (double frac : {0.25, 0.5, 0.9}) {
      CAPTURE(k);
      CAPTURE(frac);
      const Eigen::VectorXd expected = (1 - frac) * sample_row(s, k) + frac * sample_row(s, k + 1);
      CHECK(max_diff(ref.evaluate(0.1 * (k + frac)), expected) < 1e-13);
    }
  }
  // The velocity half ramps from 0 at t = 0 to Table 6's 0.2482 (left hip) at t = 0.1.
  CHECK(ref.evaluate(0.05)[5 + 2] == doctest::Approx(0.5 * s.backward_velocity(1, 2)));
}

TEST_CASE("held: sample k from t_k up to t_k + delta") {
  const Reference ref = make_reference(ReferenceMode::held);
  const GaitSamples& s = ref.samples();
  for (int k = 0; k <= 9; ++k) {
    CAPTURE(k);
    CHECK(ref.held_index(0.1 * k) == k);
    CHECK(max_diff(ref.evaluate(0.1 * k), sample_row(s, k)) == 0.0);
    if (k < 9) {
      CHECK(max_diff(ref.evaluate(0.1 * k + 0.05), sample_row(s, k)) == 0.0);
      CHECK(max_diff(ref.evaluate(0.1 * (k + 1) - 1e-6), sample_row(s, k)) == 0.0);
    }
  }
  // 0.3 and 3·0.1 = 0.30000000000000004 are the same instant.
  CHECK(ref.held_index(0.3) == 3);
  CHECK(ref.held_index(3 * 0.1) == 3);
  CHECK(ref.held_index(0.7) == 7);
}

TEST_CASE("polynomial: the cubic and its analytic derivative everywhere") {
  const Reference ref = make_reference(ReferenceMode::polynomial);
  const Gait& gait = ref.gait();
  for (double t : {0.0, 0.1, 0.15, 0.33, 0.5, 0.9}) {
    CAPTURE(t);
    const Eigen::VectorXd r = ref.evaluate(t);
    CHECK(max_diff(r.head(5), gait.position(t)) == 0.0);
    CHECK(max_diff(r.tail(5), gait.velocity(t)) == 0.0);
  }
  // At t = 0 the velocity is q̇0 of Table 4, not the tabulated 0.
  CHECK(ref.evaluate(0.0)[5] == doctest::Approx(0.03));
}

TEST_CASE("The three modes agree on positions at the step instants and differ between them") {
  const Reference a = make_reference(ReferenceMode::interpolated);
  const Reference b = make_reference(ReferenceMode::held);
  const Reference c = make_reference(ReferenceMode::polynomial);
  for (int k = 0; k <= 9; ++k) {
    CHECK(max_diff(a.evaluate(0.1 * k).head(5), c.evaluate(0.1 * k).head(5)) < 1e-14);
    CHECK(max_diff(b.evaluate(0.1 * k).head(5), c.evaluate(0.1 * k).head(5)) < 1e-14);
  }
  CHECK(max_diff(a.evaluate(0.33), b.evaluate(0.33)) > 1e-3);
  // (Not at 0.45 = t_f/2: every joint has q̇0 = q̇f, so q̈(0.45) = 0 and the chord meets the cubic.)
  CHECK(max_diff(a.evaluate(0.33).head(5), c.evaluate(0.33).head(5)) > 1e-4);
}

TEST_CASE("Outside 0..t_f every mode presents its end value") {
  for (ReferenceMode mode : {ReferenceMode::interpolated, ReferenceMode::held, ReferenceMode::polynomial}) {
    CAPTURE(to_string(mode));
    const Reference ref = make_reference(mode);
    CHECK(max_diff(ref.evaluate(-0.1), ref.evaluate(0.0)) == 0.0);
    CHECK(max_diff(ref.evaluate(0.9 + 1e-9), ref.evaluate(0.9)) == 0.0);
    CHECK(max_diff(ref.evaluate(5.0), ref.evaluate(0.9)) == 0.0);
  }
}

TEST_CASE("Reference rejects a bad step, a non-finite time and a wrong-size output") {
  const Gait gait(thesis::right_ssp_conditions(), 0.9);
  CHECK_THROWS_AS(Reference(gait, 0.0), InvalidArgument);
  CHECK_THROWS_AS(Reference(gait, -0.1), InvalidArgument);
  CHECK_THROWS_WITH_AS(Reference(gait, 0.4), doctest::Contains("does not divide"), InvalidArgument);
  const Reference ref(gait, 0.1);
  Eigen::VectorXd r(9);
  CHECK_THROWS_WITH_AS(ref.evaluate(0.1, r), doctest::Contains("expected 2n = 10"), InvalidArgument);
  CHECK_THROWS_AS(ref.evaluate(std::numeric_limits<double>::quiet_NaN()), InvalidArgument);
  CHECK_THROWS_AS(ref.held_index(std::numeric_limits<double>::infinity()), InvalidArgument);
}

}  // namespace
}  // namespace bipedlqr::gait
