#include "runtime/plot/stick_figure.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "runtime/common/error.h"
#include "runtime/plot/line_plot.h"
#include "runtime/plot/svg.h"

namespace bipedlqr::plot {

namespace {

constexpr double kTitleHeight = 30.0;
constexpr double kMargin = 24.0;

std::string segment_color(int style) {
  switch (style) {
    case 0:
      return "#222222";
    case 1:
      return "#1f77b4";
    case 2:
      return "#d62728";
    case 3:
      return "#2ca02c";
    default:
      return series_color(style);
  }
}

// Finite and within 1000 km: a diverged run's absurd coordinates would otherwise squash the
// drawing.
bool finite(const Segment& s) {
  constexpr double kFar = 1e6;
  return s.from.allFinite() && s.to.allFinite() && s.from.cwiseAbs().maxCoeff() <= kFar &&
         s.to.cwiseAbs().maxCoeff() <= kFar;
}

void validate(const StickFigureOptions& o, const char* caller) {
  const bool ok = std::isfinite(o.width) && std::isfinite(o.height) && o.width >= 100.0 && o.height >= 100.0 &&
                  std::isfinite(o.ground_height) && o.min_opacity >= 0.0 && o.max_opacity <= 1.0 &&
                  o.min_opacity <= o.max_opacity && std::isfinite(o.line_width) && o.line_width > 0.0;
  if (!ok) {
    throw InvalidArgument(std::string(caller) +
                          ": options out of range (width, height >= 100 px; ground_height finite; "
                          "0 <= min_opacity <= max_opacity <= 1; line_width > 0)");
  }
}

// The world box [xmin, xmax] × [ymin, ymax] (m) of the frames and the ground, padded.
struct Box {
  double xmin = std::numeric_limits<double>::infinity();
  double xmax = -std::numeric_limits<double>::infinity();
  double ymin = std::numeric_limits<double>::infinity();
  double ymax = -std::numeric_limits<double>::infinity();
  void add(const Eigen::Vector2d& p) {
    xmin = std::min(xmin, p.x());
    xmax = std::max(xmax, p.x());
    ymin = std::min(ymin, p.y());
    ymax = std::max(ymax, p.y());
  }
};

Box world_box(const std::vector<const StickFrame*>& frames, double ground) {
  Box box;
  for (const StickFrame* frame : frames) {
    for (const Segment& s : *frame) {
      if (!finite(s)) continue;
      box.add(s.from);
      box.add(s.to);
    }
  }
  if (!(box.xmin <= box.xmax)) {
    box.xmin = -0.5;
    box.xmax = 0.5;
    box.ymin = ground;
    box.ymax = ground + 1.0;
  }
  box.ymin = std::min(box.ymin, ground);
  box.ymax = std::max(box.ymax, ground);
  const double size = std::max({box.xmax - box.xmin, box.ymax - box.ymin, 1e-3});
  const double pad = 0.08 * size;
  box.xmin -= pad;
  box.xmax += pad;
  box.ymin -= pad;
  box.ymax += pad;
  return box;
}

// Maps world (m, y up) into a px rectangle with equal scale on both axes, centred.
struct View {
  double scale = 1.0;
  double ox = 0.0;
  double oy = 0.0;
  Box box;
  Eigen::Vector2d operator()(const Eigen::Vector2d& p) const {
    return {ox + (p.x() - box.xmin) * scale, oy - (p.y() - box.ymin) * scale};
  }
};

View make_view(const Box& box, double x, double y, double w, double h) {
  View v;
  v.box = box;
  v.scale = std::min(w / (box.xmax - box.xmin), h / (box.ymax - box.ymin));
  v.ox = x + 0.5 * (w - (box.xmax - box.xmin) * v.scale);
  v.oy = y + h - 0.5 * (h - (box.ymax - box.ymin) * v.scale);
  return v;
}

void draw_ground(SvgWriter& svg, const View& view, double ground, double x0, double x1) {
  const double gy = view(Eigen::Vector2d(0.0, ground)).y();
  Style line;
  line.stroke = "#555555";
  line.stroke_width = 1.5;
  svg.line(x0, gy, x1, gy, line);
  Style hatch;
  hatch.stroke = "#999999";
  for (double x = x0 + 4.0; x < x1; x += 12.0) svg.line(x, gy, x - 7.0, gy + 7.0, hatch);
}

void draw_frame(SvgWriter& svg, const View& view, const StickFrame& frame, const StickFigureOptions& o, double opacity,
                bool ghost) {
  svg.begin_group(std::clamp(opacity, 0.0, 1.0));
  for (const Segment& s : frame) {
    if (!finite(s)) continue;
    const Eigen::Vector2d a = view(s.from);
    const Eigen::Vector2d b = view(s.to);
    Style line;
    line.stroke = ghost ? "#9a9a9a" : segment_color(s.style);
    line.stroke_width = ghost ? 0.7 * o.line_width : o.line_width;
    if (ghost) line.dasharray = "6 4";
    svg.polyline({a, b}, line);
  }
  if (o.mark_joints && !ghost) {
    for (const Segment& s : frame) {
      if (!finite(s)) continue;
      Style dot;
      dot.fill = segment_color(s.style);
      for (const Eigen::Vector2d& p : {view(s.from), view(s.to)}) {
        svg.circle(p.x(), p.y(), 0.9 * o.line_width, dot);
      }
    }
  }
  svg.end_group();
}

void draw_scale_bar(SvgWriter& svg, const View& view, double x, double y) {
  const Axis axis = nice_axis(0.0, 0.25 * (view.box.xmax - view.box.xmin), 1);
  const double length = axis.step;
  const double px = length * view.scale;
  Style bar;
  bar.stroke = "#333333";
  bar.stroke_width = 1.5;
  svg.line(x, y, x + px, y, bar);
  svg.line(x, y - 4.0, x, y + 4.0, bar);
  svg.line(x + px, y - 4.0, x + px, y + 4.0, bar);
  TextStyle text;
  text.size = 10.0;
  text.anchor = "middle";
  const int decimals = std::clamp(static_cast<int>(-std::floor(std::log10(length) + 1e-9)), 0, 9);
  svg.text(x + px / 2.0, y - 6.0, format_fixed(length, decimals) + " m", text);
}

double frame_opacity(const StickFigureOptions& o, std::size_t f, std::size_t count) {
  if (count <= 1) return o.max_opacity;
  return o.min_opacity + (o.max_opacity - o.min_opacity) * static_cast<double>(f) / static_cast<double>(count - 1);
}

constexpr double kSubtitleHeight = 18.0;
constexpr double kLegendHeight = 22.0;
constexpr double kKeyHeight = 30.0;

double heading_height(const StickFigureOptions& o) {
  return (o.title.empty() ? 0.0 : kTitleHeight) + (o.subtitle.empty() ? 0.0 : kSubtitleHeight) +
         (o.legend.empty() ? 0.0 : kLegendHeight);
}

// The legend as one centred row: a short segment in each entry's style, then its text.
void draw_legend(SvgWriter& svg, const StickFigureOptions& o, double cx, double cy) {
  constexpr double kSample = 20.0, kGap = 5.0, kSpacing = 14.0, kSize = 11.0;
  double total = 0.0;
  for (const StickLegendEntry& e : o.legend) total += kSample + kGap + estimate_text_width(e.label, kSize) + kSpacing;
  double x = cx - (total - kSpacing) / 2.0;
  TextStyle text;
  text.size = kSize;
  for (const StickLegendEntry& e : o.legend) {
    Style line;
    line.stroke = e.ghost ? "#9a9a9a" : segment_color(e.style);
    line.stroke_width = e.ghost ? 0.7 * o.line_width : o.line_width;
    if (e.ghost) line.dasharray = "6 4";
    svg.line(x, cy, x + kSample, cy, line);
    svg.text(x + kSample + kGap, cy + 4.0, e.label, text);
    x += kSample + kGap + estimate_text_width(e.label, kSize) + kSpacing;
  }
}

// Title, subtitle and legend, stacked from the top.
void draw_heading(SvgWriter& svg, const StickFigureOptions& o) {
  const double cx = o.width / 2.0;
  double y = 0.0;
  if (!o.title.empty()) {
    TextStyle text;
    text.size = 14.0;
    text.bold = true;
    text.anchor = "middle";
    svg.text(cx, 21.0, o.title, text);
    y += kTitleHeight;
  }
  if (!o.subtitle.empty()) {
    TextStyle text;
    text.size = 11.5;
    text.anchor = "middle";
    text.fill = "#333333";
    svg.text(cx, y + 11.0, o.subtitle, text);
    y += kSubtitleHeight;
  }
  if (!o.legend.empty()) draw_legend(svg, o, cx, y + kLegendHeight / 2.0);
}

// The highest finite point of a frame, if any.
bool top_of(const StickFrame& frame, Eigen::Vector2d& top) {
  bool found = false;
  for (const Segment& s : frame) {
    if (!finite(s)) continue;
    for (const Eigen::Vector2d& p : {s.from, s.to}) {
      if (!found || p.y() > top.y()) top = p;
      found = true;
    }
  }
  return found;
}

// The first and the last frame's labels above their highest points; the first's is left out where
// the two would overlap (frames that barely moved), the key still giving every time.
void label_end_frames(SvgWriter& svg, const View& view, const std::vector<StickFrame>& frames,
                      const std::vector<std::string>& labels) {
  constexpr double kSize = 10.0;
  TextStyle text;
  text.size = kSize;
  text.anchor = "middle";
  text.fill = "#333333";
  // On a light box: other frames' links may pass behind the label.
  auto label = [&](const Eigen::Vector2d& px, const std::string& l) {
    const double w = estimate_text_width(l, kSize);
    Style box = fill_style("#ffffff");
    box.opacity = 0.8;
    svg.rect(px.x() - w / 2.0 - 2.0, px.y() - 8.0 - kSize, w + 4.0, kSize + 3.5, box);
    svg.text(px.x(), px.y() - 8.0, l, text);
  };
  Eigen::Vector2d last_top;
  const bool has_last = top_of(frames.back(), last_top);
  const Eigen::Vector2d last_px = has_last ? view(last_top) : Eigen::Vector2d::Zero();
  if (has_last) label(last_px, labels.back());
  Eigen::Vector2d first_top;
  if (frames.size() < 2 || !top_of(frames.front(), first_top)) return;
  const Eigen::Vector2d first_px = view(first_top);
  const double apart =
      (estimate_text_width(labels.front(), kSize) + estimate_text_width(labels.back(), kSize)) / 2.0 + 6.0;
  if (has_last && std::abs(first_px.x() - last_px.x()) < apart && std::abs(first_px.y() - last_px.y()) < 14.0) return;
  label(first_px, labels.front());
}

// The time key, right-aligned at x_end: a bar at each frame's opacity above its label, labels
// thinned to every k-th (and the last) so that they do not overlap.
void draw_frame_key(SvgWriter& svg, const StickFigureOptions& o, double x_end, double y_bottom, double max_width) {
  constexpr double kSize = 9.0;
  const std::size_t count = o.frame_labels.size();
  double widest = 0.0;
  for (const std::string& l : o.frame_labels) widest = std::max(widest, estimate_text_width(l, kSize));
  const double cell = std::clamp(max_width / static_cast<double>(count), 8.0, std::max(widest + 8.0, 22.0));
  const std::size_t every = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil((widest + 4.0) / cell)));
  const double x0 = x_end - cell * static_cast<double>(count);
  TextStyle caption;
  caption.size = 10.0;
  caption.anchor = "end";
  if (!o.frame_key_caption.empty()) svg.text(x0 - 6.0, y_bottom - 14.0, o.frame_key_caption, caption);
  TextStyle label;
  label.size = kSize;
  label.anchor = "middle";
  label.fill = "#444444";
  for (std::size_t f = 0; f < count; ++f) {
    const double cx = x0 + cell * (static_cast<double>(f) + 0.5);
    svg.begin_group(std::clamp(frame_opacity(o, f, count), 0.0, 1.0));
    Style bar = stroke_style(segment_color(0), std::min(o.line_width, 0.5 * cell));
    svg.line(cx, y_bottom - 26.0, cx, y_bottom - 12.0, bar);
    svg.end_group();
    const bool shown = f + 1 == count || (f % every == 0 && count - 1 - f >= every);
    if (shown) svg.text(cx, y_bottom - 1.0, o.frame_labels[f], label);
  }
}

}  // namespace

std::string render_stick_sequence(const std::vector<StickFrame>& frames, const StickFigureOptions& options) {
  validate(options, "render_stick_sequence");
  if (frames.empty()) throw InvalidArgument("render_stick_sequence: frames is empty");
  const bool key = !options.frame_labels.empty();
  if (key && options.frame_labels.size() != frames.size()) {
    throw InvalidArgument("render_stick_sequence: " + std::to_string(options.frame_labels.size()) +
                          " frame labels for " + std::to_string(frames.size()) + " frames");
  }
  std::vector<const StickFrame*> all;
  for (const StickFrame& f : frames) all.push_back(&f);
  const double top = heading_height(options);
  const double bottom = key ? kKeyHeight : 0.0;
  const View view = make_view(world_box(all, options.ground_height), kMargin, top + kMargin,
                              options.width - 2.0 * kMargin, options.height - top - bottom - 2.0 * kMargin);
  SvgWriter svg(options.width, options.height);
  draw_heading(svg, options);
  draw_ground(svg, view, options.ground_height, kMargin, options.width - kMargin);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    draw_frame(svg, view, frames[f], options, frame_opacity(options, f, frames.size()), false);
  }
  if (key) {
    label_end_frames(svg, view, frames, options.frame_labels);
    // Right of the scale bar, which takes at most a quarter of the drawing plus its label.
    draw_frame_key(svg, options, options.width - kMargin, options.height - 6.0, 0.55 * options.width);
  }
  if (options.scale_bar) draw_scale_bar(svg, view, kMargin + 8.0, options.height - 10.0);
  return svg.finish();
}

std::string render_pose_comparison(const StickFrame& ideal, const StickFrame& actual, std::string_view ideal_title,
                                   std::string_view actual_title, const StickFigureOptions& options) {
  validate(options, "render_pose_comparison");
  const double top = heading_height(options) + 26.0;
  const double half = options.width / 2.0;
  const Box box = world_box({&ideal, &actual}, options.ground_height);
  SvgWriter svg(options.width, options.height);
  draw_heading(svg, options);
  TextStyle subtitle;
  subtitle.size = 12.0;
  subtitle.anchor = "middle";
  const double subtitle_y = top - 8.0;
  for (int side = 0; side < 2; ++side) {
    const double x = side * half;
    const View view =
        make_view(box, x + kMargin, top + kMargin, half - 2.0 * kMargin, options.height - top - 2.0 * kMargin);
    svg.text(x + half / 2.0, subtitle_y, side == 0 ? ideal_title : actual_title, subtitle);
    draw_ground(svg, view, options.ground_height, x + kMargin, x + half - kMargin);
    if (side == 1 && options.ghost_ideal) draw_frame(svg, view, ideal, options, 1.0, true);
    draw_frame(svg, view, side == 0 ? ideal : actual, options, options.max_opacity, false);
    if (side == 0 && options.scale_bar) draw_scale_bar(svg, view, x + kMargin + 8.0, options.height - 10.0);
  }
  Style divider;
  divider.stroke = "#dddddd";
  svg.line(half, top - 20.0, half, options.height - 8.0, divider);
  return svg.finish();
}

}  // namespace bipedlqr::plot
