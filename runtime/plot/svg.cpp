#include "runtime/plot/svg.h"

#include <charconv>
#include <cmath>
#include <string>
#include <utility>

#include "runtime/common/error.h"

namespace bipedlqr::plot {

namespace {

std::string attr(const char* name, std::string_view value) {
  return std::string(" ") + name + "=\"" + escape_xml(value) + "\"";
}

std::string attr(const char* name, double value, int decimals) {
  return std::string(" ") + name + "=\"" + format_fixed(value, decimals) + "\"";
}

std::string style_attrs(const Style& style, int decimals) {
  std::string s = attr("stroke", style.stroke) + attr("fill", style.fill);
  if (style.stroke != "none") s += attr("stroke-width", style.stroke_width, decimals);
  if (style.opacity != 1.0) s += " opacity=\"" + format_fixed(style.opacity, 3) + "\"";
  if (!style.dasharray.empty()) s += attr("stroke-dasharray", style.dasharray);
  return s;
}

std::size_t count_items(std::string_view list) {
  if (list.empty()) return 0;
  std::size_t n = 1;
  for (char c : list) n += c == ';';
  return n;
}

// The <animate> children of an element, checked.
std::string animation_elements(const std::vector<Animation>& animations, const char* caller) {
  std::string out;
  for (std::size_t i = 0; i < animations.size(); ++i) {
    const Animation& a = animations[i];
    const std::string where = std::string(caller) + ": animation " + std::to_string(i) + " (" + a.attribute + ")";
    if (a.attribute.empty()) throw InvalidArgument(where + ": attribute is empty");
    if (!std::isfinite(a.duration) || a.duration <= 0.0) {
      throw InvalidArgument(where + ": duration must be finite and > 0 s");
    }
    const std::string_view times = a.key_times;
    const std::size_t last = times.rfind(';');
    if (last == std::string_view::npos || times.substr(0, times.find(';')) != "0" || times.substr(last + 1) != "1") {
      throw InvalidArgument(where + ": key_times must start at 0 and end at 1");
    }
    if (count_items(a.values) != count_items(a.key_times)) {
      throw InvalidArgument(where + ": " + std::to_string(count_items(a.values)) + " values for " +
                            std::to_string(count_items(a.key_times)) + " key times");
    }
    out += "<animate" + attr("attributeName", a.attribute) + attr("values", a.values) + attr("keyTimes", a.key_times) +
           " dur=\"" + format_fixed(a.duration, 3) + "s\" repeatCount=\"indefinite\"" +
           attr("calcMode", a.discrete ? "discrete" : "linear") + "/>\n";
  }
  return out;
}

}  // namespace

std::string escape_xml(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        if (static_cast<unsigned char>(c) >= 0x20 || c == '\t' || c == '\n' || c == '\r') {
          out += c;
        }
    }
  }
  return out;
}

std::string format_fixed(double value, int decimals) {
  if (!std::isfinite(value)) throw InvalidArgument("format_fixed: value is not finite");
  if (decimals < 0 || decimals > 9) {
    throw InvalidArgument("format_fixed: decimals = " + std::to_string(decimals) + " must be in 0..9");
  }
  char buffer[400];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, decimals);
  std::string s(buffer, result.ptr);
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

double estimate_text_width(std::string_view text, double size) {
  std::size_t code_points = 0;
  for (char c : text) code_points += (static_cast<unsigned char>(c) & 0xC0) != 0x80;  // not a continuation byte
  return 0.6 * size * static_cast<double>(code_points);
}

Style stroke_style(std::string color, double width) {
  Style style;
  style.stroke = std::move(color);
  style.stroke_width = width;
  return style;
}

Style fill_style(std::string color) {
  Style style;
  style.fill = std::move(color);
  return style;
}

SvgWriter::SvgWriter(double width, double height) : width_(width), height_(height) {
  if (!std::isfinite(width) || !std::isfinite(height) || width <= 0.0 || height <= 0.0) {
    throw InvalidArgument("SvgWriter: width and height must be finite and > 0");
  }
}

void SvgWriter::rect(double x, double y, double w, double h, const Style& style) {
  const int d = decimals_;
  body_ += "<rect" + attr("x", x, d) + attr("y", y, d) + attr("width", w, d) + attr("height", h, d) +
           style_attrs(style, d) + "/>\n";
}

void SvgWriter::line(double x1, double y1, double x2, double y2, const Style& style) {
  const int d = decimals_;
  body_ += "<line" + attr("x1", x1, d) + attr("y1", y1, d) + attr("x2", x2, d) + attr("y2", y2, d) +
           style_attrs(style, d) + "/>\n";
}

void SvgWriter::line(double x1, double y1, double x2, double y2, const Style& style,
                     const std::vector<Animation>& animations) {
  const int d = decimals_;
  const std::string children = animation_elements(animations, "SvgWriter::line");
  body_ += "<line" + attr("x1", x1, d) + attr("y1", y1, d) + attr("x2", x2, d) + attr("y2", y2, d) +
           style_attrs(style, d) + " stroke-linecap=\"round\">\n" + children + "</line>\n";
}

void SvgWriter::polyline(const std::vector<Eigen::Vector2d>& points, const Style& style) {
  if (points.size() < 2) return;
  std::string list;
  list.reserve(points.size() * 16);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i > 0) list += ' ';
    list += format_fixed(points[i].x(), decimals_);
    list += ',';
    list += format_fixed(points[i].y(), decimals_);
  }
  body_ += "<polyline points=\"" + list + "\"" + style_attrs(style, decimals_) +
           " stroke-linejoin=\"round\" stroke-linecap=\"round\"/>\n";
}

void SvgWriter::circle(double cx, double cy, double r, const Style& style) {
  const int d = decimals_;
  body_ += "<circle" + attr("cx", cx, d) + attr("cy", cy, d) + attr("r", r, d) + style_attrs(style, d) + "/>\n";
}

namespace {

std::string text_open(double x, double y, const TextStyle& style, int d) {
  std::string s = "<text" + attr("x", x, d) + attr("y", y, d) + attr("font-size", style.size, d) +
                  attr("text-anchor", style.anchor) + attr("fill", style.fill);
  if (style.bold) s += " font-weight=\"bold\"";
  if (style.hidden) s += " visibility=\"hidden\"";
  if (style.rotate != 0.0) {
    s += " transform=\"rotate(" + format_fixed(style.rotate, d) + " " + format_fixed(x, d) + " " + format_fixed(y, d) +
         ")\"";
  }
  return s + ">";
}

}  // namespace

void SvgWriter::text(double x, double y, std::string_view text, const TextStyle& style) {
  body_ += text_open(x, y, style, decimals_) + escape_xml(text) + "</text>\n";
}

void SvgWriter::text(double x, double y, std::string_view text, const TextStyle& style,
                     const std::vector<Animation>& animations) {
  const std::string children = animation_elements(animations, "SvgWriter::text");
  body_ += text_open(x, y, style, decimals_) + escape_xml(text) + children + "</text>\n";
}

std::string SvgWriter::clip_rect(double x, double y, double w, double h) {
  const std::string id = "clip" + std::to_string(++clip_count_);
  const int d = decimals_;
  defs_ += "<clipPath id=\"" + id + "\"><rect" + attr("x", x, d) + attr("y", y, d) + attr("width", w, d) +
           attr("height", h, d) + "/></clipPath>\n";
  return id;
}

void SvgWriter::begin_group(double opacity, std::string_view clip_id) {
  if (!std::isfinite(opacity) || opacity < 0.0 || opacity > 1.0) {
    throw InvalidArgument("SvgWriter::begin_group: opacity must be in [0, 1]");
  }
  body_ += "<g";
  if (opacity != 1.0) body_ += " opacity=\"" + format_fixed(opacity, 3) + "\"";
  if (!clip_id.empty()) body_ += " clip-path=\"url(#" + escape_xml(clip_id) + ")\"";
  body_ += ">\n";
  ++open_groups_;
}

void SvgWriter::begin_transform(double a, double b, double c, double d, double e, double f) {
  for (double v : {a, b, c, d, e, f}) {
    if (!std::isfinite(v)) throw InvalidArgument("SvgWriter::begin_transform: the matrix must be finite");
  }
  body_ += "<g transform=\"matrix(";
  bool first = true;
  for (double v : {a, b, c, d, e, f}) {
    if (!first) body_ += ' ';
    body_ += format_fixed(v, 6);
    first = false;
  }
  body_ += ")\">\n";
  ++open_groups_;
}

void SvgWriter::set_decimals(int decimals) {
  if (decimals < 0 || decimals > 9) {
    throw InvalidArgument("SvgWriter::set_decimals: decimals = " + std::to_string(decimals) + " must be in 0..9");
  }
  decimals_ = decimals;
}

void SvgWriter::end_group() {
  if (open_groups_ == 0) throw InvalidArgument("SvgWriter::end_group: no open group");
  body_ += "</g>\n";
  --open_groups_;
}

std::string SvgWriter::finish() const {
  if (open_groups_ != 0) {
    throw InvalidArgument("SvgWriter::finish: " + std::to_string(open_groups_) + " group(s) still open");
  }
  std::string doc = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  doc += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\"" + attr("width", width_, 2) +
         attr("height", height_, 2) + " viewBox=\"0 0 " + format_fixed(width_) + " " + format_fixed(height_) +
         "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n";
  if (!defs_.empty()) doc += "<defs>\n" + defs_ + "</defs>\n";
  doc += "<rect x=\"0\" y=\"0\"" + attr("width", width_, 2) + attr("height", height_, 2) + " fill=\"#ffffff\"/>\n";
  doc += body_;
  doc += "</svg>\n";
  return doc;
}

}  // namespace bipedlqr::plot
