#include "runtime/metrics/trajectory.h"

#include <limits>

#include <doctest/doctest.h>

#include "runtime/common/error.h"

namespace bipedlqr::metrics {
namespace {

constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;

TEST_CASE("Trajectory::zeros sizes the matrices from the names") {
  const Trajectory t = Trajectory::zeros({"a", "b", "c"}, {"a", "c"}, 4);
  CHECK(t.num_samples() == 4);
  CHECK(t.num_joints() == 3);
  CHECK(t.state.rows() == 4);
  CHECK(t.state.cols() == 6);
  CHECK(t.reference.cols() == 6);
  CHECK(t.torque.cols() == 2);
  CHECK(t.joint_index("c") == 2);
  CHECK_THROWS_AS(t.joint_index("d"), InvalidArgument);
  CHECK_NOTHROW(validate_trajectory(t, "test"));
  CHECK_THROWS_AS(Trajectory::zeros({"a"}, {}, -1), InvalidArgument);
}

TEST_CASE("position_error_deg and velocity_error_deg_per_s are (r - x) in degrees") {
  Trajectory t = Trajectory::zeros({"a", "b"}, {}, 2);
  t.time << 0.0, 0.1;
  t.reference.row(0) << 0.5, 0.5, 1.0, 1.0;
  t.state.row(0) << 0.5 - 10 * kRadPerDeg, 0.5 + 2 * kRadPerDeg, 1.0 - 3 * kRadPerDeg, 1.0;
  const Eigen::MatrixXd ep = position_error_deg(t);
  const Eigen::MatrixXd ev = velocity_error_deg_per_s(t);
  CHECK(ep(0, 0) == doctest::Approx(10.0));
  CHECK(ep(0, 1) == doctest::Approx(-2.0));
  CHECK(ev(0, 0) == doctest::Approx(3.0));
  CHECK(ev(0, 1) == doctest::Approx(0.0));
  CHECK(ep.rows() == 2);
  CHECK(ep.cols() == 2);
}

TEST_CASE("validate_trajectory names what is wrong") {
  const Trajectory good = Trajectory::zeros({"a", "b"}, {"a"}, 3);
  Trajectory t = good;
  t.state.resize(3, 3);
  CHECK_THROWS_WITH_AS(validate_trajectory(t, "Caller"),
                       doctest::Contains("Caller: trajectory.state is 3 x 3, expected 3 x 4"), InvalidArgument);
  t = good;
  t.reference.resize(2, 4);
  CHECK_THROWS_WITH_AS(validate_trajectory(t, "C"), doctest::Contains("trajectory.reference"), InvalidArgument);
  t = good;
  t.torque.resize(3, 2);
  CHECK_THROWS_WITH_AS(validate_trajectory(t, "C"), doctest::Contains("trajectory.torque"), InvalidArgument);
  t = good;
  t.time << 0.0, 0.2, 0.1;
  CHECK_THROWS_WITH_AS(validate_trajectory(t, "C"), doctest::Contains("decreases at sample 2"), InvalidArgument);
  t = good;
  t.time[1] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(validate_trajectory(t, "C"), InvalidArgument);
  t = good;
  t.joint_names[1] = "a";
  CHECK_THROWS_WITH_AS(validate_trajectory(t, "C"), doctest::Contains("repeats 'a'"), InvalidArgument);
  CHECK_THROWS_AS(validate_trajectory(Trajectory::zeros({"a"}, {}, 0), "C"), InvalidArgument);
  CHECK_THROWS_AS(validate_trajectory(Trajectory::zeros({}, {}, 2), "C"), InvalidArgument);
  // A repeated time (event sample) and a non-finite state (a failed run) are allowed.
  t = good;
  t.time << 0.0, 0.1, 0.1;
  t.state(2, 0) = std::numeric_limits<double>::quiet_NaN();
  CHECK_NOTHROW(validate_trajectory(t, "C"));
}

}  // namespace
}  // namespace bipedlqr::metrics
