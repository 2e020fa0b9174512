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

std::string attr(const char* name, double value) {
  return std::string(" ") + name + "=\"" + format_fixed(value) + "\"";
}

std::string style_attrs(const Style& style) {
  std::string s = attr("stroke", style.stroke) + attr("fill", style.fill);
  if (style.stroke != "none") s += attr("stroke-width", style.stroke_width);
  if (style.opacity != 1.0) s += " opacity=\"" + format_fixed(style.opacity, 3) + "\"";
  if (!style.dasharray.empty()) s += attr("stroke-dasharray", style.dasharray);
  return s;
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
  body_ += "<rect" + attr("x", x) + attr("y", y) + attr("width", w) + attr("height", h) + style_attrs(style) + "/>\n";
}

void SvgWriter::line(double x1, double y1, double x2, double y2, const Style& style) {
  body_ += "<line" + attr("x1", x1) + attr("y1", y1) + attr("x2", x2) + attr("y2", y2) + style_attrs(style) + "/>\n";
}

void SvgWriter::polyline(const std::vector<Eigen::Vector2d>& points, const Style& style) {
  if (points.size() < 2) return;
  std::string list;
  list.reserve(points.size() * 16);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i > 0) list += ' ';
    list += format_fixed(points[i].x());
    list += ',';
    list += format_fixed(points[i].y());
  }
  body_ += "<polyline points=\"" + list + "\"" + style_attrs(style) +
           " stroke-linejoin=\"round\" stroke-linecap=\"round\"/>\n";
}

void SvgWriter::circle(double cx, double cy, double r, const Style& style) {
  body_ += "<circle" + attr("cx", cx) + attr("cy", cy) + attr("r", r) + style_attrs(style) + "/>\n";
}

void SvgWriter::text(double x, double y, std::string_view text, const TextStyle& style) {
  body_ += "<text" + attr("x", x) + attr("y", y) + attr("font-size", style.size) + attr("text-anchor", style.anchor) +
           attr("fill", style.fill);
  if (style.bold) body_ += " font-weight=\"bold\"";
  if (style.rotate != 0.0) {
    body_ +=
        " transform=\"rotate(" + format_fixed(style.rotate) + " " + format_fixed(x) + " " + format_fixed(y) + ")\"";
  }
  body_ += ">" + escape_xml(text) + "</text>\n";
}

std::string SvgWriter::clip_rect(double x, double y, double w, double h) {
  const std::string id = "clip" + std::to_string(++clip_count_);
  defs_ += "<clipPath id=\"" + id + "\"><rect" + attr("x", x) + attr("y", y) + attr("width", w) + attr("height", h) +
           "/></clipPath>\n";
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
  doc += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\"" + attr("width", width_) + attr("height", height_) +
         " viewBox=\"0 0 " + format_fixed(width_) + " " + format_fixed(height_) +
         "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n";
  if (!defs_.empty()) doc += "<defs>\n" + defs_ + "</defs>\n";
  doc += "<rect x=\"0\" y=\"0\"" + attr("width", width_) + attr("height", height_) + " fill=\"#ffffff\"/>\n";
  doc += body_;
  doc += "</svg>\n";
  return doc;
}

}  // namespace bipedlqr::plot
