#include "runtime/plot/svg.h"

#include <limits>

#include <doctest/doctest.h>

#include "runtime/common/error.h"
#include "tests/gait/svg_render_check.h"

namespace bipedlqr::plot {
namespace {

TEST_CASE("EscapeXml escapes the five XML specials and drops forbidden control characters") {
  CHECK(EscapeXml("a<b & c>d \"e\" 'f'") == "a&lt;b &amp; c&gt;d &quot;e&quot; &apos;f&apos;");
  CHECK(EscapeXml(std::string("x\x01y\tz")) == "xy\tz");
  CHECK(EscapeXml("θ̇ (deg/s)") == "θ̇ (deg/s)");
}

TEST_CASE("FormatNumber is fixed-point, deterministic and never prints -0") {
  CHECK(FormatNumber(1.0) == "1.00");
  CHECK(FormatNumber(-2.345, 1) == "-2.3");
  CHECK(FormatNumber(0.125, 3) == "0.125");
  CHECK(FormatNumber(-0.0) == "0.00");
  CHECK(FormatNumber(-0.001) == "0.00");
  CHECK(FormatNumber(1234567.891, 0) == "1234568");
  CHECK(FormatNumber(1e300, 0).size() == 301);
  CHECK_THROWS_AS(FormatNumber(std::numeric_limits<double>::quiet_NaN()), InvalidArgument);
  CHECK_THROWS_AS(FormatNumber(1.0, 10), InvalidArgument);
}

TEST_CASE("SvgWriter writes a document that renders and groups must balance") {
  SvgWriter svg(200, 100);
  const std::string clip = svg.ClipRect(10, 10, 180, 80);
  CHECK(clip == "clip1");
  svg.BeginGroup(0.5, clip);
  svg.Rect(0, 0, 50, 50, [] {
    Style s = Stroke("#000000");
    s.fill = "#ff0000";
    return s;
  }());
  svg.Line(0, 0, 200, 100, Stroke("#0000ff", 2.0));
  svg.Polyline({Eigen::Vector2d(0, 0), Eigen::Vector2d(50, 20), Eigen::Vector2d(100, 90)},
               Stroke("#00aa00"));
  svg.Circle(100, 50, 5, Fill("#333333"));
  svg.EndGroup();
  TextStyle rotated;
  rotated.rotate = -90;
  svg.Text(20, 50, "<tricky> & \"quoted\" 'text'", rotated);
  const std::string doc = svg.Finish();
  CHECK(doc.find("&lt;tricky&gt; &amp; &quot;quoted&quot;") != std::string::npos);
  CHECK(doc == svg.Finish());
  testing::CheckRenders(doc, "svg_writer");

  SvgWriter open(10, 10);
  open.BeginGroup();
  CHECK_THROWS_AS(open.Finish(), InvalidArgument);
  CHECK_THROWS_AS(SvgWriter(10, 10).EndGroup(), InvalidArgument);
  CHECK_THROWS_AS(SvgWriter(0, 10), InvalidArgument);
  CHECK_THROWS_AS(SvgWriter(10, 10).BeginGroup(1.5), InvalidArgument);
}

TEST_CASE("The rsvg-convert check itself fails on a malformed document") {
  // Guards the guard: without it, a broken checker would pass every plot test.
  const testing::RenderResult r = testing::RenderWithRsvg(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\" height=\"10\"><text>a < "
      "b</text></svg>",
      "malformed");
  CHECK(r.exit_status != 0);
}

}  // namespace
}  // namespace bipedlqr::plot
