#include "runtime/plot/walk_figure.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "runtime/common/error.h"
#include "runtime/plot/line_plot.h"
#include "runtime/plot/svg.h"

namespace bipedlqr::plot {

namespace {

constexpr double kTitleHeight = 30.0;
constexpr double kSubtitleHeight = 18.0;
constexpr double kLegendHeight = 22.0;
constexpr double kTimeRowHeight = 24.0;  // the animation's time label and progress bar
constexpr double kLeft = 56.0;           // y tick labels and the y axis label
constexpr double kRight = 16.0;
constexpr double kTopPad = 8.0;
constexpr double kBottom = 40.0;  // x tick labels and the x axis label
constexpr double kTrunkFactor = 1.6;
constexpr int kMaxPoses = 1000;
constexpr int kMaxTimeLabels = 1000;

// A link's look: trunk, right leg, left leg, any other link.
enum class Role { trunk, right, left, other };

std::string role_color(Role role) {
  switch (role) {
    case Role::trunk:
      return "#222222";
    case Role::right:
      return "#1f77b4";
    case Role::left:
      return "#d62728";
    case Role::other:
      return "#7f7f7f";
  }
  return "#222222";
}

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

std::vector<Role> link_roles(const WalkFigureInput& in) {
  std::vector<Role> roles;
  for (std::size_t l = 0; l < in.link_names.size(); ++l) {
    const std::string& side = in.link_sides.empty() ? in.link_names[l] : in.link_sides[l];
    Role role = Role::other;
    if (static_cast<int>(l) == in.trunk) {
      role = Role::trunk;
    } else if (in.link_sides.empty() ? starts_with(side, "right") : side == "right") {
      role = Role::right;
    } else if (in.link_sides.empty() ? starts_with(side, "left") : side == "left") {
      role = Role::left;
    }
    roles.push_back(role);
  }
  return roles;
}

using Pose = std::vector<std::array<double, 4>>;

// The pose at time t, linear between the frames around it (the first or the last outside them).
Pose pose_at(const std::vector<WalkFrame>& frames, double t) {
  if (t <= frames.front().time) return frames.front().links;
  if (t >= frames.back().time) return frames.back().links;
  const auto after = std::upper_bound(frames.begin(), frames.end(), t,
                                      [](double value, const WalkFrame& f) { return value < f.time; });
  const WalkFrame& b = *after;
  const WalkFrame& a = *(after - 1);
  const double w = (t - a.time) / (b.time - a.time);
  Pose pose(a.links.size());
  for (std::size_t l = 0; l < pose.size(); ++l) {
    for (int k = 0; k < 4; ++k) pose[l][k] = a.links[l][k] + w * (b.links[l][k] - a.links[l][k]);
  }
  return pose;
}

// Each step's stance foot and the role of the link it ends (for the footprint's colour).
struct Foot {
  double time = 0.0;
  Eigen::Vector2d at = Eigen::Vector2d::Zero();
  Role role = Role::other;
};

std::vector<Foot> step_feet(const WalkFigureInput& in, const std::vector<Role>& roles) {
  std::vector<Foot> feet;
  for (std::size_t k = 0; k < in.step_starts.size(); ++k) {
    const Pose pose = pose_at(in.frames, in.step_starts[k]);
    Foot foot;
    foot.time = in.step_starts[k];
    if (in.step_feet.empty()) {
      double lowest = std::numeric_limits<double>::infinity();
      for (const auto& link : pose) lowest = std::min(lowest, link[3]);
      double forward = -std::numeric_limits<double>::infinity();
      for (std::size_t l = 0; l < pose.size(); ++l) {
        if (pose[l][3] <= lowest + 0.01 && pose[l][2] > forward) {
          forward = pose[l][2];
          foot.at = {pose[l][2], pose[l][3]};
          foot.role = roles[l];
        }
      }
    } else {
      foot.at = {in.step_feet[k][0], in.step_feet[k][1]};
      double nearest = std::numeric_limits<double>::infinity();
      for (std::size_t l = 0; l < pose.size(); ++l) {
        const double d = (Eigen::Vector2d(pose[l][2], pose[l][3]) - foot.at).norm();
        if (d < nearest) {
          nearest = d;
          foot.role = roles[l];
        }
      }
    }
    feet.push_back(foot);
  }
  return feet;
}

// The world box (m) of the poses, the feet and the ground, padded.
struct Box {
  double xmin = std::numeric_limits<double>::infinity();
  double xmax = -std::numeric_limits<double>::infinity();
  double ymin = std::numeric_limits<double>::infinity();
  double ymax = -std::numeric_limits<double>::infinity();
  void add(double x, double y) {
    xmin = std::min(xmin, x);
    xmax = std::max(xmax, x);
    ymin = std::min(ymin, y);
    ymax = std::max(ymax, y);
  }
};

Box world_box(const std::vector<Pose>& poses, const std::vector<Foot>& feet, double ground) {
  Box box;
  for (const Pose& pose : poses) {
    for (const auto& link : pose) {
      box.add(link[0], link[1]);
      box.add(link[2], link[3]);
    }
  }
  for (const Foot& f : feet) box.add(f.at.x(), f.at.y());
  box.ymin = std::min(box.ymin, ground);
  box.ymax = std::max(box.ymax, ground);
  const double size = std::max({box.xmax - box.xmin, box.ymax - box.ymin, 0.1});
  const double pad = 0.05 * size;
  box.xmin -= pad;
  box.xmax += pad;
  box.ymin -= pad;
  box.ymax += pad;
  return box;
}

// The drawing: the plot area (px) holding the box at equal scale on both axes, and the document.
struct Layout {
  Box box;
  double scale = 1.0;  // px per m
  double x0 = 0.0, y0 = 0.0, pw = 0.0, ph = 0.0;
  double width = 0.0, height = 0.0;
  double px(double x) const { return x0 + (x - box.xmin) * scale; }
  double py(double y) const { return y0 + ph - (y - box.ymin) * scale; }
};

Layout make_layout(const Box& box, double max_width, double max_height, double top) {
  Layout l;
  l.box = box;
  const double bw = box.xmax - box.xmin;
  const double bh = box.ymax - box.ymin;
  const double avail_w = max_width - kLeft - kRight;
  const double avail_h = std::max(40.0, max_height - top - kTopPad - kBottom);
  l.scale = std::min(avail_w / bw, avail_h / bh);
  l.pw = bw * l.scale;
  l.ph = bh * l.scale;
  // The heading is centred on the document: keep the width where the drawing is narrower.
  l.width = max_width;
  l.x0 = kLeft + 0.5 * (avail_w - l.pw);
  l.y0 = top + kTopPad;
  l.height = l.y0 + l.ph + kBottom;
  return l;
}

struct LegendEntry {
  Role role;
  std::string label;
};

double heading_height(const std::string& title, const std::string& subtitle, bool legend) {
  return (title.empty() ? 0.0 : kTitleHeight) + (subtitle.empty() ? 0.0 : kSubtitleHeight) +
         (legend ? kLegendHeight : 0.0);
}

std::vector<LegendEntry> legend_entries(const std::vector<Role>& roles) {
  std::vector<LegendEntry> entries;
  const std::pair<Role, const char*> all[] = {
      {Role::right, "right leg"}, {Role::left, "left leg"}, {Role::trunk, "trunk"}, {Role::other, "other links"}};
  for (const auto& [role, label] : all) {
    if (std::find(roles.begin(), roles.end(), role) != roles.end()) entries.push_back({role, label});
  }
  return entries;
}

// Title, subtitle and the legend row, stacked from the top and centred.
void draw_heading(SvgWriter& svg, const std::string& title, const std::string& subtitle,
                  const std::vector<LegendEntry>& legend, double line_width) {
  const double cx = svg.width() / 2.0;
  double y = 0.0;
  if (!title.empty()) {
    TextStyle text;
    text.size = 14.0;
    text.bold = true;
    text.anchor = "middle";
    svg.text(cx, 21.0, title, text);
    y += kTitleHeight;
  }
  if (!subtitle.empty()) {
    TextStyle text;
    text.size = 11.5;
    text.anchor = "middle";
    text.fill = "#333333";
    svg.text(cx, y + 11.0, subtitle, text);
    y += kSubtitleHeight;
  }
  if (legend.empty()) return;
  constexpr double kSample = 20.0, kGap = 5.0, kSpacing = 14.0, kSize = 11.0;
  double total = 0.0;
  for (const LegendEntry& e : legend) total += kSample + kGap + estimate_text_width(e.label, kSize) + kSpacing;
  double x = cx - (total - kSpacing) / 2.0;
  const double cy = y + kLegendHeight / 2.0;
  TextStyle text;
  text.size = kSize;
  for (const LegendEntry& e : legend) {
    const double width = e.role == Role::trunk ? kTrunkFactor * line_width : line_width;
    svg.line(x, cy, x + kSample, cy, stroke_style(role_color(e.role), width));
    svg.text(x + kSample + kGap, cy + 4.0, e.label, text);
    x += kSample + kGap + estimate_text_width(e.label, kSize) + kSpacing;
  }
}

// Fixed with just enough decimals for `step`.
std::string label_number(double v, double step) {
  return format_fixed(v, std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 9));
}

// The multiples of step within [lo, hi].
std::vector<double> multiples(double step, double lo, double hi) {
  std::vector<double> out;
  const double slack = 1e-9 * step;
  for (double i = std::ceil((lo - slack) / step); i * step <= hi + slack && out.size() < 200; ++i) {
    out.push_back(std::abs(i * step) < slack ? 0.0 : i * step);
  }
  return out;
}

// Grid, ticks and labels in m on the bottom and left edges of the plot area, one step for both axes.
void draw_axes(SvgWriter& svg, const Layout& l) {
  const Box& b = l.box;
  const int target = std::max(2, static_cast<int>(std::max(l.pw, l.ph) / 70.0));
  const double step = nice_axis(0.0, std::max(b.xmax - b.xmin, b.ymax - b.ymin), target).step;
  Style grid;
  grid.stroke = "#eeeeee";
  const Style tick = stroke_style("#666666");
  TextStyle text;
  text.size = 10.0;
  text.fill = "#444444";
  text.anchor = "middle";
  const double bottom = l.y0 + l.ph;
  for (double x : multiples(step, b.xmin, b.xmax)) {
    svg.line(l.px(x), l.y0, l.px(x), bottom, grid);
    svg.line(l.px(x), bottom, l.px(x), bottom + 4.0, tick);
    svg.text(l.px(x), bottom + 15.0, label_number(x, step), text);
  }
  text.anchor = "end";
  for (double y : multiples(step, b.ymin, b.ymax)) {
    svg.line(l.x0, l.py(y), l.x0 + l.pw, l.py(y), grid);
    svg.line(l.x0 - 4.0, l.py(y), l.x0, l.py(y), tick);
    svg.text(l.x0 - 6.0, l.py(y) + 3.5, label_number(y, step), text);
  }
  Style frame = stroke_style("#bbbbbb");
  svg.rect(l.x0, l.y0, l.pw, l.ph, frame);
  TextStyle label;
  label.size = 11.0;
  label.anchor = "middle";
  svg.text(l.x0 + l.pw / 2.0, bottom + 32.0, "x (m)", label);
  label.rotate = -90.0;
  svg.text(l.x0 - 40.0, l.y0 + l.ph / 2.0, "y (m)", label);
}

void draw_ground(SvgWriter& svg, const Layout& l, double ground) {
  const double gy = l.py(ground);
  const double x1 = l.x0 + l.pw;
  Style line;
  line.stroke = "#555555";
  line.stroke_width = 1.5;
  svg.line(l.x0, gy, x1, gy, line);
  Style hatch;
  hatch.stroke = "#999999";
  const double bottom = std::min(gy + 7.0, l.y0 + l.ph);
  for (double x = l.x0 + 7.0 + (bottom - gy); x < x1; x += 12.0) svg.line(x, gy, x - (bottom - gy), bottom, hatch);
}

// A footprint at each step's stance foot, in its leg's colour, labelled with the step's start time
// under the ground (labels thinned out to stay apart).
void draw_footprints(SvgWriter& svg, const Layout& l, const std::vector<Foot>& feet, double ground) {
  constexpr double kSize = 9.0;
  TextStyle text;
  text.size = kSize;
  text.anchor = "middle";
  text.fill = "#444444";
  double last_right = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < feet.size(); ++k) {
    const double x = l.px(feet[k].at.x());
    const double y = l.py(feet[k].at.y());
    Style print = fill_style(role_color(feet[k].role));
    print.opacity = 0.85;
    svg.rect(x - 8.0, y - 2.5, 16.0, 5.0, print);
    const std::string label = format_fixed(feet[k].time, 2) + " s";
    const double w = estimate_text_width(label, kSize);
    if (x - w / 2.0 > last_right + 3.0) {
      svg.text(x, l.py(ground) + 17.0, label, text);
      last_right = x + w / 2.0;
    }
  }
}

// Opens the world frame: m, y up, numbers with 4 decimals (0.1 mm).
void begin_world(SvgWriter& svg, const Layout& l) {
  svg.begin_transform(l.scale, 0.0, 0.0, -l.scale, l.x0 - l.box.xmin * l.scale, l.y0 + l.ph + l.box.ymin * l.scale);
  svg.set_decimals(4);
}

void end_world(SvgWriter& svg) {
  svg.set_decimals(2);
  svg.end_group();
}

void draw_pose(SvgWriter& svg, const Layout& l, const Pose& pose, const std::vector<Role>& roles, double line_width,
               double opacity) {
  svg.begin_group(std::clamp(opacity, 0.0, 1.0));
  const double w = line_width / l.scale;  // m
  // The trunk last: over the legs at the hip.
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t k = 0; k < pose.size(); ++k) {
      if ((roles[k] == Role::trunk) != (pass == 1)) continue;
      const double width = roles[k] == Role::trunk ? kTrunkFactor * w : w;
      svg.polyline({{pose[k][0], pose[k][1]}, {pose[k][2], pose[k][3]}}, stroke_style(role_color(roles[k]), width));
    }
  }
  for (std::size_t k = 0; k < pose.size(); ++k) {
    const Style dot = fill_style(role_color(roles[k]));
    svg.circle(pose[k][0], pose[k][1], 0.9 * w, dot);
    svg.circle(pose[k][2], pose[k][3], 0.9 * w, dot);
  }
  svg.end_group();
}

bool in_range(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

// v with up to `decimals` digits, trailing zeros dropped ("0.25", "1", "-0.0431").
std::string compact(double v, int decimals) {
  std::string s = format_fixed(v, decimals);
  if (s.find('.') == std::string::npos) return s;
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

// The smallest of 1, 2, 5 × 10^e that is at least `raw`.
double nice_step_at_least(double raw) {
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double f : {1.0, 2.0, 5.0}) {
    if (f * magnitude >= raw * (1.0 - 1e-12)) return f * magnitude;
  }
  return 10.0 * magnitude;
}

}  // namespace

void validate_walk_figure_input(const WalkFigureInput& in, const char* caller) {
  const std::string c = caller;
  const std::size_t links = in.link_names.size();
  if (links == 0) throw InvalidArgument(c + ": link_names is empty");
  if (in.trunk < -1 || in.trunk >= static_cast<int>(links)) {
    throw InvalidArgument(c + ": trunk = " + std::to_string(in.trunk) + " is neither -1 nor a link (0.." +
                          std::to_string(links - 1) + ")");
  }
  if (!in.link_sides.empty()) {
    if (in.link_sides.size() != links) {
      throw InvalidArgument(c + ": " + std::to_string(in.link_sides.size()) + " link_sides for " +
                            std::to_string(links) + " links");
    }
    for (std::size_t l = 0; l < links; ++l) {
      const std::string& s = in.link_sides[l];
      if (s != "right" && s != "left" && !s.empty()) {
        throw InvalidArgument(c + ": link_sides[" + std::to_string(l) + "] (" + in.link_names[l] + ") = \"" + s +
                              "\" is not \"right\", \"left\" or \"\"");
      }
    }
  }
  if (in.frames.empty()) throw InvalidArgument(c + ": frames is empty");
  for (std::size_t f = 0; f < in.frames.size(); ++f) {
    const WalkFrame& frame = in.frames[f];
    const std::string where = c + ": frame " + std::to_string(f);
    if (!std::isfinite(frame.time)) throw InvalidArgument(where + ": time is not finite");
    if (f > 0 && !(frame.time > in.frames[f - 1].time)) {
      throw InvalidArgument(where + ": time " + compact(frame.time, 9) + " s is not after frame " +
                            std::to_string(f - 1) + "'s " + compact(in.frames[f - 1].time, 9) + " s");
    }
    if (frame.links.size() != links) {
      throw InvalidArgument(where + " has " + std::to_string(frame.links.size()) + " links, link_names " +
                            std::to_string(links));
    }
    for (std::size_t l = 0; l < links; ++l) {
      for (int k = 0; k < 4; ++k) {
        if (!std::isfinite(frame.links[l][k])) {
          static const char* const kNames[] = {"x_top", "y_top", "x_bottom", "y_bottom"};
          throw InvalidArgument(where + ", link " + std::to_string(l) + " (" + in.link_names[l] + "): " + kNames[k] +
                                " is not finite");
        }
      }
    }
  }
  const double t0 = in.frames.front().time, t1 = in.frames.back().time;
  for (std::size_t k = 0; k < in.step_starts.size(); ++k) {
    const double s = in.step_starts[k];
    const std::string where = c + ": step_starts[" + std::to_string(k) + "]";
    if (!std::isfinite(s) || s < t0 || s > t1) {
      throw InvalidArgument(where + " is not a time within the frames' (" + compact(t0, 9) + " … " + compact(t1, 9) +
                            " s)");
    }
    if (k > 0 && !(s > in.step_starts[k - 1])) throw InvalidArgument(where + " is not after the previous step's start");
  }
  if (!in.step_feet.empty()) {
    if (in.step_feet.size() != in.step_starts.size()) {
      throw InvalidArgument(c + ": " + std::to_string(in.step_feet.size()) + " step_feet for " +
                            std::to_string(in.step_starts.size()) + " step_starts");
    }
    for (std::size_t k = 0; k < in.step_feet.size(); ++k) {
      if (!std::isfinite(in.step_feet[k][0]) || !std::isfinite(in.step_feet[k][1])) {
        throw InvalidArgument(c + ": step_feet[" + std::to_string(k) + "] is not finite");
      }
    }
  }
}

std::string walk_strip_svg(const WalkFigureInput& input, const WalkStripOptions& o) {
  validate_walk_figure_input(input, "walk_strip_svg");
  const bool ok = o.poses >= 1 && in_range(o.pose_interval, 0.0, 1e9) && in_range(o.width, 200.0, 1e5) &&
                  in_range(o.max_height, 150.0, 1e5) && in_range(o.min_opacity, 0.0, 1.0) &&
                  in_range(o.max_opacity, o.min_opacity, 1.0) && in_range(o.line_width, 1e-3, 100.0) &&
                  std::isfinite(o.ground_height);
  if (!ok) {
    throw InvalidArgument(
        "walk_strip_svg: options out of range (poses >= 1; pose_interval >= 0 s; width >= 200 px; "
        "max_height >= 150 px; 0 <= min_opacity <= max_opacity <= 1; line_width > 0; ground_height finite)");
  }
  const double t0 = input.frames.front().time, t1 = input.frames.back().time;
  std::vector<double> times;
  if (o.pose_interval > 0.0) {
    const double count = std::floor((t1 - t0) / o.pose_interval + 1e-9) + 1.0;
    if (count > kMaxPoses) {
      throw InvalidArgument("walk_strip_svg: pose_interval " + compact(o.pose_interval, 9) + " s gives " +
                            compact(count, 0) + " poses, more than " + std::to_string(kMaxPoses));
    }
    for (int i = 0; i < static_cast<int>(count); ++i) times.push_back(t0 + i * o.pose_interval);
  } else {
    if (o.poses > kMaxPoses) {
      throw InvalidArgument("walk_strip_svg: poses = " + std::to_string(o.poses) + " is more than " +
                            std::to_string(kMaxPoses));
    }
    const int n = input.frames.size() == 1 ? 1 : o.poses;
    for (int i = 0; i < n; ++i) times.push_back(n == 1 ? t0 : t0 + (t1 - t0) * i / (n - 1));
  }
  std::vector<Pose> poses;
  for (double t : times) poses.push_back(pose_at(input.frames, t));

  const std::vector<Role> roles = link_roles(input);
  const std::vector<Foot> feet = o.footprints ? step_feet(input, roles) : std::vector<Foot>{};
  const std::vector<LegendEntry> legend = legend_entries(roles);
  std::string subtitle = std::to_string(poses.size()) + (poses.size() == 1 ? " pose" : " poses");
  if (poses.size() > 1) {
    const double every = times[1] - times[0];
    subtitle += " every " + label_number(every, every / 10.0) + " s";
  }
  subtitle += ", " + format_fixed(t0, 2) + " … " + format_fixed(t1, 2) + " s";
  if (!feet.empty()) subtitle += "; footprints: each step's stance foot, at its start";
  const double top = heading_height(input.title, subtitle, !legend.empty());
  const Layout l = make_layout(world_box(poses, feet, o.ground_height), o.width, o.max_height, top);
  SvgWriter svg(l.width, l.height);
  draw_heading(svg, input.title, subtitle, legend, o.line_width);
  draw_axes(svg, l);
  draw_ground(svg, l, o.ground_height);
  draw_footprints(svg, l, feet, o.ground_height);
  begin_world(svg, l);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const double opacity = poses.size() == 1
                               ? o.max_opacity
                               : o.min_opacity + (o.max_opacity - o.min_opacity) * static_cast<double>(i) /
                                                     static_cast<double>(poses.size() - 1);
    draw_pose(svg, l, poses[i], roles, o.line_width, opacity);
  }
  end_world(svg);
  return svg.finish();
}

std::string walk_animation_svg(const WalkFigureInput& input, const WalkAnimationOptions& o) {
  validate_walk_figure_input(input, "walk_animation_svg");
  if (input.frames.size() < 2) {
    throw InvalidArgument("walk_animation_svg: frames has " + std::to_string(input.frames.size()) +
                          " frame; an animation needs at least 2");
  }
  const bool ok = std::isfinite(o.slow_down) && o.slow_down > 0.0 && o.slow_down <= 1000.0 && o.max_key_frames >= 2 &&
                  o.max_key_frames <= 2000 && in_range(o.width, 200.0, 1e5) && in_range(o.max_height, 150.0, 1e5) &&
                  in_range(o.line_width, 1e-3, 100.0) && std::isfinite(o.ground_height) &&
                  in_range(o.time_label_interval, 0.0, 1e9);
  if (!ok) {
    throw InvalidArgument(
        "walk_animation_svg: options out of range (0 < slow_down <= 1000; max_key_frames in 2..2000; width >= 200 "
        "px; max_height >= 150 px; line_width > 0; ground_height finite; time_label_interval >= 0 s)");
  }
  const double t0 = input.frames.front().time, t1 = input.frames.back().time;
  const double span = t1 - t0;
  const double duration = span * o.slow_down;
  if (!(duration >= 1e-3)) {
    throw InvalidArgument("walk_animation_svg: the animation would last " + compact(duration, 9) +
                          " s, less than 1 ms (the frames' span times slow_down)");
  }
  // Key frames at even instants; the key times with 5 decimals stay increasing for up to 2000.
  const std::size_t keys = std::clamp<std::size_t>(input.frames.size(), 2, static_cast<std::size_t>(o.max_key_frames));
  std::string key_times;
  std::vector<Pose> key_poses;
  for (std::size_t j = 0; j < keys; ++j) {
    const double fraction = static_cast<double>(j) / static_cast<double>(keys - 1);
    if (j > 0) key_times += ';';
    key_times += j == 0 ? "0" : j + 1 == keys ? "1" : compact(fraction, 5);
    key_poses.push_back(pose_at(input.frames, j + 1 == keys ? t1 : t0 + span * fraction));
  }

  const std::vector<Role> roles = link_roles(input);
  const std::vector<Foot> feet = o.footprints ? step_feet(input, roles) : std::vector<Foot>{};
  const std::vector<LegendEntry> legend = legend_entries(roles);
  std::string subtitle = o.slow_down == 1.0  ? "real time"
                         : o.slow_down > 1.0 ? compact(o.slow_down, 3) + "× slower than real time"
                                             : compact(1.0 / o.slow_down, 3) + "× faster than real time";
  subtitle += ": " + format_fixed(span, 2) + " s";
  if (!input.step_starts.empty()) {
    subtitle += ", " + std::to_string(input.step_starts.size()) + (input.step_starts.size() == 1 ? " step" : " steps");
  }
  const double top = heading_height(input.title, subtitle, !legend.empty()) + (o.time_label ? kTimeRowHeight : 0.0);
  const Layout l = make_layout(world_box(key_poses, feet, o.ground_height), o.width, o.max_height, top);
  SvgWriter svg(l.width, l.height);
  draw_heading(svg, input.title, subtitle, legend, o.line_width);
  draw_axes(svg, l);
  draw_ground(svg, l, o.ground_height);
  draw_footprints(svg, l, feet, o.ground_height);

  if (o.time_label) {
    // One label per interval, each visible during its own (discrete visibility), and a bar growing
    // from the start to the end of the walk.
    const double step = o.time_label_interval > 0.0 ? o.time_label_interval : nice_step_at_least(span / 50.0);
    std::vector<double> starts;
    for (int i = 0;; ++i) {
      const double s = t0 + i * step;
      if (i > 0 && s > t1 - 1e-4 * span) break;
      if (static_cast<int>(starts.size()) == kMaxTimeLabels) {
        throw InvalidArgument("walk_animation_svg: time_label_interval " + compact(step, 9) + " s gives more than " +
                              std::to_string(kMaxTimeLabels) + " labels");
      }
      starts.push_back(s);
    }
    const double y = top - kTimeRowHeight / 2.0 + 4.0;
    TextStyle text;
    text.size = 12.0;
    text.hidden = true;
    for (std::size_t i = 0; i < starts.size(); ++i) {
      std::string label = "t = " + label_number(starts[i], step) + " s";
      const auto step_index = std::upper_bound(input.step_starts.begin(), input.step_starts.end(),
                                               starts[i] + 1e-9 * std::max(1.0, std::abs(starts[i]))) -
                              input.step_starts.begin();
      if (step_index > 0) label += " · step " + std::to_string(step_index);
      const std::string from = compact((starts[i] - t0) / span, 5);
      Animation show;
      show.attribute = "visibility";
      show.duration = duration;
      show.discrete = true;
      if (starts.size() == 1) {
        show.values = "visible;visible";
        show.key_times = "0;1";
      } else if (i == 0) {
        show.values = "visible;hidden;hidden";
        show.key_times = "0;" + compact((starts[1] - t0) / span, 5) + ";1";
      } else if (i + 1 == starts.size()) {
        show.values = "hidden;visible;visible";
        show.key_times = "0;" + from + ";1";
      } else {
        show.values = "hidden;visible;hidden;hidden";
        show.key_times = "0;" + from + ";" + compact((starts[i + 1] - t0) / span, 5) + ";1";
      }
      svg.text(l.x0, y, label, text, {show});
    }
    const double bar0 = l.x0 + std::min(190.0, 0.4 * l.pw), bar1 = l.x0 + l.pw;
    Style track = stroke_style("#e3e3e3", 4.0);
    svg.line(bar0, y - 4.0, bar1, y - 4.0, track);
    Animation grow;
    grow.attribute = "x2";
    grow.values = format_fixed(bar0) + ";" + format_fixed(bar1);
    grow.key_times = "0;1";
    grow.duration = duration;
    svg.line(bar0, y - 4.0, bar0, y - 4.0, stroke_style("#555555", 4.0), {grow});
  }

  begin_world(svg, l);
  const double w = o.line_width / l.scale;  // m
  for (std::size_t k = 0; k < roles.size(); ++k) {
    static const char* const kAttributes[] = {"x1", "y1", "x2", "y2"};
    std::vector<Animation> animations;
    for (int c = 0; c < 4; ++c) {
      Animation a;
      a.attribute = kAttributes[c];
      a.key_times = key_times;
      a.duration = duration;
      a.values.reserve(keys * 8);
      for (std::size_t j = 0; j < keys; ++j) {
        if (j > 0) a.values += ';';
        a.values += compact(key_poses[j][k][c], 4);
      }
      animations.push_back(std::move(a));
    }
    const Pose& first = key_poses.front();
    svg.line(first[k][0], first[k][1], first[k][2], first[k][3],
             stroke_style(role_color(roles[k]), roles[k] == Role::trunk ? kTrunkFactor * w : w), animations);
  }
  end_world(svg);
  return svg.finish();
}

}  // namespace bipedlqr::plot
