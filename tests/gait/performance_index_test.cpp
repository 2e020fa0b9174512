#include "runtime/metrics/performance_index.h"
#include "runtime/preset/thesis.h"

#include <cmath>
#include <limits>

#include <doctest/doctest.h>

#include "runtime/common/error.h"
#include "runtime/gait/reference.h"

namespace bipedlqr::metrics {
namespace {

constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;

// Three joints, b passive (no torque column); samples every 0.05 s over a 0.2 s "SSP" with Δ = 0.1,
// so the step instants are rows 0, 2, 4 and rows 1, 3 are in between. Errors are chosen in degrees;
// the reference is an arbitrary offset and x = r − e, so a sign slip (x − r) shows.
struct HandMade {
  Trajectory trajectory;
  MetricsOptions options;
};

HandMade make_hand_made() {
  HandMade h;
  Trajectory& t = h.trajectory;
  t = Trajectory::zeros({"a", "b", "c"}, {"a", "c"}, 5);
  t.time << 0.0, 0.05, 0.1, 0.15, 0.2;
  Eigen::MatrixXd ep(5, 3), ev(5, 3);
  ep << 1, 2, 0,  //
      10, 0, 0,   // between instants: only the dense peak sees it
      0, -3, 1,   //
      0, 0, 0,    //
      2, 0, -2;   //
  ev << 0, 0, 0,  //
      0, -20, 0,  //
      3, 4, 0,    //
      0, 0, 0,    //
      0, 0, 5;    //
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 6; ++j) t.reference(i, j) = 0.1 * (j + 1) + 0.01 * i;
  }
  t.state.leftCols(3) = t.reference.leftCols(3) - kRadPerDeg * ep;
  t.state.rightCols(3) = t.reference.rightCols(3) - kRadPerDeg * ev;
  t.torque.col(0) << 1, -7, 3, 0, 2;
  t.torque.col(1) << 0, 0, 0, 4, -1;
  h.options.duration = 0.2;
  h.options.step = 0.1;
  return h;
}

TEST_CASE("PI of eq. (35) on a hand-made trajectory: all joints and the actuated subset") {
  const HandMade h = make_hand_made();
  const TrajectoryMetrics m = compute_metrics(h.trajectory, h.options);
  REQUIRE(m.step_rows.size() == 3);
  CHECK(m.step_rows[0] == 0);
  CHECK(m.step_rows[1] == 2);
  CHECK(m.step_rows[2] == 4);
  // Positions: (1 + 4 + 0) + (0 + 9 + 1) + (4 + 0 + 4) = 23 deg²; subset {a, c}: 5 + 5 = 10.
  CHECK(m.all.position == doctest::Approx(23.0).epsilon(1e-12));
  CHECK(m.subset.position == doctest::Approx(10.0).epsilon(1e-12));
  // Velocities: 0 + (9 + 16) + 25 = 50 (deg/s)²; subset {a, c}: 9 + 25 = 34.
  CHECK(m.all.velocity == doctest::Approx(50.0).epsilon(1e-12));
  CHECK(m.subset.velocity == doctest::Approx(34.0).epsilon(1e-12));
  // The default subset is the actuated joints, i.e. the torque columns.
  CHECK(m.subset_names == std::vector<std::string>{"a", "c"});
  // The per-instant terms.
  CHECK(m.position_pi_terms[0] == doctest::Approx(5.0));
  CHECK(m.position_pi_terms[1] == doctest::Approx(10.0));
  CHECK(m.position_pi_terms[2] == doctest::Approx(8.0));
  CHECK(m.velocity_pi_terms[1] == doctest::Approx(25.0));
}

TEST_CASE("Peak and end errors per joint, at the instants and over every sample, and peak torque") {
  const HandMade h = make_hand_made();
  const TrajectoryMetrics m = compute_metrics(h.trajectory, h.options);
  const auto approx = [](const Eigen::VectorXd& v, std::initializer_list<double> e) {
    REQUIRE(v.size() == static_cast<Eigen::Index>(e.size()));
    int i = 0;
    for (double x : e) {
      CAPTURE(i);
      CHECK(v[i++] == doctest::Approx(x).epsilon(1e-12));
    }
  };
  approx(m.peak_position_error_deg, {2, 3, 2});
  approx(m.peak_velocity_error_deg_per_s, {3, 4, 5});
  approx(m.end_position_error_deg, {2, 0, -2});
  approx(m.end_velocity_error_deg_per_s, {0, 0, 5});
  approx(m.dense_peak_position_error_deg, {10, 3, 2});
  approx(m.dense_peak_velocity_error_deg_per_s, {3, 20, 5});
  approx(m.peak_abs_torque, {7, 4});
  CHECK(m.torque_names == std::vector<std::string>{"a", "c"});
}

TEST_CASE("An explicit subset, and the step instants found within the time tolerance") {
  HandMade h = make_hand_made();
  h.options.subset = {"b"};
  h.trajectory.time[2] = 0.1 + 1e-12;
  h.trajectory.time[4] = 0.2 - 1e-12;
  const TrajectoryMetrics m = compute_metrics(h.trajectory, h.options);
  CHECK(m.subset.position == doctest::Approx(4.0 + 9.0));
  CHECK(m.subset.velocity == doctest::Approx(16.0));
  CHECK(m.all.position == doctest::Approx(23.0));

  h.options.subset = {"z"};
  CHECK_THROWS_WITH_AS(compute_metrics(h.trajectory, h.options), doctest::Contains("subset joint 'z'"),
                       InvalidArgument);
}

TEST_CASE("With two samples at one instant the later one (after the event) is scored") {
  Trajectory t = Trajectory::zeros({"a"}, {"a"}, 4);
  t.time << 0.0, 0.1, 0.1, 0.2;
  t.reference.col(0) << 0.0, 1.0, 2.0, 0.0;  // a reference held over [t_k, t_k + Δ) jumps at 0.1
  MetricsOptions o;
  o.duration = 0.2;
  o.step = 0.1;
  const TrajectoryMetrics m = compute_metrics(t, o);
  CHECK(m.step_rows[1] == 2);
  CHECK(m.all.position == doctest::Approx(std::pow(2.0 / kRadPerDeg, 2)));
}

TEST_CASE("A missing step instant, bad options and a bad trajectory throw InvalidArgument") {
  HandMade h = make_hand_made();
  h.trajectory.time[2] = 0.1 + 1e-6;
  CHECK_THROWS_WITH_AS(compute_metrics(h.trajectory, h.options),
                       doctest::Contains("no sample at step instant t_1 = 0.1 s"), InvalidArgument);
  h = make_hand_made();
  h.options.duration = 0.4;  // the run ends at 0.2 s: t_3, t_4 are missing
  CHECK_THROWS_WITH_AS(compute_metrics(h.trajectory, h.options), doctest::Contains("t_3"), InvalidArgument);
  h = make_hand_made();
  h.options.step = 0.0;
  CHECK_THROWS_AS(compute_metrics(h.trajectory, h.options), InvalidArgument);
  h.options.step = 0.15;
  CHECK_THROWS_WITH_AS(compute_metrics(h.trajectory, h.options), doctest::Contains("does not divide"), InvalidArgument);
  h = make_hand_made();
  h.options.time_tolerance = -1.0;
  CHECK_THROWS_AS(compute_metrics(h.trajectory, h.options), InvalidArgument);
  h = make_hand_made();
  h.trajectory.torque.resize(5, 1);
  CHECK_THROWS_WITH_AS(compute_metrics(h.trajectory, h.options),
                       doctest::Contains("compute_metrics: trajectory.torque"), InvalidArgument);
}

TEST_CASE("A non-finite sample propagates into the figures it enters") {
  HandMade h = make_hand_made();
  h.trajectory.state(4, 1) = std::numeric_limits<double>::quiet_NaN();
  const TrajectoryMetrics m = compute_metrics(h.trajectory, h.options);
  CHECK(std::isnan(m.all.position));
  CHECK(std::isnan(m.peak_position_error_deg[1]));
  CHECK(m.subset.position == doctest::Approx(10.0));  // b is not in the subset
  CHECK(m.peak_position_error_deg[0] == doctest::Approx(2.0));
}

TEST_CASE("Cross-check with the gait: the interpolated reference against the polynomial") {
  // A plant that follows the polynomial exactly, against the thesis' (interpolated) reference:
  // at t_k the position errors vanish and the velocity errors are backward difference − analytic.
  const gait::Reference ref(gait::Gait(thesis::right_ssp_conditions(), 0.9), 0.1);
  const gait::GaitSamples& s = ref.samples();
  const int rows = 91;
  Trajectory t = Trajectory::zeros(s.joint_names, s.joint_names, rows);
  for (int i = 0; i < rows; ++i) {
    t.time[i] = 0.01 * i;
    t.reference.row(i) = ref.evaluate(t.time[i]).transpose();
    t.state.row(i) << ref.gait().position(t.time[i]).transpose(), ref.gait().velocity(t.time[i]).transpose();
  }
  MetricsOptions o;
  o.duration = thesis::kSspDuration;
  o.step = thesis::kStep;
  const TrajectoryMetrics m = compute_metrics(t, o);
  CHECK(m.all.position < 1e-20);
  const double expected = ((s.backward_velocity - s.analytic_velocity) / kRadPerDeg).squaredNorm();
  CHECK(m.all.velocity == doctest::Approx(expected).epsilon(1e-12));
  CHECK(m.subset.velocity == doctest::Approx(expected).epsilon(1e-12));
  // Between the instants the interpolated positions leave the polynomial.
  CHECK(m.dense_peak_position_error_deg.maxCoeff() > 1e-3);
}

}  // namespace
}  // namespace bipedlqr::metrics
