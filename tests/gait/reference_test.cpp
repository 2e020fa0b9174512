#include "runtime/gait/reference.h"

#include <limits>

#include <doctest/doctest.h>

#include "runtime/common/error.h"

namespace bipedlqr::gait {
namespace {

Reference MakeReference(ReferenceMode mode) {
  return Reference(Gait(RightSspConditions(), 0.9), 0.1, mode);
}

// Row k of the samples as r = [q; q̇_backward].
Eigen::VectorXd SampleRow(const GaitSamples& s, int k) {
  Eigen::VectorXd r(2 * s.num_joints());
  r << s.position.row(k).transpose(), s.backward_velocity.row(k).transpose();
  return r;
}

double MaxDiff(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

TEST_CASE("Reference modes parse and print") {
  CHECK(ParseReferenceMode("interpolated") == ReferenceMode::kInterpolated);
  CHECK(ParseReferenceMode("held") == ReferenceMode::kHeld);
  CHECK(ParseReferenceMode("polynomial") == ReferenceMode::kPolynomial);
  CHECK(ToString(ReferenceMode::kHeld) == "held");
  CHECK_THROWS_WITH_AS(ParseReferenceMode("spline"), doctest::Contains("'spline'"),
                       InvalidArgument);
  CHECK(MakeReference(ReferenceMode::kInterpolated).mode() == ReferenceMode::kInterpolated);
  CHECK(Reference(Gait(RightSspConditions(), 0.9)).mode() == ReferenceMode::kInterpolated);
}

TEST_CASE("interpolated: the samples at t_k, straight lines between them") {
  const Reference ref = MakeReference(ReferenceMode::kInterpolated);
  const GaitSamples& s = ref.samples();
  for (int k = 0; k <= 9; ++k) {
    CAPTURE(k);
    CHECK(MaxDiff(ref.Evaluate(0.1 * k), SampleRow(s, k)) < 1e-14);
    CHECK(MaxDiff(ref.Evaluate(s.times[k]), SampleRow(s, k)) < 1e-14);
  }
  for (int k = 0; k < 9; ++k) {
    for (double frac : {0.25, 0.5, 0.9}) {
      CAPTURE(k);
      CAPTURE(frac);
      const Eigen::VectorXd expected = (1 - frac) * SampleRow(s, k) + frac * SampleRow(s, k + 1);
      CHECK(MaxDiff(ref.Evaluate(0.1 * (k + frac)), expected) < 1e-13);
    }
  }
  // The velocity half ramps from 0 at t = 0 to Table 6's 0.2482 (left hip) at t = 0.1.
  CHECK(ref.Evaluate(0.05)[5 + 2] == doctest::Approx(0.5 * s.backward_velocity(1, 2)));
}

TEST_CASE("held: sample k from t_k up to t_k + delta") {
  const Reference ref = MakeReference(ReferenceMode::kHeld);
  const GaitSamples& s = ref.samples();
  for (int k = 0; k <= 9; ++k) {
    CAPTURE(k);
    CHECK(ref.HeldIndex(0.1 * k) == k);
    CHECK(MaxDiff(ref.Evaluate(0.1 * k), SampleRow(s, k)) == 0.0);
    if (k < 9) {
      CHECK(MaxDiff(ref.Evaluate(0.1 * k + 0.05), SampleRow(s, k)) == 0.0);
      CHECK(MaxDiff(ref.Evaluate(0.1 * (k + 1) - 1e-6), SampleRow(s, k)) == 0.0);
    }
  }
  // 0.3 and 3·0.1 = 0.30000000000000004 are the same instant.
  CHECK(ref.HeldIndex(0.3) == 3);
  CHECK(ref.HeldIndex(3 * 0.1) == 3);
  CHECK(ref.HeldIndex(0.7) == 7);
}

TEST_CASE("polynomial: the cubic and its analytic derivative everywhere") {
  const Reference ref = MakeReference(ReferenceMode::kPolynomial);
  const Gait& gait = ref.gait();
  for (double t : {0.0, 0.1, 0.15, 0.33, 0.5, 0.9}) {
    CAPTURE(t);
    const Eigen::VectorXd r = ref.Evaluate(t);
    CHECK(MaxDiff(r.head(5), gait.Position(t)) == 0.0);
    CHECK(MaxDiff(r.tail(5), gait.Velocity(t)) == 0.0);
  }
  // At t = 0 the velocity is q̇0 of Table 4, not the tabulated 0.
  CHECK(ref.Evaluate(0.0)[5] == doctest::Approx(0.03));
}

TEST_CASE("The three modes agree on positions at the step instants and differ between them") {
  const Reference a = MakeReference(ReferenceMode::kInterpolated);
  const Reference b = MakeReference(ReferenceMode::kHeld);
  const Reference c = MakeReference(ReferenceMode::kPolynomial);
  for (int k = 0; k <= 9; ++k) {
    CHECK(MaxDiff(a.Evaluate(0.1 * k).head(5), c.Evaluate(0.1 * k).head(5)) < 1e-14);
    CHECK(MaxDiff(b.Evaluate(0.1 * k).head(5), c.Evaluate(0.1 * k).head(5)) < 1e-14);
  }
  CHECK(MaxDiff(a.Evaluate(0.33), b.Evaluate(0.33)) > 1e-3);
  // (Not at 0.45 = t_f/2: every joint has q̇0 = q̇f, so q̈(0.45) = 0 and the chord meets the cubic.)
  CHECK(MaxDiff(a.Evaluate(0.33).head(5), c.Evaluate(0.33).head(5)) > 1e-4);
}

TEST_CASE("Outside 0..t_f every mode presents its end value") {
  for (ReferenceMode mode :
       {ReferenceMode::kInterpolated, ReferenceMode::kHeld, ReferenceMode::kPolynomial}) {
    CAPTURE(ToString(mode));
    const Reference ref = MakeReference(mode);
    CHECK(MaxDiff(ref.Evaluate(-0.1), ref.Evaluate(0.0)) == 0.0);
    CHECK(MaxDiff(ref.Evaluate(0.9 + 1e-9), ref.Evaluate(0.9)) == 0.0);
    CHECK(MaxDiff(ref.Evaluate(5.0), ref.Evaluate(0.9)) == 0.0);
  }
}

TEST_CASE("Reference rejects a bad step, a non-finite time and a wrong-size output") {
  const Gait gait(RightSspConditions(), 0.9);
  CHECK_THROWS_AS(Reference(gait, 0.0), InvalidArgument);
  CHECK_THROWS_AS(Reference(gait, -0.1), InvalidArgument);
  CHECK_THROWS_WITH_AS(Reference(gait, 0.4), doctest::Contains("does not divide"), InvalidArgument);
  const Reference ref(gait, 0.1);
  Eigen::VectorXd r(9);
  CHECK_THROWS_WITH_AS(ref.Evaluate(0.1, r), doctest::Contains("expected 2n = 10"),
                       InvalidArgument);
  CHECK_THROWS_AS(ref.Evaluate(std::numeric_limits<double>::quiet_NaN()), InvalidArgument);
  CHECK_THROWS_AS(ref.HeldIndex(std::numeric_limits<double>::infinity()), InvalidArgument);
}

}  // namespace
}  // namespace bipedlqr::gait
