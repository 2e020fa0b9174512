// Bézier paths and Bézier gait files (runtime/gait/path_polynomial.h, gait_file.h): the derivatives,
// the equivalence with the cubic, the file's round trip to the last bit and its refusals.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "runtime/common/error.h"
#include "runtime/gait/gait.h"
#include "runtime/gait/gait_file.h"
#include "runtime/gait/path_polynomial.h"

using namespace bipedlqr;
using namespace bipedlqr::gait;

namespace {

const std::vector<std::string> kRight = {"right_knee", "right_hip", "left_hip", "right_ankle", "left_knee"};

GaitFile designed_file() {
  Eigen::MatrixXd alpha(5, 6);
  alpha << 0.31, 0.35, 0.12, -0.02, 0.05, 0.1,  //
      -0.2, -0.25, -0.3, -0.1, 0.0, 0.05,       //
      0.4, 0.3, 0.2, 0.1, 0.0, -0.1,            //
      0.05, 0.1, 0.15, 0.2, 0.25, 0.3,          //
      -0.5, -0.6, -0.9, -0.7, -0.3, -0.1;
  GaitFile f;
  f.source = "designed";
  f.phase = "right_ssp";
  f.conditions = bezier_conditions(kRight, alpha, 0.7);
  GaitDesignRecord d;
  d.model = "leines2010";
  d.objective = "torque";
  d.feasible = true;
  d.figures = {{"cost", 1234.5678901234567}, {"min_clearance_m", 1.0 / 3.0}};
  f.design = d;
  return f;
}

}  // namespace

TEST_CASE("A Bézier path: its boundary values, derivatives against differences, degree 3 equals the cubic") {
  const double alpha[] = {0.3, -0.1, 0.7, 0.2, -0.4, 0.5};
  const BezierPath p = make_bezier_path(alpha, 6, 0.8);
  CHECK(p.position(0) == doctest::Approx(0.3).epsilon(1e-15));
  CHECK(p.position(0.8) == doctest::Approx(0.5).epsilon(1e-15));
  CHECK(p.velocity(0) == doctest::Approx(5 * (-0.1 - 0.3) / 0.8).epsilon(1e-14));
  CHECK(p.velocity(0.8) == doctest::Approx(5 * (0.5 + 0.4) / 0.8).epsilon(1e-14));
  for (double t : {0.05, 0.31, 0.66}) {
    const double h = 1e-5;
    CHECK(p.velocity(t) == doctest::Approx((p.position(t + h) - p.position(t - h)) / (2 * h)).epsilon(1e-8));
    CHECK(p.acceleration(t) == doctest::Approx((p.velocity(t + h) - p.velocity(t - h)) / (2 * h)).epsilon(1e-8));
  }
  // A cubic with q0, qf, qd0, qdf is the Bézier α = (q0, q0 + T qd0/3, qf − T qdf/3, qf).
  const double q0 = 0.4, qf = -0.2, qd0 = 0.5, qdf = -1.0, T = 0.9;
  const CubicPath c = solve_cubic_path(q0, qf, qd0, qdf, T);
  const double a3[] = {q0, q0 + T * qd0 / 3, qf - T * qdf / 3, qf};
  const BezierPath b = make_bezier_path(a3, 4, T);
  for (double t : {0.0, 0.2, 0.45, 0.9}) {
    CHECK(b.position(t) == doctest::Approx(c.position(t)).epsilon(1e-14));
    CHECK(b.velocity(t) == doctest::Approx(c.velocity(t)).epsilon(1e-13));
    CHECK(b.acceleration(t) == doctest::Approx(c.acceleration(t)).epsilon(1e-12));
  }
  CHECK_THROWS_AS(make_bezier_path(alpha, 1, 0.8), InvalidArgument);
  CHECK_THROWS_AS(make_bezier_path(alpha, 6, 0.0), InvalidArgument);
}

TEST_CASE("A Bézier gait file round-trips: the same numbers and the same trajectory to the last bit") {
  const GaitFile f = designed_file();
  const std::string text = gait_file_text(f, "bipedlqr gait design\nsecond line");
  CHECK(text.rfind("# bipedlqr gait design\n# second line\n", 0) == 0);
  const GaitFile back = parse_gait_file(text, "back.toml");
  CHECK(back.conditions.bezier == f.conditions.bezier);
  CHECK(back.conditions.duration == f.conditions.duration);
  CHECK(back.conditions.q0 == f.conditions.q0);
  CHECK(back.conditions.qd0 == f.conditions.qd0);
  REQUIRE(back.design);
  CHECK(back.design->objective == "torque");
  CHECK(back.design->feasible);
  CHECK(back.design->figures == f.design->figures);
  const Gait a(f.conditions, 0.7), b(back.conditions, 0.7);
  double worst = 0;
  for (int k = 0; k <= 70; ++k) {
    const double t = 0.01 * k;
    worst = std::max({worst, (a.position(t) - b.position(t)).cwiseAbs().maxCoeff(),
                      (a.velocity(t) - b.velocity(t)).cwiseAbs().maxCoeff(),
                      (a.acceleration(t) - b.acceleration(t)).cwiseAbs().maxCoeff()});
  }
  CHECK(worst == 0.0);
  // The left phase walks the mirror, reordered to its coordinates, with its coefficients.
  const std::vector<std::string> left = {"right_knee", "left_ankle", "right_hip", "left_hip", "left_knee"};
  const GaitConditions l = gait_for_phase(back, "left_ssp", left);
  CHECK(l.bezier.row(0) == f.conditions.bezier.row(4));  // right_knee ← the right phase's left_knee
  CHECK(l.bezier.row(1) == f.conditions.bezier.row(3));  // left_ankle ← right_ankle
  CHECK(l.bezier.row(4) == f.conditions.bezier.row(0));  // left_knee ← right_knee
  CHECK(l.duration == 0.7);
  // A cubic gait written and read back is the same too.
  GaitFile cubic;
  cubic.phase = "right_ssp";
  cubic.conditions.joint_names = {"right_knee"};
  cubic.conditions.q0 = Eigen::VectorXd::Constant(1, 0.1 + 0.2);
  cubic.conditions.qf = Eigen::VectorXd::Constant(1, -1.0 / 7.0);
  cubic.conditions.qd0 = Eigen::VectorXd::Constant(1, 0.0);
  cubic.conditions.qdf = Eigen::VectorXd::Constant(1, 2.0 / 3.0);
  const GaitFile cb = parse_gait_file(gait_file_text(cubic), "c.toml");
  CHECK(cb.conditions.q0 == cubic.conditions.q0);
  CHECK(cb.conditions.qf == cubic.conditions.qf);
  CHECK(cb.conditions.qdf == cubic.conditions.qdf);
  CHECK_FALSE(cb.design);
}

TEST_CASE("A gait of two different steps ([next]) round-trips and gives each phase its own conditions") {
  GaitFile f = designed_file();
  f.next_phase = "left_ssp";
  GaitConditions next = f.conditions;
  next.joint_names = {"left_knee", "left_hip", "right_hip", "left_ankle", "right_knee"};
  next.bezier *= 0.5;
  f.next = bezier_conditions(next.joint_names, next.bezier, 0.7);
  f.design->free_joint = "left_knee";
  const GaitFile back = parse_gait_file(gait_file_text(f), "two.toml");
  REQUIRE(back.next);
  CHECK(back.next_phase == "left_ssp");
  CHECK(back.next->bezier == f.next->bezier);
  CHECK(back.design->free_joint == "left_knee");
  // The left SSP walks the [next], not the mirror; a third phase is refused.
  const std::vector<std::string> left = {"left_knee", "left_hip", "right_hip", "left_ankle", "right_knee"};
  CHECK(gait_for_phase(back, "left_ssp", left).bezier == f.next->bezier);
  CHECK(gait_for_phase(back, "right_ssp", kRight).bezier == f.conditions.bezier);
  CHECK_THROWS_WITH_AS(gait_for_phase(back, "middle_ssp", left), doctest::Contains("not middle_ssp"), InvalidArgument);
  // [next] must name the other phase, with the same kind and degree.
  const std::string head =
      "phase = \"right_ssp\"\nduration_s = 0.8\n[[joint]]\nname = \"a\"\nbezier_rad = [0.1, 0.2]\n";
  CHECK_THROWS_WITH_AS(
      parse_gait_file(head + "[next]\nphase = \"right_ssp\"\n[[next.joint]]\nname = \"a\"\nbezier_rad = [0.1, 0.2]\n",
                      "g.toml"),
      doctest::Contains("next.phase"), InvalidArgument);
  CHECK_THROWS_WITH_AS(
      parse_gait_file(
          head + "[next]\nphase = \"left_ssp\"\n[[next.joint]]\nname = \"a\"\nbezier_rad = [0.1, 0.2, 0.3]\n",
          "g.toml"),
      doctest::Contains("next.joint"), InvalidArgument);
  CHECK_THROWS_WITH_AS(parse_gait_file(head + "[next]\nphase = \"left_ssp\"\nbogus = 1\n", "g.toml"),
                       doctest::Contains("g.toml:8: next.bogus"), InvalidArgument);
}

TEST_CASE("A malformed Bézier gait file is refused naming file, line and key") {
  auto refused = [](const std::string& text, const char* where) {
    CAPTURE(text);
    CHECK_THROWS_WITH_AS(parse_gait_file(text, "g.toml"), doctest::Contains(where), InvalidArgument);
  };
  const std::string head = "phase = \"right_ssp\"\nduration_s = 0.8\n";
  refused("phase = \"right_ssp\"\n[[joint]]\nname = \"a\"\nbezier_rad = [0.1, 0.2, 0.3]\n", "g.toml:4: duration_s");
  refused(head + "[[joint]]\nname = \"a\"\nbezier_rad = [0.1]\n", "g.toml:5: joint[0].bezier_rad");
  refused(
      head +
          "[[joint]]\nname = \"a\"\nbezier_rad = [0.1, 0.2, 0.3]\n[[joint]]\nname = \"b\"\nbezier_rad = [0.1, 0.2]\n",
      "g.toml:8: joint[1].bezier_rad");
  refused(head + "[[joint]]\nname = \"a\"\nbezier_rad = [0.1, 0.2, 0.3]\nq0_rad = 0.1\n", "g.toml:6: joint[0].q0_rad");
  refused(head + "[[joint]]\nname = \"a\"\nbezier_rad = [0.1, \"x\", 0.3]\n", "joint[0].bezier_rad[1]");
  refused(head + "[[joint]]\nname = \"a\"\nbezier_rad = [0.1, 20.0, 0.3]\n", "joint[0].bezier_rad[1]");
  refused("phase = \"right_ssp\"\nduration_s = 0.8\n[[joint]]\nname = \"a\"\nq0_rad = 0.1\nqf_rad = 0.2\n",
          "g.toml:2: duration_s");
  refused("phase = \"right_ssp\"\nduration_s = -1\n[[joint]]\nname = \"a\"\nbezier_rad = [0.1, 0.2]\n",
          "g.toml:2: duration_s");
  refused(head + "[[joint]]\nname = \"a\"\nbezier_rad = [0.1, 0.2]\n[design]\ncost = \"high\"\n",
          "g.toml:7: design.cost");
  refused(head + "[[joint]]\nname = \"a\"\nbezier_rad = [0.1, 0.2]\n[design]\nbogus = 1\n", "g.toml:7: design.bogus");
}
