#include "runtime/plot/svg.h"

#include <limits>

#include <doctest/doctest.h>

#include "runtime/common/error.h"
#include "tests/gait/svg_render_check.h"

namespace bipedlqr::plot {
namespace {

TEST_CASE("escape_xml escapes the five XML specials and drops forbidden control characters") {
  CHECK(escape_xml("a<b & c>d \"e\" 'f'") == "a&lt;b &amp; c&gt;d &quot;e&quot; &apos;f&apos;");
  CHECK(escape_xml(std::string("x\x01y\tz")) == "xy\tz");
  CHECK(escape_xml("θ̇ (deg/s)") == "θ̇ (deg/s)");
}

TEST_CASE("format_fixed is fixed-point, deterministic and never prints -0") {
  CHECK(format_fixed(1.0) == "1.00");
  CHECK(format_fixed(-2.345, 1) == "-2.3");
  CHECK(format_fixed(0.125, 3) == "0.125");
  CHECK(format_fixed(-0.0) == "0.00");
  CHECK(format_fixed(-0.001) == "0.00");
  CHECK(format_fixed(1234567.891, 0) == "1234568");
  CHECK(format_fixed(1e300, 0).size() == 301);
  CHECK_THROWS_AS(format_fixed(std::numeric_limits<double>::quiet_NaN()), InvalidArgument);
  CHECK_THROWS_AS(format_fixed(1.0, 10), InvalidArgument);
}

TEST_CASE("SvgWriter writes a document that renders and groups must balance") {
  SvgWriter svg(200, 100);
  const std::string clip = svg.clip_rect(10, 10, 180, 80);
  CHECK(clip == "clip1");
  svg.begin_group(0.5, clip);
  svg.rect(0, 0, 50, 50, [] {
    Style s = stroke_style("#000000");
    s.fill = "#ff0000";
    return s;
  }());
  svg.line(0, 0, 200, 100, stroke_style("#0000ff", 2.0));
  svg.polyline({Eigen::Vector2d(0, 0), Eigen::Vector2d(50, 20), Eigen::Vector2d(100, 90)}, stroke_style("#00aa00"));
  svg.circle(100, 50, 5, fill_style("#333333"));
  svg.end_group();
  TextStyle rotated;
  rotated.rotate = -90;
  svg.text(20, 50, "<tricky> & \"quoted\" 'text'", rotated);
  const std::string doc = svg.finish();
  CHECK(doc.find("&lt;tricky&gt; &amp; &quot;quoted&quot;") != std::string::npos);
  CHECK(doc == svg.finish());
  testing::check_renders(doc, "svg_writer");

  SvgWriter open(10, 10);
  open.begin_group();
  CHECK_THROWS_AS(open.finish(), InvalidArgument);
  CHECK_THROWS_AS(SvgWriter(10, 10).end_group(), InvalidArgument);
  CHECK_THROWS_AS(SvgWriter(0, 10), InvalidArgument);
  CHECK_THROWS_AS(SvgWriter(10, 10).begin_group(1.5), InvalidArgument);
}

TEST_CASE("The rsvg-convert check itself fails on a malformed document") {
  // Guards the guard: without it, a broken checker would pass every plot test.
  const testing::RenderResult r = testing::render_with_rsvg(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\" height=\"10\"><text>a < "
      "b</text></svg>",
      "malformed");
  CHECK(r.exit_status != 0);
}

}  // namespace
}  // namespace bipedlqr::plot
