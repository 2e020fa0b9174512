#include "runtime/plot/stick_figure.h"
#include "runtime/preset/thesis.h"

#include <cmath>
#include <limits>

#include <doctest/doctest.h>

#include "runtime/common/error.h"
#include "runtime/gait/gait.h"
#include "tests/gait/svg_render_check.h"

namespace bipedlqr::plot {
namespace {

// Illustrative forward kinematics for the pictures only (the model's own kinematics live in the
// generator): Table 2 link lengths, the right foot at the origin, absolute link angles from the
// vertical accumulated along the chain ankle → knee → hip → (torso, left hip → left knee), joint
// order θ1…θ5 = right_knee, right_hip, left_hip, right_ankle, left_knee.
StickFrame pose(const Eigen::VectorXd& q) {
  const double shank = 0.4403, thigh = 0.4222, torso = 0.8462;
  auto up = [](double a) { return Eigen::Vector2d(-std::sin(a), std::cos(a)); };
  const double a_rshank = q[3];
  const double a_rthigh = a_rshank + q[0];
  const double a_torso = a_rthigh + q[1];
  const double a_lthigh = a_torso + q[2];
  const double a_lshank = a_lthigh + q[4];
  const Eigen::Vector2d foot(0.0, 0.0);
  const Eigen::Vector2d knee = foot + shank * up(a_rshank);
  const Eigen::Vector2d hip = knee + thigh * up(a_rthigh);
  const Eigen::Vector2d head = hip + torso * up(a_torso);
  const Eigen::Vector2d lknee = hip - thigh * up(a_lthigh);
  const Eigen::Vector2d lfoot = lknee - shank * up(a_lshank);
  return {{foot, knee, 1}, {knee, hip, 1}, {hip, head, 0}, {hip, lknee, 2}, {lknee, lfoot, 2}};
}

TEST_CASE("The SSP as overlaid frames renders with increasing opacity") {
  const gait::Gait gait(thesis::right_ssp_conditions(), 0.9);
  std::vector<StickFrame> frames;
  for (int k = 0; k <= 9; ++k) frames.push_back(pose(gait.position(0.1 * k)));
  StickFigureOptions o;
  o.title = "Right SSP, t = 0 ... 0.9 s every 0.1 s";
  const std::string svg = render_stick_sequence(frames, o);
  CHECK(svg == render_stick_sequence(frames, o));
  CHECK(svg.find("<g opacity=\"0.150\">") != std::string::npos);
  CHECK(svg.find("<g opacity=\"0.528\">") != std::string::npos);  // frame 4 of 10
  CHECK(svg.find(" m</text>") != std::string::npos);              // the scale bar
  testing::check_renders(svg, "stick_sequence");
}

std::size_t count(const std::string& s, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t at = s.find(part); at != std::string::npos; at = s.find(part, at + 1)) ++n;
  return n;
}

TEST_CASE("A stick sequence with a legend of the segment styles and a time key of its frames") {
  const gait::Gait gait(thesis::right_ssp_conditions(), 0.9);
  std::vector<StickFrame> frames;
  StickFigureOptions o;
  o.title = "Right SSP every 0.1 s";
  o.subtitle = "no fault";
  o.legend = {{1, "stance leg (right)", false}, {2, "swing leg", false}, {0, "torso", false}};
  for (int k = 0; k <= 9; ++k) {
    frames.push_back(pose(gait.position(0.1 * k)));
    o.frame_labels.push_back(std::to_string(k) + " s");
  }
  const std::string svg = render_stick_sequence(frames, o);
  CHECK(svg == render_stick_sequence(frames, o));
  // Each legend entry: a sample segment in its style's color, then its text.
  CHECK(count(svg, ">stance leg (right)</text>") == 1);
  CHECK(count(svg, ">swing leg</text>") == 1);
  CHECK(count(svg, ">torso</text>") == 1);
  CHECK(svg.find("<line x1=\"") != std::string::npos);
  for (const char* color : {"#1f77b4", "#d62728", "#222222"}) {
    CAPTURE(color);
    CHECK(svg.find("stroke=\"" + std::string(color) + "\" fill=\"none\" stroke-width=\"3.00\"/>\n<text") !=
          std::string::npos);
  }
  CHECK(count(svg, ">no fault</text>") == 1);
  // The key: every frame's label once, at its opacity, and the first and last frame labelled again
  // above the figure.
  CHECK(count(svg, ">frames at</text>") == 1);
  for (int k = 1; k <= 8; ++k) CHECK(count(svg, ">" + std::to_string(k) + " s</text>") == 1);
  CHECK(count(svg, ">0 s</text>") == 2);
  CHECK(count(svg, ">9 s</text>") == 2);
  CHECK(count(svg, "<g opacity=\"0.528\">") == 2);  // frame 4 of 10 and its key sample
  testing::check_renders(svg, "stick_sequence_key");

  // Twenty frames in the same width: labels are thinned out, the last one kept.
  o.frame_labels.clear();
  frames.clear();
  for (int k = 0; k <= 19; ++k) {
    frames.push_back(pose(gait.position(0.045 * k)));
    o.frame_labels.push_back("0." + std::to_string(100 + k).substr(1) + " s");
  }
  const std::string dense = render_stick_sequence(frames, o);
  CHECK(count(dense, ">0.19 s</text>") == 2);
  CHECK(count(dense, ">0.18 s</text>") == 0);
  testing::check_renders(dense, "stick_sequence_dense_key");

  // No labels: no key; a label count that does not match the frames is refused.
  o.frame_labels.clear();
  CHECK(count(render_stick_sequence(frames, o), "frames at") == 0);
  o.frame_labels = {"0 s"};
  CHECK_THROWS_WITH_AS(render_stick_sequence(frames, o), doctest::Contains("1 frame labels for 20 frames"),
                       InvalidArgument);
}

TEST_CASE("The final pose beside the ideal one renders, titled") {
  const gait::Gait gait(thesis::right_ssp_conditions(), 0.9);
  const StickFrame ideal = pose(gait.position(0.9));
  Eigen::VectorXd off = gait.position(0.9);
  off[0] += 0.25;  // a bent knee, as a visibly wrong final pose
  off[2] -= 0.2;
  const StickFrame actual = pose(off);
  StickFigureOptions o;
  o.title = "Final pose, gamma = 1e-5 (illustrative)";
  const std::string svg = render_pose_comparison(ideal, actual, "Ideal (regulator)", "Simulated", o);
  CHECK(svg.find(">Ideal (regulator)</text>") != std::string::npos);
  CHECK(svg.find(">Simulated</text>") != std::string::npos);
  CHECK(svg.find("stroke-dasharray") != std::string::npos);  // the ghost of the ideal pose
  testing::check_renders(svg, "pose_comparison");
}

TEST_CASE("The final pose's legend explains the dashed ghost of the ideal pose") {
  const gait::Gait gait(thesis::right_ssp_conditions(), 0.9);
  const StickFrame ideal = pose(gait.position(0.9));
  Eigen::VectorXd off = gait.position(0.9);
  off[0] += 0.25;
  const StickFrame actual = pose(off);
  StickFigureOptions o;
  o.legend = {{1, "stance leg", false}, {0, "the reference pose r(t_f)", true}};
  const std::string svg = render_pose_comparison(ideal, actual, "Reference pose r(t_f)", "Simulated pose x(t_f)", o);
  CHECK(count(svg, ">the reference pose r(t_f)</text>") == 1);
  // The entry's sample is drawn like the ghost: light grey, dashed, right before its text.
  CHECK(svg.find("stroke=\"#9a9a9a\" fill=\"none\" stroke-width=\"2.10\" stroke-dasharray=\"6 4\"/>\n<text") !=
        std::string::npos);
  CHECK(count(svg, ">Reference pose r(t_f)</text>") == 1);
  CHECK(count(svg, ">Simulated pose x(t_f)</text>") == 1);
  testing::check_renders(svg, "pose_comparison_legend");
  CHECK(count(render_pose_comparison(ideal, actual), "6 4\"/>\n<text") == 0);  // no legend: no sample
}

TEST_CASE("A non-finite segment is skipped and a single frame is drawn at full opacity") {
  StickFrame frame = {{Eigen::Vector2d(0, 0), Eigen::Vector2d(0, 1), 0},
                      {Eigen::Vector2d(0, 1), Eigen::Vector2d(std::numeric_limits<double>::quiet_NaN(), 0.5), 7}};
  const std::string svg = render_stick_sequence({frame});
  CHECK(svg.find("nan") == std::string::npos);
  CHECK(svg.find("<g opacity") == std::string::npos);
  testing::check_renders(svg, "stick_single");
  frame.push_back({Eigen::Vector2d(0, 1), Eigen::Vector2d(1e300, -1e300), 1});
  testing::check_renders(render_stick_sequence({frame}), "stick_diverged");
  // Nothing finite at all still gives a drawing with a ground line.
  const StickFrame empty;
  testing::check_renders(render_pose_comparison(empty, frame), "pose_degenerate");
}

TEST_CASE("Stick figures reject empty input and out-of-range options") {
  CHECK_THROWS_AS(render_stick_sequence({}), InvalidArgument);
  StickFigureOptions o;
  o.min_opacity = 0.8;
  o.max_opacity = 0.5;
  CHECK_THROWS_WITH_AS(render_stick_sequence({StickFrame{}}, o), doctest::Contains("render_stick_sequence: options"),
                       InvalidArgument);
  o = StickFigureOptions{};
  o.width = 10;
  CHECK_THROWS_AS(render_pose_comparison({}, {}, "a", "b", o), InvalidArgument);
  o = StickFigureOptions{};
  o.line_width = 0;
  CHECK_THROWS_AS(render_stick_sequence({StickFrame{}}, o), InvalidArgument);
}

}  // namespace
}  // namespace bipedlqr::plot
