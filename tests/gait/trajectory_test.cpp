#include "runtime/metrics/trajectory.h"

#include <limits>

#include <doctest/doctest.h>

#include "runtime/common/error.h"

namespace bipedlqr::metrics {
namespace {

constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;

TEST_CASE("Trajectory::Zeros sizes the matrices from the names") {
  const Trajectory t = Trajectory::Zeros({"a", "b", "c"}, {"a", "c"}, 4);
  CHECK(t.num_samples() == 4);
  CHECK(t.num_joints() == 3);
  CHECK(t.state.rows() == 4);
  CHECK(t.state.cols() == 6);
  CHECK(t.reference.cols() == 6);
  CHECK(t.torque.cols() == 2);
  CHECK(t.JointIndex("c") == 2);
  CHECK_THROWS_AS(t.JointIndex("d"), InvalidArgument);
  CHECK_NOTHROW(ValidateTrajectory(t, "test"));
  CHECK_THROWS_AS(Trajectory::Zeros({"a"}, {}, -1), InvalidArgument);
}

TEST_CASE("PositionErrorDeg and VelocityErrorDegPerS are (r - x) in degrees") {
  Trajectory t = Trajectory::Zeros({"a", "b"}, {}, 2);
  t.time << 0.0, 0.1;
  t.reference.row(0) << 0.5, 0.5, 1.0, 1.0;
  t.state.row(0) << 0.5 - 10 * kRadPerDeg, 0.5 + 2 * kRadPerDeg, 1.0 - 3 * kRadPerDeg, 1.0;
  const Eigen::MatrixXd ep = PositionErrorDeg(t);
  const Eigen::MatrixXd ev = VelocityErrorDegPerS(t);
  CHECK(ep(0, 0) == doctest::Approx(10.0));
  CHECK(ep(0, 1) == doctest::Approx(-2.0));
  CHECK(ev(0, 0) == doctest::Approx(3.0));
  CHECK(ev(0, 1) == doctest::Approx(0.0));
  CHECK(ep.rows() == 2);
  CHECK(ep.cols() == 2);
}

TEST_CASE("ValidateTrajectory names what is wrong") {
  const Trajectory good = Trajectory::Zeros({"a", "b"}, {"a"}, 3);
  Trajectory t = good;
  t.state.resize(3, 3);
  CHECK_THROWS_WITH_AS(ValidateTrajectory(t, "Caller"),
                       doctest::Contains("Caller: trajectory.state is 3 x 3, expected 3 x 4"),
                       InvalidArgument);
  t = good;
  t.reference.resize(2, 4);
  CHECK_THROWS_WITH_AS(ValidateTrajectory(t, "C"), doctest::Contains("trajectory.reference"),
                       InvalidArgument);
  t = good;
  t.torque.resize(3, 2);
  CHECK_THROWS_WITH_AS(ValidateTrajectory(t, "C"), doctest::Contains("trajectory.torque"),
                       InvalidArgument);
  t = good;
  t.time << 0.0, 0.2, 0.1;
  CHECK_THROWS_WITH_AS(ValidateTrajectory(t, "C"), doctest::Contains("decreases at sample 2"),
                       InvalidArgument);
  t = good;
  t.time[1] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(ValidateTrajectory(t, "C"), InvalidArgument);
  t = good;
  t.joint_names[1] = "a";
  CHECK_THROWS_WITH_AS(ValidateTrajectory(t, "C"), doctest::Contains("repeats 'a'"),
                       InvalidArgument);
  CHECK_THROWS_AS(ValidateTrajectory(Trajectory::Zeros({"a"}, {}, 0), "C"), InvalidArgument);
  CHECK_THROWS_AS(ValidateTrajectory(Trajectory::Zeros({}, {}, 2), "C"), InvalidArgument);
  // A repeated time (event sample) and a non-finite state (a failed run) are allowed.
  t = good;
  t.time << 0.0, 0.1, 0.1;
  t.state(2, 0) = std::numeric_limits<double>::quiet_NaN();
  CHECK_NOTHROW(ValidateTrajectory(t, "C"));
}

}  // namespace
}  // namespace bipedlqr::metrics
