// A minimal SVG 1.1 writer: no plotting dependency, valid XML (text and attributes escaped) and
// deterministic output (fixed-point numbers, locale-independent, no timestamps).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace bipedlqr::plot {

/// Escapes & < > " ' as XML entities, and drops the control characters XML 1.0 forbids
/// (all below U+0020 except tab, newline and carriage return). UTF-8 passes through.
std::string escape_xml(std::string_view text);

/// `value` in fixed notation with `decimals` digits (0…9) after the point, '.' as separator
/// whatever the locale, and "-0.00" written "0.00". Throws InvalidArgument if value is not finite
/// or decimals is out of range.
std::string format_fixed(double value, int decimals = 2);

/// The advance width in px of `text` at font size `size` px, estimated at 0.6 em per code point
/// (DejaVu Sans averages a little less): for sizing legend boxes and label backgrounds without a
/// font engine.
double estimate_text_width(std::string_view text, double size);

/// Presentation of a shape; colors are SVG color strings ("#1f77b4", "none").
struct Style {
  std::string stroke = "none";
  double stroke_width = 1.0;
  std::string fill = "none";
  double opacity = 1.0;
  std::string dasharray;  ///< e.g. "4 3"; empty: solid
};

/// A stroke-only style and a fill-only style.
Style stroke_style(std::string color, double width = 1.0);
Style fill_style(std::string color);

struct TextStyle {
  double size = 12.0;            ///< px
  std::string anchor = "start";  ///< start | middle | end
  std::string fill = "#222222";
  double rotate = 0.0;  ///< degrees about (x, y)
  bool bold = false;
  bool hidden = false;  ///< visibility="hidden" (e.g. shown at times by an Animation of "visibility")
};

/// A SMIL <animate> of one attribute of the element it is attached to (SvgWriter::line, text):
/// `values` at the fractions `key_times` of `duration`, repeated indefinitely. Plays in browsers
/// with no script; renderers without SMIL (rsvg-convert) draw the element's static attributes.
struct Animation {
  std::string attribute;  ///< e.g. "x1", "visibility"
  std::string values;     ///< "v0;v1;…", as many as key_times, written escaped
  std::string key_times;  ///< "0;…;1", increasing fractions of duration
  double duration = 1.0;  ///< s, finite and > 0
  bool discrete = false;  ///< calcMode="discrete" (each value held until the next key time), else linear
};

/// Builds one SVG document in px, origin top-left, y down. Numbers are written with 2 decimals
/// (set_decimals changes that for the shapes that follow, e.g. inside a begin_transform group in m).
class SvgWriter {
 public:
  /// Throws InvalidArgument unless width and height are finite and > 0.
  SvgWriter(double width, double height);

  double width() const { return width_; }
  double height() const { return height_; }

  void rect(double x, double y, double w, double h, const Style& style);
  void line(double x1, double y1, double x2, double y2, const Style& style);
  /// Draws nothing for fewer than 2 points.
  void polyline(const std::vector<Eigen::Vector2d>& points, const Style& style);
  void circle(double cx, double cy, double r, const Style& style);
  void text(double x, double y, std::string_view text, const TextStyle& style = {});
  /// A line or text with SMIL animations as children (in order), and round line caps for the line.
  /// Throws InvalidArgument if an animation has no attribute, a duration that is not finite and
  /// > 0, key times that do not start at 0 and end at 1, or not one value per key time.
  void line(double x1, double y1, double x2, double y2, const Style& style, const std::vector<Animation>& animations);
  void text(double x, double y, std::string_view text, const TextStyle& style,
            const std::vector<Animation>& animations);

  /// Defines a rectangular clip path and returns its id ("clip1", "clip2", … in call order).
  std::string clip_rect(double x, double y, double w, double h);
  /// Opens a <g>; `opacity` in [0, 1]; `clip_id` from clip_rect or empty.
  void begin_group(double opacity = 1.0, std::string_view clip_id = {});
  /// Opens a <g transform="matrix(a b c d e f)">: a point (x, y) inside is drawn at
  /// (a x + c y + e, b x + d y + f) px, e.g. a world frame in m with y up. Closed by end_group.
  /// Throws InvalidArgument unless all six are finite. Written with 6 decimals.
  void begin_transform(double a, double b, double c, double d, double e, double f);
  void end_group();

  /// The digits after the point (0…9) of the coordinates, sizes and stroke widths of the shapes
  /// that follow; 2 by default. Throws InvalidArgument out of range.
  void set_decimals(int decimals);
  int decimals() const { return decimals_; }

  /// The complete document. Throws InvalidArgument if a group is still open.
  std::string finish() const;

 private:
  double width_;
  double height_;
  int open_groups_ = 0;
  int clip_count_ = 0;
  int decimals_ = 2;
  std::string defs_;
  std::string body_;
};

}  // namespace bipedlqr::plot
