#include "runtime/plot/line_plot.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <string>

#include "runtime/common/error.h"
#include "runtime/plot/svg.h"

namespace bipedlqr::plot {

namespace {

constexpr double kLeft = 62.0;
constexpr double kRight = 14.0;
constexpr double kTop = 28.0;
constexpr double kBottom = 44.0;
constexpr double kFigureTitleHeight = 34.0;
constexpr double kSubtitleHeight = 20.0;
constexpr double kBand = 18.0;  // the off-scale band of a panel, px
constexpr double kFarPx = 1e6;

// A tick label: fixed with just enough decimals for the step; scientific ("1.5e+08") for axes
// beyond 10⁶ or with steps below 10⁻⁶, which fixed notation would make unreadable.
std::string tick_label(double v, const Axis& axis) {
  const double magnitude = std::max(std::abs(axis.lo), std::abs(axis.hi));
  if (magnitude < 1e6 && axis.step >= 1e-6) {
    return format_fixed(v, std::clamp(static_cast<int>(-std::floor(std::log10(axis.step) + 1e-9)), 0, 9));
  }
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::scientific, 1);
  return std::string(buffer, r.ptr);
}

// Ticks at the multiples of axis.step within [lo, hi] (with a little slack for rounding).
std::vector<double> ticks(const Axis& axis, double lo, double hi) {
  std::vector<double> ticks;
  const double slack = 1e-9 * axis.step;
  const double first = std::ceil((lo - slack) / axis.step);
  for (int i = 0; i < 100; ++i) {
    const double v = (first + i) * axis.step;
    if (v > hi + slack) break;
    ticks.push_back(std::abs(v) < slack ? 0.0 : v);
  }
  return ticks;
}

struct Range {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  void add(double v) {
    min = std::min(min, v);
    max = std::max(max, v);
  }
  bool empty() const { return !(min <= max); }
};

// Markers between the series and the frame: lines clipped to the plot area by the x test, labels
// stacked from the bottom up, each on a light box so that it reads over the curves.
template <typename ToPx>
void draw_markers(SvgWriter& svg, const std::vector<Marker>& markers, double xlo, double xhi, double x0, double y0,
                  double pw, double ph, const ToPx& X) {
  const double slack = 1e-9 * std::max(1.0, std::abs(xhi - xlo));
  constexpr double kSize = 9.5;
  int row = 0;
  for (const Marker& m : markers) {
    if (!std::isfinite(m.x) || m.x < xlo - slack || m.x > xhi + slack) continue;
    const double mx = X(m.x);
    Style line = stroke_style(m.color, 1.3);
    if (m.dashed) line.dasharray = "4 3";
    svg.line(mx, y0, mx, y0 + ph, line);
    if (m.label.empty()) continue;
    const bool left = mx > x0 + 2.0 * pw / 3.0;
    const double width = estimate_text_width(m.label, kSize);
    const double baseline = y0 + ph - 5.0 - 13.0 * row++;
    const double tx = left ? mx - 4.0 : mx + 4.0;
    Style box = fill_style("#ffffff");
    box.opacity = 0.75;
    svg.rect(left ? tx - width - 2.0 : tx - 2.0, baseline - kSize, width + 4.0, kSize + 3.5, box);
    TextStyle text;
    text.size = kSize;
    text.fill = m.color;
    text.anchor = left ? "end" : "start";
    svg.text(tx, baseline, m.label, text);
  }
}

// A point glyph centred at (x, y) in `color`.
void draw_point(SvgWriter& svg, PointMarker marker, double x, double y, const std::string& color) {
  switch (marker) {
    case PointMarker::none:
      return;
    case PointMarker::dot:
      svg.circle(x, y, 2.2, fill_style(color));
      return;
    case PointMarker::cross: {
      const Style stroke = stroke_style(color, 1.6);
      svg.line(x - 3.2, y - 3.2, x + 3.2, y + 3.2, stroke);
      svg.line(x - 3.2, y + 3.2, x + 3.2, y - 3.2, stroke);
      return;
    }
    case PointMarker::square:
      svg.rect(x - 4.0, y - 4.0, 8.0, 8.0, stroke_style(color, 1.8));
      return;
  }
}

void draw_panel(SvgWriter& svg, const Panel& panel, double ox, double oy, double w, double h) {
  // The y range comes from the series that set it, or from every series if those have no point.
  Range xr;
  Range yr;
  Range all_y;
  for (const Series& s : panel.series) {
    for (Eigen::Index i = 0; i < s.x.size(); ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        xr.add(s.x[i]);
        all_y.add(s.y[i]);
        if (s.sets_range) yr.add(s.y[i]);
      }
    }
  }
  const bool any_sets_range = !yr.empty();
  if (!any_sets_range) yr = all_y;
  const Axis xa = xr.empty() ? nice_axis(0.0, 1.0) : nice_axis(xr.min, xr.max);
  const Axis ya = yr.empty() ? nice_axis(0.0, 1.0) : nice_axis(yr.min, yr.max);
  // Time axes span the data exactly (0 … t_f); a degenerate x range falls back to the nice one.
  const bool tight = !xr.empty() && xr.max > xr.min;
  const bool given = panel.x_min && panel.x_max && std::isfinite(*panel.x_min) && std::isfinite(*panel.x_max) &&
                     *panel.x_min < *panel.x_max;
  const double xlo = given ? *panel.x_min : tight ? xr.min : xa.lo;
  const double xhi = given ? *panel.x_max : tight ? xr.max : xa.hi;
  const Axis x_ticks = given ? nice_axis(xlo, xhi) : xa;
  // Bands above and below the y axis for the off-scale points of the series that do not set it.
  bool above = false, below = false;
  for (const Series& s : panel.series) {
    if (s.sets_range || !any_sets_range) continue;
    for (Eigen::Index i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      above = above || s.y[i] > ya.hi;
      below = below || s.y[i] < ya.lo;
    }
  }

  const double x0 = ox + kLeft;
  const double y0 = oy + kTop;
  const double pw = w - kLeft - kRight;
  const double ph = h - kTop - kBottom;
  const double ay0 = y0 + (above ? kBand : 0.0);                          // the y axis' top …
  const double aph = ph - (above ? kBand : 0.0) - (below ? kBand : 0.0);  // … and height
  // Clamped far outside the clip rectangle, so that a diverged run's huge values stay finite in px.
  auto X = [&](double v) { return std::clamp(x0 + (v - xlo) / (xhi - xlo) * pw, -kFarPx, kFarPx); };
  auto Y = [&](double v) { return std::clamp(ay0 + aph - (v - ya.lo) / (ya.hi - ya.lo) * aph, -kFarPx, kFarPx); };
  auto pinned_y = [&](double v) { return v > ya.hi ? y0 + kBand / 2.0 : v < ya.lo ? ay0 + aph + kBand / 2.0 : Y(v); };

  Style grid;
  grid.stroke = "#e8e8e8";
  TextStyle tick_text;
  tick_text.size = 10.0;
  tick_text.fill = "#444444";

  tick_text.anchor = "end";
  for (double v : ticks(ya, ya.lo, ya.hi)) {
    svg.line(x0, Y(v), x0 + pw, Y(v), grid);
    svg.line(x0 - 4.0, Y(v), x0, Y(v), stroke_style("#666666"));
    svg.text(x0 - 6.0, Y(v) + 3.5, tick_label(v, ya), tick_text);
  }
  Style band = fill_style("#f3f3f3");
  Style band_edge = stroke_style("#b0b0b0");
  band_edge.dasharray = "3 2";
  for (const auto& [on, top] : {std::pair<bool, double>{above, y0}, std::pair<bool, double>{below, ay0 + aph}}) {
    if (!on) continue;
    svg.rect(x0, top, pw, kBand, band);
    const double edge = top == y0 ? ay0 : ay0 + aph;
    svg.line(x0, edge, x0 + pw, edge, band_edge);
    TextStyle band_text = tick_text;
    band_text.size = 9.0;
    svg.text(x0 - 6.0, top + kBand / 2.0 + 3.0, panel.off_scale_label, band_text);
  }
  tick_text.anchor = "middle";
  for (double v : ticks(x_ticks, xlo, xhi)) {
    svg.line(X(v), ay0, X(v), ay0 + aph, grid);
    svg.line(X(v), y0 + ph, X(v), y0 + ph + 4.0, stroke_style("#666666"));
    svg.text(X(v), y0 + ph + 15.0, tick_label(v, x_ticks), tick_text);
  }
  if (ya.lo < 0.0 && ya.hi > 0.0) {
    Style zero;
    zero.stroke = "#9a9a9a";
    svg.line(x0, Y(0.0), x0 + pw, Y(0.0), zero);
  }

  const std::string clip = svg.clip_rect(x0, y0, pw, ph);
  svg.begin_group(1.0, clip);
  std::vector<Eigen::Vector2d> drawn;  // px of what the series drew, for the legend's best fit
  struct Glyph {
    Eigen::Vector2d at;
    PointMarker marker;
    std::string color;
  };
  std::vector<Glyph> glyphs;
  for (std::size_t si = 0; si < panel.series.size(); ++si) {
    const Series& s = panel.series[si];
    const bool pinned = !s.sets_range && any_sets_range;
    Style line;
    line.stroke = s.color.empty() ? series_color(static_cast<int>(si)) : s.color;
    line.stroke_width = 1.6;
    if (s.dashed) line.dasharray = "5 3";
    std::vector<Eigen::Vector2d> points;  // every finite point, for the glyphs over the line
    std::vector<Eigen::Vector2d> run;
    for (Eigen::Index i = 0; i <= s.x.size(); ++i) {
      const bool ok = i < s.x.size() && std::isfinite(s.x[i]) && std::isfinite(s.y[i]);
      if (ok) {
        run.emplace_back(X(s.x[i]), pinned ? pinned_y(s.y[i]) : Y(s.y[i]));
        points.push_back(run.back());
        drawn.push_back(run.back());
        continue;
      }
      if (s.line) {
        if (run.size() == 1 && s.marker == PointMarker::none) {
          svg.circle(run[0].x(), run[0].y(), 1.5, fill_style(line.stroke));
        }
        svg.polyline(run, line);
        // The legend should avoid the lines too, not only their vertices.
        for (std::size_t k = 1; k < run.size(); ++k) {
          const int steps = static_cast<int>(std::min(200.0, (run[k] - run[k - 1]).norm() / 4.0));
          for (int q = 1; q < steps; ++q) drawn.push_back(run[k - 1] + (run[k] - run[k - 1]) * (q / double(steps)));
        }
      }
      run.clear();
    }
    if (s.marker != PointMarker::none) {
      for (const Eigen::Vector2d& p : points) glyphs.push_back({p, s.marker, line.stroke});
    }
  }
  svg.end_group();
  // Outside the clip, so that a glyph on the frame (the last evaluation, say) is drawn whole.
  const double edge = 1e-6;
  for (const Glyph& g : glyphs) {
    const Eigen::Vector2d& p = g.at;
    if (p.x() >= x0 - edge && p.x() <= x0 + pw + edge && p.y() >= y0 - edge && p.y() <= y0 + ph + edge)
      draw_point(svg, g.marker, p.x(), p.y(), g.color);
  }
  draw_markers(svg, panel.markers, xlo, xhi, x0, y0, pw, ph, X);

  Style frame;
  frame.stroke = "#888888";
  svg.rect(x0, y0, pw, ph, frame);

  TextStyle title_text;
  title_text.size = 12.0;
  title_text.bold = true;
  title_text.anchor = "middle";
  if (!panel.title.empty()) svg.text(x0 + pw / 2.0, oy + 18.0, panel.title, title_text);
  TextStyle label_text;
  label_text.size = 11.0;
  label_text.anchor = "middle";
  if (!panel.x_label.empty()) svg.text(x0 + pw / 2.0, oy + h - 9.0, panel.x_label, label_text);
  if (!panel.y_label.empty()) {
    label_text.rotate = -90.0;
    svg.text(ox + 15.0, ay0 + aph / 2.0, panel.y_label, label_text);
  }

  if (!panel.legend) return;
  std::vector<std::size_t> entries;
  double longest = 0.0;
  for (std::size_t si = 0; si < panel.series.size(); ++si) {
    if (panel.series[si].label.empty()) continue;
    entries.push_back(si);
    longest = std::max(longest, estimate_text_width(panel.series[si].label, 10.0));
  }
  if (entries.empty()) return;
  const double row = 14.0;
  const double lw = 34.0 + longest;
  const double lh = 6.0 + row * static_cast<double>(entries.size());
  // Inside the axis, clear of the bands.
  auto corner_at = [&](LegendCorner c) {
    const bool left = c == LegendCorner::top_left || c == LegendCorner::bottom_left;
    const bool bottom = c == LegendCorner::bottom_left || c == LegendCorner::bottom_right;
    return Eigen::Vector2d(left ? x0 + 6.0 : x0 + pw - lw - 6.0, bottom ? ay0 + aph - lh - 6.0 : ay0 + 6.0);
  };
  LegendCorner corner = panel.legend_at;
  if (corner == LegendCorner::best_fit) {
    std::size_t fewest = std::numeric_limits<std::size_t>::max();
    for (LegendCorner c :
         {LegendCorner::top_right, LegendCorner::top_left, LegendCorner::bottom_right, LegendCorner::bottom_left}) {
      const Eigen::Vector2d at = corner_at(c);
      const std::size_t under = static_cast<std::size_t>(std::count_if(drawn.begin(), drawn.end(), [&](const auto& p) {
        return p.x() >= at.x() - 3.0 && p.x() <= at.x() + lw + 3.0 && p.y() >= at.y() - 3.0 &&
               p.y() <= at.y() + lh + 3.0;
      }));
      if (under < fewest) fewest = under, corner = c;
    }
  }
  const double lx = corner_at(corner).x();
  const double ly = corner_at(corner).y();
  Style box;
  box.stroke = "#cccccc";
  box.fill = "#ffffff";
  box.opacity = 0.9;
  svg.rect(lx, ly, lw, lh, box);
  TextStyle entry_text;
  entry_text.size = 10.0;
  for (std::size_t e = 0; e < entries.size(); ++e) {
    const Series& s = panel.series[entries[e]];
    const double cy = ly + 3.0 + row * (static_cast<double>(e) + 0.5);
    Style sample;
    sample.stroke = s.color.empty() ? series_color(static_cast<int>(entries[e])) : s.color;
    sample.stroke_width = 2.0;
    if (s.dashed) sample.dasharray = "5 3";
    if (s.line) svg.line(lx + 6.0, cy, lx + 24.0, cy, sample);
    draw_point(svg, s.marker, lx + 15.0, cy, sample.stroke);
    svg.text(lx + 29.0, cy + 3.5, s.label, entry_text);
  }
}

}  // namespace

std::string series_color(int i) {
  static const char* const kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                         "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  const int n = 10;
  return kPalette[((i % n) + n) % n];
}

Axis nice_axis(double min, double max, int target_ticks) {
  if (!std::isfinite(min) || !std::isfinite(max) || !std::isfinite(max - min)) return Axis{};
  if (min > max) std::swap(min, max);
  const double scale = std::max({1.0, std::abs(min), std::abs(max)});
  if (max - min <= 1e-12 * scale) {
    const double pad = min == 0.0 ? 1.0 : 0.1 * std::abs(min);
    min -= pad;
    max += pad;
  }
  const double raw = (max - min) / std::max(1, target_ticks);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / magnitude;
  const double nice = f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0;
  Axis axis;
  axis.step = nice * magnitude;
  axis.lo = std::floor(min / axis.step + 1e-9) * axis.step;
  axis.hi = std::ceil(max / axis.step - 1e-9) * axis.step;
  if (axis.lo > min) axis.lo -= axis.step;
  if (axis.hi < max) axis.hi += axis.step;
  return axis;
}

std::string render_line_plots(const std::vector<Panel>& panels, const FigureOptions& options) {
  if (panels.empty()) throw InvalidArgument("render_line_plots: panels is empty");
  if (options.columns < 1) throw InvalidArgument("render_line_plots: options.columns must be >= 1");
  if (!(options.panel_width >= 120.0) || !(options.panel_height >= 100.0) || !std::isfinite(options.panel_width) ||
      !std::isfinite(options.panel_height)) {
    throw InvalidArgument("render_line_plots: options.panel_width must be >= 120 px and panel_height >= 100 px");
  }
  for (std::size_t p = 0; p < panels.size(); ++p) {
    for (std::size_t s = 0; s < panels[p].series.size(); ++s) {
      const Series& series = panels[p].series[s];
      if (series.x.size() != series.y.size()) {
        throw InvalidArgument("render_line_plots: panels[" + std::to_string(p) + "].series[" + std::to_string(s) +
                              "] has " + std::to_string(series.x.size()) + " x values and " +
                              std::to_string(series.y.size()) + " y values");
      }
    }
  }
  const int count = static_cast<int>(panels.size());
  const int columns = std::min(options.columns, count);
  const int rows = (count + columns - 1) / columns;
  const double top =
      (options.title.empty() ? 0.0 : kFigureTitleHeight) + (options.subtitle.empty() ? 0.0 : kSubtitleHeight);
  SvgWriter svg(columns * options.panel_width, top + rows * options.panel_height);
  if (!options.title.empty()) {
    TextStyle title;
    title.size = 15.0;
    title.bold = true;
    title.anchor = "middle";
    svg.text(svg.width() / 2.0, 22.0, options.title, title);
  }
  if (!options.subtitle.empty()) {
    TextStyle subtitle;
    subtitle.size = 12.5;
    subtitle.anchor = "middle";
    subtitle.fill = "#333333";
    svg.text(svg.width() / 2.0, top - 8.0, options.subtitle, subtitle);
  }
  for (int p = 0; p < count; ++p) {
    draw_panel(svg, panels[static_cast<std::size_t>(p)], (p % columns) * options.panel_width,
               top + (p / columns) * options.panel_height, options.panel_width, options.panel_height);
  }
  return svg.finish();
}

std::string render_joint_errors(const Eigen::VectorXd& time, const Eigen::MatrixXd& position_error_deg,
                                const Eigen::MatrixXd& velocity_error_deg_per_s,
                                const std::vector<std::string>& joint_names, JointErrorLayout layout,
                                std::string_view title) {
  const Eigen::Index n = static_cast<Eigen::Index>(joint_names.size());
  if (n == 0 || time.size() == 0) {
    throw InvalidArgument("render_joint_errors: no joints or no samples");
  }
  if (position_error_deg.rows() != time.size() || position_error_deg.cols() != n ||
      velocity_error_deg_per_s.rows() != time.size() || velocity_error_deg_per_s.cols() != n) {
    throw InvalidArgument(
        "render_joint_errors: position_error_deg and velocity_error_deg_per_s must "
        "be " +
        std::to_string(time.size()) + " x " + std::to_string(n) + " (time samples x joints), got " +
        std::to_string(position_error_deg.rows()) + " x " + std::to_string(position_error_deg.cols()) + " and " +
        std::to_string(velocity_error_deg_per_s.rows()) + " x " + std::to_string(velocity_error_deg_per_s.cols()));
  }
  std::vector<Panel> panels;
  FigureOptions options;
  options.title = std::string(title);
  options.columns = 2;
  auto series = [&](const Eigen::MatrixXd& m, Eigen::Index j, std::string label) {
    Series s;
    s.label = std::move(label);
    s.x = time;
    s.y = m.col(j);
    s.color = series_color(static_cast<int>(j));
    return s;
  };
  if (layout == JointErrorLayout::panel_per_joint) {
    options.panel_width = 380.0;
    options.panel_height = 190.0;
    for (Eigen::Index j = 0; j < n; ++j) {
      const std::string& name = joint_names[static_cast<std::size_t>(j)];
      Panel pos;
      pos.title = name + ": position error";
      pos.x_label = "t (s)";
      pos.y_label = "error (deg)";
      pos.series.push_back(series(position_error_deg, j, {}));
      Panel vel;
      vel.title = name + ": velocity error";
      vel.x_label = "t (s)";
      vel.y_label = "error (deg/s)";
      vel.series.push_back(series(velocity_error_deg_per_s, j, {}));
      panels.push_back(std::move(pos));
      panels.push_back(std::move(vel));
    }
  } else {
    options.panel_width = 480.0;
    options.panel_height = 320.0;
    Panel pos;
    pos.title = "Position error r - x";
    pos.x_label = "t (s)";
    pos.y_label = "error (deg)";
    Panel vel;
    vel.title = "Velocity error r - x";
    vel.x_label = "t (s)";
    vel.y_label = "error (deg/s)";
    for (Eigen::Index j = 0; j < n; ++j) {
      const std::string& name = joint_names[static_cast<std::size_t>(j)];
      pos.series.push_back(series(position_error_deg, j, name));
      vel.series.push_back(series(velocity_error_deg_per_s, j, name));
    }
    panels.push_back(std::move(pos));
    panels.push_back(std::move(vel));
  }
  return render_line_plots(panels, options);
}

}  // namespace bipedlqr::plot
