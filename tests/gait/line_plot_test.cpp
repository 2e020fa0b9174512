#include "runtime/plot/line_plot.h"

#include <cmath>
#include <cstdlib>
#include <limits>

#include <doctest/doctest.h>

#include "runtime/common/error.h"
#include "tests/gait/svg_render_check.h"

namespace bipedlqr::plot {
namespace {

// Made-up decaying oscillations shaped like the thesis' Fig. 23–24 error traces.
void make_errors(Eigen::VectorXd& time, Eigen::MatrixXd& ep, Eigen::MatrixXd& ev) {
  const int rows = 181;
  time = Eigen::VectorXd::LinSpaced(rows, 0.0, 0.9);
  ep.resize(rows, 5);
  ev.resize(rows, 5);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < 5; ++j) {
      const double t = time[i];
      const double w = 12.0 + 3.0 * j;
      ep(i, j) = (j + 1) * 0.4 * std::exp(-3.0 * t) * std::sin(w * t);
      ev(i, j) = (j + 1) * 0.4 * std::exp(-3.0 * t) * (w * std::cos(w * t) - 3.0 * std::sin(w * t));
    }
  }
}

const std::vector<std::string> kJoints = {"right_knee", "right_hip", "left_hip", "right_ankle", "left_knee"};

TEST_CASE("nice_axis covers the data with 1-2-5 steps") {
  Axis a = nice_axis(0.0, 0.9);
  CHECK(a.step == doctest::Approx(0.2));
  CHECK(a.lo == 0.0);
  CHECK(a.hi == doctest::Approx(1.0));
  a = nice_axis(-3.2, 47.0);
  CHECK(a.step == doctest::Approx(10.0));
  CHECK(a.lo == doctest::Approx(-10.0));
  CHECK(a.hi == doctest::Approx(50.0));
  a = nice_axis(0.013, 0.0131);
  CHECK(a.lo <= 0.013);
  CHECK(a.hi >= 0.0131);
  a = nice_axis(2.0, 2.0);  // degenerate: widened
  CHECK(a.lo < 2.0);
  CHECK(a.hi > 2.0);
  a = nice_axis(0.0, 0.0);
  CHECK(a.lo == doctest::Approx(-1.0));
  CHECK(a.hi == doctest::Approx(1.0));
  a = nice_axis(std::numeric_limits<double>::quiet_NaN(), 1.0);
  CHECK(a.lo == 0.0);
  CHECK(a.hi == 1.0);
}

TEST_CASE("Per-joint error grid renders, is deterministic and names every joint") {
  Eigen::VectorXd time;
  Eigen::MatrixXd ep, ev;
  make_errors(time, ep, ev);
  const std::string svg = render_joint_errors(time, ep, ev, kJoints, JointErrorLayout::panel_per_joint,
                                              "Errors r - x, gamma = 1e-7 (illustrative data)");
  CHECK(svg == render_joint_errors(time, ep, ev, kJoints, JointErrorLayout::panel_per_joint,
                                   "Errors r - x, gamma = 1e-7 (illustrative data)"));
  for (const std::string& j : kJoints) {
    CHECK(svg.find(j + ": position error") != std::string::npos);
    CHECK(svg.find(j + ": velocity error") != std::string::npos);
  }
  CHECK(svg.find("error (deg/s)") != std::string::npos);
  testing::check_renders(svg, "joint_errors_grid");
}

TEST_CASE("Overlay layout renders with a legend per panel") {
  Eigen::VectorXd time;
  Eigen::MatrixXd ep, ev;
  make_errors(time, ep, ev);
  const std::string svg = render_joint_errors(time, ep, ev, kJoints, JointErrorLayout::overlay, "Overlay");
  for (const std::string& j : kJoints) CHECK(svg.find(">" + j + "</text>") != std::string::npos);
  testing::check_renders(svg, "joint_errors_overlay");
}

TEST_CASE("Non-finite points break the line, hostile labels are escaped, a flat series renders") {
  Panel p;
  p.title = "A <panel> & \"its\" title";
  p.x_label = "t (s)";
  p.y_label = "y";
  Series s;
  s.label = "a<b";
  s.x = Eigen::VectorXd::LinSpaced(6, 0.0, 0.5);
  s.y.resize(6);
  s.y << 0.0, 1.0, std::numeric_limits<double>::quiet_NaN(), 3.0, 2.0, 1.0;
  p.series.push_back(s);
  Series flat;
  flat.label = "flat";
  flat.x = s.x;
  flat.y = Eigen::VectorXd::Zero(6);
  flat.dashed = true;
  Panel q;
  q.series.push_back(flat);
  const std::string svg = render_line_plots({p, q}, [] {
    FigureOptions o;
    o.title = "Two & more";
    o.columns = 1;
    return o;
  }());
  CHECK(svg.find("nan") == std::string::npos);
  // Points 0–1 and 3–5 are two polylines of the first series.
  std::size_t polylines = 0;
  for (std::size_t at = svg.find("<polyline"); at != std::string::npos; at = svg.find("<polyline", at + 1)) {
    ++polylines;
  }
  CHECK(polylines == 3);
  testing::check_renders(svg, "line_plot_edge_cases");
}

TEST_CASE("A diverged series with huge values still renders") {
  Panel p;
  Series s;
  s.x = Eigen::VectorXd::LinSpaced(4, 0.0, 0.3);
  s.y.resize(4);
  s.y << 0.0, 1.0, 1e200, -1e308;
  p.series.push_back(s);
  testing::check_renders(render_line_plots({p}), "line_plot_diverged");
  CHECK(nice_axis(-1e308, 1e308).hi == 1.0);
}

// How often `part` occurs in `s`.
std::size_t count(const std::string& s, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t at = s.find(part); at != std::string::npos; at = s.find(part, at + 1)) ++n;
  return n;
}

TEST_CASE("Markers: a labelled vertical line in their panel within the x axis, none outside it") {
  Panel p;
  Series s;
  s.x = Eigen::VectorXd::LinSpaced(10, 0.0, 0.9);
  s.y = s.x.array().square();
  p.series.push_back(s);
  p.markers.push_back({0.3, "left_knee free at 0.30 s", "#b5179e", true});
  p.markers.push_back({0.85, "fell at 0.850 s", "#111111", false});
  p.markers.push_back({1.5, "beyond the axis", "#111111", false});
  Panel bare;
  bare.series.push_back(s);
  FigureOptions o;
  o.title = "Markers";
  o.subtitle = "a fault — a failure";
  const std::string svg = render_line_plots({p, bare}, o);
  CHECK(svg == render_line_plots({p, bare}, o));
  CHECK(count(svg, ">left_knee free at 0.30 s</text>") == 1);
  CHECK(count(svg, ">fell at 0.850 s</text>") == 1);
  CHECK(count(svg, "beyond the axis") == 0);
  // Two vertical marker lines in their colors, the fault's dashed: x1 = x2 from y0 to y0 + ph.
  CHECK(count(svg, "stroke=\"#b5179e\" fill=\"none\" stroke-width=\"1.30\" stroke-dasharray=\"4 3\"") == 1);
  CHECK(count(svg, "stroke=\"#111111\" fill=\"none\" stroke-width=\"1.30\"/>") == 1);
  // The failure at the right edge is labelled to the left of its line, the fault to the right.
  CHECK(svg.find("text-anchor=\"end\" fill=\"#111111\">fell at") != std::string::npos);
  CHECK(svg.find("text-anchor=\"start\" fill=\"#b5179e\">left_knee free") != std::string::npos);
  CHECK(svg.find(">a fault — a failure</text>") != std::string::npos);
  testing::check_renders(svg, "line_plot_markers");
  // Without markers nothing of them is drawn.
  const std::string plain = render_line_plots({bare}, FigureOptions{});
  CHECK(count(plain, "stroke-width=\"1.30\"") == 0);
}

TEST_CASE("Panel::x_min / x_max set the x axis beyond the data (a run that ended early)") {
  Panel p;
  Series s;
  s.x = Eigen::VectorXd::LinSpaced(5, 0.0, 0.4);
  s.y = Eigen::VectorXd::Ones(5);
  p.series.push_back(s);
  const std::string tight = render_line_plots({p});
  CHECK(tight.find(">0.8</text>") == std::string::npos);
  p.x_min = 0.0;
  p.x_max = 0.9;
  const std::string wide = render_line_plots({p});
  CHECK(wide.find(">0.8</text>") != std::string::npos);
  p.x_max = -1.0;  // not above x_min: ignored
  CHECK(render_line_plots({p}) == tight);
}

TEST_CASE("A series that does not set the y range: its outliers go in an off-scale band, as glyphs") {
  Panel p;
  Series curve;
  curve.label = "curve";
  curve.x = Eigen::VectorXd::LinSpaced(10, 1.0, 10.0);
  curve.y = Eigen::VectorXd::LinSpaced(10, 2.0, 3.0);  // rises from bottom left to top right
  p.series.push_back(curve);
  Series outliers;
  outliers.label = "outliers";
  outliers.x = Eigen::VectorXd::LinSpaced(2, 4.0, 7.0);
  outliers.y = Eigen::VectorXd::Constant(2, 6.3);
  outliers.line = false;
  outliers.marker = PointMarker::cross;
  outliers.color = "#d62728";
  outliers.sets_range = false;
  p.series.push_back(outliers);
  p.off_scale_label = "penalty";
  p.legend_at = LegendCorner::best_fit;
  const std::string svg = render_line_plots({p});
  CHECK(count(svg, ">penalty</text>") == 1);
  CHECK(count(svg, ">3.0</text>") == 1);  // the axis is the curve's, 2 … 3
  CHECK(count(svg, ">6.0</text>") == 0);
  CHECK(count(svg, "<polyline") == 1);                                                   // the outliers are not joined
  CHECK(count(svg, "stroke=\"#d62728\" fill=\"none\" stroke-width=\"1.60\"") == 3 * 2);  // 2 crosses + legend
  // The curve runs through the bottom left and top right corners: the legend goes top left.
  const std::size_t legend_box = svg.find("fill=\"#ffffff\" stroke-width=\"1.00\" opacity=\"0.900\"");
  REQUIRE(legend_box != std::string::npos);
  const std::size_t x_at = svg.rfind("<rect x=\"", legend_box);
  CHECK(std::strtod(svg.c_str() + x_at + 9, nullptr) < 100.0);
  testing::check_renders(svg, "line_plot_off_scale");
  // When nothing sets the range, every series does: no band.
  p.series.erase(p.series.begin());
  CHECK(count(render_line_plots({p}), ">penalty</text>") == 0);
}

TEST_CASE("render_line_plots and render_joint_errors reject bad input") {
  CHECK_THROWS_AS(render_line_plots({}), InvalidArgument);
  Panel p;
  Series s;
  s.x = Eigen::VectorXd::Zero(3);
  s.y = Eigen::VectorXd::Zero(2);
  p.series.push_back(s);
  CHECK_THROWS_WITH_AS(render_line_plots({p}), doctest::Contains("3 x values and 2 y values"), InvalidArgument);
  CHECK_THROWS_AS(render_line_plots({Panel{}},
                                    [] {
                                      FigureOptions o;
                                      o.columns = 0;
                                      return o;
                                    }()),
                  InvalidArgument);
  Eigen::VectorXd time;
  Eigen::MatrixXd ep, ev;
  make_errors(time, ep, ev);
  CHECK_THROWS_AS(render_joint_errors(time, ep, ev, {"a", "b"}), InvalidArgument);
  CHECK_THROWS_AS(render_joint_errors(time.head(10), ep, ev, kJoints), InvalidArgument);
  CHECK_THROWS_AS(render_joint_errors(time, ep, ev.leftCols(4), kJoints), InvalidArgument);
}

}  // namespace
}  // namespace bipedlqr::plot
