#include "runtime/plot/walk_figure.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <string>

#include <doctest/doctest.h>

#include "runtime/common/error.h"
#include "runtime/plot/svg.h"
#include "tests/gait/svg_parse.h"
#include "tests/gait/svg_render_check.h"
#include "tests/gait/walk_figure_input.h"

namespace bipedlqr::plot {
namespace {

using testing::animated_lines;
using testing::count_of;
using testing::split_list;

double number(const std::string& s) { return std::stod(s); }

TEST_CASE("A walk animation: key times 0 … 1, one value per key time, the frames interpolated at the key instants") {
  testing::SyntheticWalk w;
  w.dt = 0.004;  // 501 frames: resampled to 400 key frames
  w.jitter = 0.3;
  const WalkFigureInput in = testing::synthetic_walk(w);
  REQUIRE(in.frames.size() == 501);
  const std::string svg = walk_animation_svg(in);
  CHECK(svg == walk_animation_svg(in));
  CHECK(testing::tag_balance_error(svg).empty());
  CHECK(svg.find("<script") == std::string::npos);
  const double t0 = in.frames.front().time, span = in.frames.back().time - t0;

  const auto lines = animated_lines(svg);
  // The links, in link order, then nothing else with x1…y2 animated (the progress bar animates x2).
  std::vector<testing::AnimatedLine> links;
  for (const auto& line : lines) {
    if (line.animations.count("x1") != 0) links.push_back(line);
  }
  REQUIRE(links.size() == in.link_names.size());
  double largest_error = 0.0;
  for (std::size_t l = 0; l < links.size(); ++l) {
    CAPTURE(in.link_names[l]);
    const char* const attributes[] = {"x1", "y1", "x2", "y2"};
    for (int c = 0; c < 4; ++c) {
      CAPTURE(attributes[c]);
      REQUIRE(links[l].animations.count(attributes[c]) == 1);
      auto a = links[l].animations.at(attributes[c]);
      CHECK(a["dur"] == "2.000s");
      CHECK(a["calcMode"] == "linear");
      CHECK(a["repeatCount"] == "indefinite");
      const auto times = split_list(a["keyTimes"]);
      const auto values = split_list(a["values"]);
      CHECK(times.size() == 400);
      REQUIRE(values.size() == times.size());
      CHECK(times.front() == "0");
      CHECK(times.back() == "1");
      for (std::size_t j = 0; j < times.size(); ++j) {
        const double fraction = number(times[j]);
        if (j > 0) CHECK(fraction > number(times[j - 1]));
        CHECK(std::abs(fraction - static_cast<double>(j) / 399.0) <= 5e-6);
        const double expected = testing::reference_pose(in, t0 + span * fraction)[l][c];
        largest_error = std::max(largest_error, std::abs(number(values[j]) - expected));
      }
      // The static attribute is the first pose (what a renderer without SMIL draws).
      CHECK(std::abs(number(links[l].attributes.at(attributes[c])) - in.frames.front().links[l][c]) < 1e-4);
    }
  }
  // 4 decimals (5e-5 m) and 5-decimal key times (1e-5 × 2 s at < 2 m/s).
  CHECK(largest_error < 1e-4);
  // The lines are in m inside one transform with equal scale on x and y (y up).
  const std::size_t matrix = svg.find("<g transform=\"matrix(");
  REQUIRE(matrix != std::string::npos);
  std::istringstream matrix_numbers(testing::attributes_at(svg, matrix)["transform"].substr(7));
  double a = 0, b = 1, c = 1, d = 0;
  matrix_numbers >> a >> b >> c >> d;
  CHECK(a > 0.0);
  CHECK(d == -a);
  CHECK(b == 0.0);
  CHECK(c == 0.0);
  testing::check_renders(svg, "walk_animation");
}

TEST_CASE("A walk animation lasts the walk times slow_down and has at most max_key_frames key frames") {
  testing::SyntheticWalk w;
  w.dt = 0.05;  // 41 frames: one key frame per frame
  const WalkFigureInput in = testing::synthetic_walk(w);
  WalkAnimationOptions o;
  auto first_x1 = [](const std::string& svg) {
    for (const auto& line : animated_lines(svg)) {
      if (line.animations.count("x1") != 0) return line.animations.at("x1");
    }
    return std::map<std::string, std::string>{};
  };
  CHECK(split_list(first_x1(walk_animation_svg(in, o))["keyTimes"]).size() == 41);
  o.slow_down = 4.0;
  const std::string slow = walk_animation_svg(in, o);
  CHECK(first_x1(slow)["dur"] == "8.000s");
  CHECK(slow.find("4× slower than real time") != std::string::npos);
  o.max_key_frames = 10;
  auto x1 = first_x1(walk_animation_svg(in, o));
  CHECK(split_list(x1["keyTimes"]).size() == 10);
  CHECK(split_list(x1["values"]).size() == 10);
  // The 10 key instants are 2/9 s apart: key 1 is the input interpolated at 0.2222 s.
  const double expected = testing::reference_pose(in, 2.0 / 9.0)[0][0];
  CHECK(std::abs(number(split_list(x1["values"])[1]) - expected) < 1e-4);
}

// The value of a discrete animation at a fraction of its duration: the last key time's at or before it.
std::string discrete_value(std::map<std::string, std::string> a, double fraction) {
  const auto times = split_list(a["keyTimes"]);
  const auto values = split_list(a["values"]);
  std::string value = values.front();
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (number(times[i]) <= fraction) value = values[i];
  }
  return value;
}

TEST_CASE("A walk animation's time label: one visible at a time, the one of the interval the instant is in") {
  const WalkFigureInput in = testing::synthetic_walk();
  const std::string svg = walk_animation_svg(in);
  std::vector<std::pair<std::string, std::map<std::string, std::string>>> labels;
  for (std::size_t at = svg.find("<text "); at != std::string::npos; at = svg.find("<text ", at + 1)) {
    const std::size_t animate = svg.find("<animate ", at);
    const std::size_t close = svg.find("</text>", at);
    if (animate > close) continue;
    const std::size_t begin = svg.find('>', at) + 1;
    CHECK(testing::attributes_at(svg, at)["visibility"] == "hidden");
    labels.emplace_back(svg.substr(begin, animate - begin), testing::attributes_at(svg, animate));
  }
  // 2 s at the nice step of at most 50 labels: 0.05 s.
  REQUIRE(labels.size() == 40);
  CHECK(labels.front().first == "t = 0.00 s · step 1");
  CHECK(labels.back().first == "t = 1.95 s · step 4");
  for (const double t : {0.0, 0.37, 0.5, 1.26, 1.99}) {
    CAPTURE(t);
    int visible = 0;
    for (const auto& [text, a] : labels) {
      CHECK(a.at("keyTimes").substr(0, 2) == "0;");
      CHECK(a.at("keyTimes").substr(a.at("keyTimes").size() - 2) == ";1");
      if (discrete_value(a, t / 2.0) != "visible") continue;
      ++visible;
      const double shown = number(text.substr(4));
      CHECK(shown <= t + 1e-9);
      CHECK(t < shown + 0.05);
      const int step = static_cast<int>(std::floor(t / 0.5)) + 1;
      CHECK(text.find("· step " + std::to_string(step)) != std::string::npos);
    }
    CHECK(visible == 1);
  }
}

TEST_CASE("A walk strip: poses at even instants or intervals, a footprint per step, equal scale on both axes") {
  const WalkFigureInput in = testing::synthetic_walk();
  WalkStripOptions o;
  o.poses = 9;
  const std::string svg = walk_strip_svg(in, o);
  CHECK(svg == walk_strip_svg(in, o));
  CHECK(testing::tag_balance_error(svg).empty());
  CHECK(count_of(svg, "<animate") == 0);
  // One segment per link per pose, in m with 4 decimals.
  CHECK(count_of(svg, "<polyline ") == 9 * in.link_names.size());
  o.poses = 1;
  o.pose_interval = 0.25;
  CHECK(walk_strip_svg(in, o) == svg);  // 0, 0.25, …, 2 s: the same 9 instants
  o.pose_interval = 0.3;                // 0 … 1.8 s
  CHECK(count_of(walk_strip_svg(in, o), "<polyline ") == 7 * in.link_names.size());
  // The first and the last pose: the first and the last frame.
  auto segment = [](const std::array<double, 4>& link) {
    return "points=\"" + format_fixed(link[0], 4) + "," + format_fixed(link[1], 4) + " " + format_fixed(link[2], 4) +
           "," + format_fixed(link[3], 4) + "\"";
  };
  CHECK(svg.find(segment(in.frames.front().links[2])) != std::string::npos);
  CHECK(svg.find(segment(in.frames.back().links[4])) != std::string::npos);
  CHECK(svg.find(segment(testing::reference_pose(in, 0.75)[1])) != std::string::npos);
  // A footprint per step start, the stance leg's colour: right, left, right, left.
  for (const char* label : {">0.00 s</text>", ">0.50 s</text>", ">1.00 s</text>", ">1.50 s</text>"}) {
    CHECK(count_of(svg, label) == 1);
  }
  std::vector<std::string> prints;
  for (std::size_t at = svg.find("<rect "); at != std::string::npos; at = svg.find("<rect ", at + 1)) {
    auto attrs = testing::attributes_at(svg, at);
    if (attrs["opacity"] == "0.850") prints.push_back(attrs["fill"]);
  }
  CHECK(prints == std::vector<std::string>{"#1f77b4", "#d62728", "#1f77b4", "#d62728"});
  // The stance feet derived at the step starts are the steps' origins (each previous touchdown).
  WalkFigureInput given = in;
  for (double t : in.step_starts) {
    const auto pose = testing::reference_pose(in, t);
    const int step = static_cast<int>(std::lround(t / 0.5));
    const auto& shank = pose[step % 2 == 0 ? 2 : 4];
    given.step_feet.push_back({shank[2], shank[3]});
  }
  CHECK(given.step_feet[1][0] > 0.2);  // the walk moves forward
  CHECK(walk_strip_svg(given, WalkStripOptions{}) == walk_strip_svg(in, WalkStripOptions{}));
  given.step_feet[2][0] += 0.1;
  CHECK(walk_strip_svg(given, WalkStripOptions{}) != walk_strip_svg(in, WalkStripOptions{}));
  // Equal scale: the world transform's a = −d.
  const std::size_t matrix = svg.find("<g transform=\"matrix(");
  REQUIRE(matrix != std::string::npos);
  std::istringstream numbers(testing::attributes_at(svg, matrix)["transform"].substr(7));
  double a = 0, b = 1, c = 1, d = 0;
  numbers >> a >> b >> c >> d;
  CHECK(a > 0.0);
  CHECK(d == -a);
  CHECK(svg.find(">x (m)</text>") != std::string::npos);
  CHECK(svg.find(">y (m)</text>") != std::string::npos);
  for (const char* legend : {">right leg</text>", ">left leg</text>", ">trunk</text>"})
    CHECK(count_of(svg, legend) == 1);
  testing::check_renders(svg, "walk_strip");
}

TEST_CASE("Link sides from the names or given, and a lone frame is a strip but not an animation") {
  WalkFigureInput in = testing::synthetic_walk();
  in.link_sides = {"", "left", "left", "right", "right"};  // swapped: the footprints swap colours
  std::string svg = walk_strip_svg(in);
  CHECK(svg.find("fill=\"#d62728\" opacity=\"0.850\"") < svg.find("fill=\"#1f77b4\" opacity=\"0.850\""));
  in.link_sides.clear();
  in.trunk = -1;
  svg = walk_strip_svg(in);
  CHECK(count_of(svg, ">other links</text>") == 1);
  CHECK(count_of(svg, ">trunk</text>") == 0);
  in.frames.resize(1);
  in.step_starts = {0.0};
  CHECK(count_of(walk_strip_svg(in), "<polyline ") == in.link_names.size());
  CHECK_THROWS_WITH_AS(walk_animation_svg(in), doctest::Contains("at least 2"), InvalidArgument);
}

TEST_CASE("Walk figures refuse bad input, naming what and where") {
  const WalkFigureInput good = testing::synthetic_walk();
  auto refused = [](const WalkFigureInput& in, const std::string& what) {
    CAPTURE(what);
    CHECK_THROWS_WITH_AS(walk_strip_svg(in), doctest::Contains(what.c_str()), InvalidArgument);
    CHECK_THROWS_WITH_AS(walk_animation_svg(in), doctest::Contains(what.c_str()), InvalidArgument);
  };
  WalkFigureInput in = good;
  in.frames.clear();
  refused(in, "frames is empty");
  in = good;
  in.frames[3].time = in.frames[2].time;
  refused(in, "frame 3: time 0.02 s is not after frame 2's 0.02 s");
  in = good;
  in.frames[5].time = std::numeric_limits<double>::quiet_NaN();
  refused(in, "frame 5: time is not finite");
  in = good;
  in.frames[2].links.pop_back();
  refused(in, "frame 2 has 4 links, link_names 5");
  in = good;
  in.frames[1].links[2][3] = std::numeric_limits<double>::infinity();
  refused(in, "frame 1, link 2 (right_shank): y_bottom is not finite");
  in = good;
  in.link_names.clear();
  refused(in, "link_names is empty");
  in = good;
  in.trunk = 5;
  refused(in, "trunk = 5 is neither -1 nor a link (0..4)");
  in = good;
  in.link_sides = {"", "right", "right", "left"};
  refused(in, "4 link_sides for 5 links");
  in.link_sides = {"", "right", "right", "left", "middle"};
  refused(in, "link_sides[4] (left_shank) = \"middle\"");
  in = good;
  in.step_starts.push_back(2.5);
  refused(in, "step_starts[4] is not a time within the frames' (0 … 2 s)");
  in = good;
  in.step_starts[2] = in.step_starts[1];
  refused(in, "step_starts[2] is not after the previous step's start");
  in = good;
  in.step_feet = {{0.0, 0.0}};
  refused(in, "1 step_feet for 4 step_starts");

  WalkStripOptions strip;
  strip.poses = 0;
  CHECK_THROWS_WITH_AS(walk_strip_svg(good, strip), doctest::Contains("options out of range"), InvalidArgument);
  strip = {};
  strip.pose_interval = 1e-4;
  CHECK_THROWS_WITH_AS(walk_strip_svg(good, strip), doctest::Contains("poses, more than 1000"), InvalidArgument);
  using Spoil = void (*)(WalkAnimationOptions&);
  for (const Spoil bad : std::vector<Spoil>{
           [](WalkAnimationOptions& o) { o.slow_down = 0.0; }, [](WalkAnimationOptions& o) { o.max_key_frames = 1; },
           [](WalkAnimationOptions& o) { o.max_key_frames = 2001; },
           [](WalkAnimationOptions& o) { o.time_label_interval = -1.0; },
           [](WalkAnimationOptions& o) { o.width = std::numeric_limits<double>::quiet_NaN(); }}) {
    WalkAnimationOptions o;
    bad(o);
    CHECK_THROWS_WITH_AS(walk_animation_svg(good, o), doctest::Contains("options out of range"), InvalidArgument);
  }
}

TEST_CASE("SvgWriter animations: checked, written as <animate> children") {
  SvgWriter svg(100, 100);
  Animation a;
  a.attribute = "x1";
  a.values = "0;5;10";
  a.key_times = "0;0.5;1";
  a.duration = 2.0;
  svg.line(0, 0, 10, 10, stroke_style("#000000"), {a});
  const std::string doc = svg.finish();
  CHECK(doc.find("<line x1=\"0.00\" y1=\"0.00\" x2=\"10.00\" y2=\"10.00\" stroke=\"#000000\" fill=\"none\" "
                 "stroke-width=\"1.00\" stroke-linecap=\"round\">\n<animate attributeName=\"x1\" values=\"0;5;10\" "
                 "keyTimes=\"0;0.5;1\" dur=\"2.000s\" repeatCount=\"indefinite\" calcMode=\"linear\"/>\n</line>") !=
        std::string::npos);
  CHECK(testing::tag_balance_error(doc).empty());
  Animation bad = a;
  bad.values = "0;5";
  CHECK_THROWS_WITH_AS(svg.line(0, 0, 1, 1, {}, {bad}), doctest::Contains("2 values for 3 key times"), InvalidArgument);
  bad = a;
  bad.key_times = "0.1;0.5;1";
  CHECK_THROWS_WITH_AS(svg.line(0, 0, 1, 1, {}, {bad}), doctest::Contains("start at 0 and end at 1"), InvalidArgument);
  bad = a;
  bad.duration = 0.0;
  CHECK_THROWS_AS(svg.text(0, 0, "t", {}, {bad}), InvalidArgument);
  CHECK_THROWS_AS(svg.set_decimals(10), InvalidArgument);
  CHECK_THROWS_AS(svg.begin_transform(1, 0, 0, std::nan(""), 0, 0), InvalidArgument);
}

}  // namespace
}  // namespace bipedlqr::plot
