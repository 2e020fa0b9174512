// Gait files (runtime/gait/gait_file.h): the thesis' Table 4 written as a file gives the preset's
// conditions for both phases; every malformed file is refused naming file, line and key.
#include "runtime/gait/gait_file.h"

#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "runtime/common/error.h"
#include "runtime/preset/thesis.h"

using namespace bipedlqr;
using namespace bipedlqr::gait;

namespace {

const std::vector<std::string> kRight = {"right_knee", "right_hip", "left_hip", "right_ankle", "left_knee"};

void check_same(const GaitConditions& a, const GaitConditions& b) {
  CHECK(a.joint_names == b.joint_names);
  CHECK(a.q0 == b.q0);
  CHECK(a.qf == b.qf);
  CHECK(a.qd0 == b.qd0);
  CHECK(a.qdf == b.qdf);
}

void expect_refused(const std::string& text, const std::string& where) {
  CAPTURE(text);
  CHECK_THROWS_WITH_AS(parse_gait_file(text, "g.toml"), doctest::Contains(where.c_str()), InvalidArgument);
}

const std::string kJoint = "[[joint]]\nname = \"a\"\nq0_rad = 0.1\nqf_rad = 0.2\n";

}  // namespace

TEST_CASE("A gait file of Table 4 gives the preset's conditions, mirrored for the left SSP") {
  const GaitFile f = read_gait_file(GAIT_DATA_DIR "/table4.toml");
  CHECK(f.phase == "right_ssp");
  check_same(gait_for_phase(f, "right_ssp", kRight), thesis::right_ssp_conditions());
  const GaitConditions left = thesis::left_ssp_conditions();
  check_same(gait_for_phase(f, "left_ssp", left.joint_names), left);
}

TEST_CASE("gait_for_phase refuses another phase and joints that are not the coordinates, naming them") {
  const GaitFile f = read_gait_file(GAIT_DATA_DIR "/table4.toml");
  CHECK_THROWS_WITH_AS(gait_for_phase(f, "front_ssp", kRight), doctest::Contains("neither front_ssp nor its mirror"),
                       InvalidArgument);
  std::vector<std::string> misspelled = kRight;
  misspelled[0] = "right_kne";
  CHECK_THROWS_WITH_AS(gait_for_phase(f, "right_ssp", misspelled),
                       doctest::Contains("missing: right_kne; not coordinates of right_ssp: right_knee"),
                       InvalidArgument);
}

TEST_CASE("The template parses, names the coordinates and holds zeros") {
  const GaitFile f = parse_gait_file(gait_file_template("m", "right_ssp", kRight), "template");
  CHECK(f.phase == "right_ssp");
  CHECK(f.conditions.joint_names == kRight);
  CHECK(f.conditions.q0.isZero());
  CHECK(f.conditions.qdf.isZero());
}

TEST_CASE("Velocities default to 0, and a malformed gait file is refused naming file, line and key") {
  const GaitFile f = parse_gait_file("phase = \"right_ssp\"\n" + kJoint, "g.toml");
  CHECK(f.conditions.qd0[0] == 0);
  CHECK(f.conditions.q0[0] == doctest::Approx(0.1));
  expect_refused(kJoint, "g.toml:1: phase: missing");
  expect_refused("phase = 3\n" + kJoint, "g.toml:1: phase: must be a non-empty string");
  expect_refused("phase = \"right_ssp\"\n", "joint: at least one [[joint]] table is required");
  expect_refused("phase = \"right_ssp\"\nspeed = 1\n" + kJoint, "g.toml:2: speed: unknown key");
  expect_refused("phase = \"r\"\n[[joint]]\nname = \"a\"\nqf_rad = 0.2\n", "g.toml:2: joint[0].q0_rad: missing");
  expect_refused("phase = \"r\"\n[[joint]]\nname = \"a\"\nq0_rad = \"x\"\nqf_rad = 0.2\n",
                 "g.toml:4: joint[0].q0_rad: must be a number");
  expect_refused("phase = \"r\"\n[[joint]]\nname = \"a\"\nq0_rad = nan\nqf_rad = 0.2\n",
                 "g.toml:4: joint[0].q0_rad: must be finite");
  expect_refused("phase = \"r\"\n[[joint]]\nname = \"a\"\nq0_rad = 38\nqf_rad = 0.2\n",
                 "g.toml:4: joint[0].q0_rad: 38 rad lies beyond ±2π");
  expect_refused("phase = \"r\"\n[[joint]]\nname = \"a\"\nq0_rad = 0\nqf_rad = 0\nq1 = 2\n",
                 "g.toml:6: joint[0].q1: unknown key");
  expect_refused("phase = \"r\"\n" + kJoint + kJoint, "g.toml:7: joint[1].name: 'a' appears twice");
  expect_refused("phase = \"r\"\n[[joint]]\nq0_rad = 0\nqf_rad = 0\n", "joint[0].name: a non-empty string");
  expect_refused("phase = [", "g.toml:1: toml:");
  expect_refused("phase = \"r\" # ok\nq\xC2\xB2 = 1\n", "g.toml:2: toml: a non-ASCII byte (0xC2)");
  expect_refused(std::string(2 << 20, '#'), "g.toml:0: file: is 2097152 bytes; a gait file may have at most");
  expect_refused("a" + std::string(20, '.') + "b = 1\n", "a key of more than 8 dotted parts");
}

TEST_CASE("read_gait_file: a file that cannot be read is an IoError naming it") {
  CHECK_THROWS_WITH_AS(read_gait_file("/nonexistent/gait.toml"), doctest::Contains("/nonexistent/gait.toml"), IoError);
}
