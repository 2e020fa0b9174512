#include "runtime/gait/gait.h"
#include "runtime/preset/thesis.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "runtime/common/error.h"

namespace bipedlqr::gait {
namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

const std::vector<std::string> kRightOrder = {"right_knee", "right_hip", "left_hip", "right_ankle", "left_knee"};
const std::vector<std::string> kLeftOrder = {"left_knee", "left_hip", "right_hip", "left_ankle", "right_knee"};

TEST_CASE("right_ssp_conditions is Table 4 in the order theta1..theta5") {
  const GaitConditions c = thesis::right_ssp_conditions();
  CHECK(c.joint_names == kRightOrder);
  const double q0[] = {0.6632, -0.6632, 0, 0, -0.6632};
  const double qf[] = {0.6632, 0, 0.6632, -0.6632, -0.6632};
  const double qd[] = {0.03, 0.03, 0.03, -0.03, -0.03};
  for (int j = 0; j < 5; ++j) {
    CAPTURE(j);
    CHECK(c.q0[j] == q0[j]);
    CHECK(c.qf[j] == qf[j]);
    CHECK(c.qd0[j] == qd[j]);
    CHECK(c.qdf[j] == qd[j]);
  }
  // Table 5 (degrees) is Table 4 converted: 0.6632 rad = 38.0 deg, 0.03 rad/s = 1.7 deg/s.
  CHECK(c.q0[0] * kDegPerRad == doctest::Approx(38.0).epsilon(1e-3));
  CHECK(c.qd0[0] * kDegPerRad == doctest::Approx(1.7).epsilon(2e-2));
}

TEST_CASE("Gait meets the boundary conditions for the thesis' durations 0.9 s and 1.8 s") {
  for (double tf : {0.9, 1.8}) {
    CAPTURE(tf);
    const Gait gait(thesis::right_ssp_conditions(), tf);
    const GaitConditions& c = gait.conditions();
    CHECK(gait.duration() == tf);
    CHECK(gait.num_joints() == 5);
    CHECK((gait.position(0.0) - c.q0).cwiseAbs().maxCoeff() < 1e-15);
    CHECK((gait.velocity(0.0) - c.qd0).cwiseAbs().maxCoeff() < 1e-15);
    CHECK((gait.position(tf) - c.qf).cwiseAbs().maxCoeff() < 1e-13);
    CHECK((gait.velocity(tf) - c.qdf).cwiseAbs().maxCoeff() < 1e-12);
    Eigen::VectorXd q(5), qd(5), qdd(5);
    gait.evaluate(0.37, q, qd, qdd);
    CHECK((q - gait.position(0.37)).norm() == 0.0);
    CHECK((qd - gait.velocity(0.37)).norm() == 0.0);
    CHECK((qdd - gait.acceleration(0.37)).norm() == 0.0);
  }
}

TEST_CASE("The left SSP is the mirror: same numbers, right and left swapped in the names") {
  const GaitConditions right = thesis::right_ssp_conditions();
  const GaitConditions left = thesis::left_ssp_conditions();
  CHECK(left.joint_names == kLeftOrder);
  CHECK(left.q0 == right.q0);
  CHECK(left.qf == right.qf);
  CHECK(left.qd0 == right.qd0);
  CHECK(left.qdf == right.qdf);
  const Gait gr(right, 0.9);
  const Gait gl(left, 0.9);
  for (double t : {0.0, 0.25, 0.5, 0.9}) {
    for (const std::string& name : kRightOrder) {
      CHECK(gl.position(t)[gl.joint_index(mirror_joint_name(name))] == gr.position(t)[gr.joint_index(name)]);
    }
  }
  // Mirroring twice is the identity.
  CHECK(mirror(left).joint_names == right.joint_names);
  CHECK(mirror_joint_name("right_knee") == "left_knee");
  CHECK(mirror_joint_name("left_ankle") == "right_ankle");
  CHECK(mirror_joint_name("hip_left_right") == "hip_right_left");
  CHECK(mirror_joint_name("torso") == "torso");
}

TEST_CASE("Reorder permutes the joints into a model's coordinate order") {
  const GaitConditions right = thesis::right_ssp_conditions();
  const std::vector<std::string> order = {"left_knee", "right_ankle", "right_knee", "right_hip", "left_hip"};
  const GaitConditions r = reorder(right, order);
  CHECK(r.joint_names == order);
  const Gait a(right, 0.9);
  const Gait b(r, 0.9);
  for (const std::string& name : order) {
    CHECK(b.position(0.3)[b.joint_index(name)] == a.position(0.3)[a.joint_index(name)]);
    CHECK(b.conditions().qd0[b.joint_index(name)] == right.qd0[a.joint_index(name)]);
  }
  CHECK_THROWS_AS(reorder(right, {"left_knee", "right_ankle", "right_knee", "right_hip"}), InvalidArgument);
  CHECK_THROWS_WITH_AS(reorder(right, {"left_knee", "right_ankle", "right_knee", "right_hip", "neck"}),
                       doctest::Contains("'neck'"), InvalidArgument);
  CHECK_THROWS_AS(reorder(right, {"left_knee", "left_knee", "right_knee", "right_hip", "left_hip"}), InvalidArgument);
}

TEST_CASE("A model with other joint names supplies its own conditions") {
  GaitConditions c;
  c.joint_names = {"alpha", "beta"};
  c.q0 = Eigen::Vector2d(0.0, 1.0);
  c.qf = Eigen::Vector2d(1.0, 0.0);
  c.qd0 = Eigen::Vector2d(0.0, 0.0);
  c.qdf = Eigen::Vector2d(0.0, 0.0);
  const Gait gait(c, 2.0);
  CHECK(gait.position(1.0)[0] == doctest::Approx(0.5));
  CHECK(gait.position(1.0)[1] == doctest::Approx(0.5));
  CHECK(gait.joint_index("beta") == 1);
  CHECK_THROWS_AS(gait.joint_index("gamma"), InvalidArgument);
}

TEST_CASE("Gait rejects bad conditions and durations with InvalidArgument naming the cause") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH_AS(Gait(thesis::right_ssp_conditions(), 0.0), doctest::Contains("Gait: duration"), InvalidArgument);
  CHECK_THROWS_AS(Gait(thesis::right_ssp_conditions(), -0.9), InvalidArgument);
  CHECK_THROWS_AS(Gait(thesis::right_ssp_conditions(), nan), InvalidArgument);

  GaitConditions c = thesis::right_ssp_conditions();
  c.qf.resize(4);
  CHECK_THROWS_WITH_AS(Gait(c, 0.9), doctest::Contains("conditions.qf has 4 entries, expected 5"), InvalidArgument);
  c = thesis::right_ssp_conditions();
  c.qd0[2] = nan;
  CHECK_THROWS_WITH_AS(Gait(c, 0.9), doctest::Contains("conditions.qd0[2] is not finite"), InvalidArgument);
  c = thesis::right_ssp_conditions();
  c.qdf[4] = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(Gait(c, 0.9), InvalidArgument);
  c = thesis::right_ssp_conditions();
  c.joint_names[4] = "right_knee";
  CHECK_THROWS_WITH_AS(Gait(c, 0.9), doctest::Contains("repeats 'right_knee'"), InvalidArgument);
  c = thesis::right_ssp_conditions();
  c.joint_names[0].clear();
  CHECK_THROWS_AS(Gait(c, 0.9), InvalidArgument);
  CHECK_THROWS_AS(Gait(GaitConditions{}, 0.9), InvalidArgument);

  const Gait gait(thesis::right_ssp_conditions(), 0.9);
  Eigen::VectorXd q(5), qd(4), qdd(5);
  CHECK_THROWS_AS(gait.evaluate(0.1, q, qd, qdd), InvalidArgument);
  qd.resize(5);
  CHECK_THROWS_AS(gait.evaluate(nan, q, qd, qdd), InvalidArgument);
  CHECK_THROWS_AS(gait.position(nan), InvalidArgument);
}

}  // namespace
}  // namespace bipedlqr::gait
