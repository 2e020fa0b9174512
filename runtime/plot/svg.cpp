#include "runtime/plot/svg.h"

#include <charconv>
#include <cmath>
#include <string>
#include <utility>

#include "runtime/common/error.h"

namespace bipedlqr::plot {

namespace {

std::string Attr(const char* name, std::string_view value) {
  return std::string(" ") + name + "=\"" + EscapeXml(value) + "\"";
}

std::string Attr(const char* name, double value) {
  return std::string(" ") + name + "=\"" + FormatNumber(value) + "\"";
}

std::string StyleAttrs(const Style& style) {
  std::string s = Attr("stroke", style.stroke) + Attr("fill", style.fill);
  if (style.stroke != "none") s += Attr("stroke-width", style.stroke_width);
  if (style.opacity != 1.0) s += " opacity=\"" + FormatNumber(style.opacity, 3) + "\"";
  if (!style.dasharray.empty()) s += Attr("stroke-dasharray", style.dasharray);
  return s;
}

}  // namespace

std::string EscapeXml(std::string_view text) {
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

std::string FormatNumber(double value, int decimals) {
  if (!std::isfinite(value)) throw InvalidArgument("FormatNumber: value is not finite");
  if (decimals < 0 || decimals > 9) {
    throw InvalidArgument("FormatNumber: decimals = " + std::to_string(decimals) +
                          " must be in 0..9");
  }
  char buffer[400];
  const auto result =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, decimals);
  std::string s(buffer, result.ptr);
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

Style Stroke(std::string color, double width) {
  Style style;
  style.stroke = std::move(color);
  style.stroke_width = width;
  return style;
}

Style Fill(std::string color) {
  Style style;
  style.fill = std::move(color);
  return style;
}

SvgWriter::SvgWriter(double width, double height) : width_(width), height_(height) {
  if (!std::isfinite(width) || !std::isfinite(height) || width <= 0.0 || height <= 0.0) {
    throw InvalidArgument("SvgWriter: width and height must be finite and > 0");
  }
}

void SvgWriter::Rect(double x, double y, double w, double h, const Style& style) {
  body_ += "<rect" + Attr("x", x) + Attr("y", y) + Attr("width", w) + Attr("height", h) +
           StyleAttrs(style) + "/>\n";
}

void SvgWriter::Line(double x1, double y1, double x2, double y2, const Style& style) {
  body_ += "<line" + Attr("x1", x1) + Attr("y1", y1) + Attr("x2", x2) + Attr("y2", y2) +
           StyleAttrs(style) + "/>\n";
}

void SvgWriter::Polyline(const std::vector<Eigen::Vector2d>& points, const Style& style) {
  if (points.size() < 2) return;
  std::string list;
  list.reserve(points.size() * 16);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i > 0) list += ' ';
    list += FormatNumber(points[i].x());
    list += ',';
    list += FormatNumber(points[i].y());
  }
  body_ += "<polyline points=\"" + list + "\"" + StyleAttrs(style) +
           " stroke-linejoin=\"round\" stroke-linecap=\"round\"/>\n";
}

void SvgWriter::Circle(double cx, double cy, double r, const Style& style) {
  body_ += "<circle" + Attr("cx", cx) + Attr("cy", cy) + Attr("r", r) + StyleAttrs(style) + "/>\n";
}

void SvgWriter::Text(double x, double y, std::string_view text, const TextStyle& style) {
  body_ += "<text" + Attr("x", x) + Attr("y", y) + Attr("font-size", style.size) +
           Attr("text-anchor", style.anchor) + Attr("fill", style.fill);
  if (style.bold) body_ += " font-weight=\"bold\"";
  if (style.rotate != 0.0) {
    body_ += " transform=\"rotate(" + FormatNumber(style.rotate) + " " + FormatNumber(x) + " " +
             FormatNumber(y) + ")\"";
  }
  body_ += ">" + EscapeXml(text) + "</text>\n";
}

std::string SvgWriter::ClipRect(double x, double y, double w, double h) {
  const std::string id = "clip" + std::to_string(++clip_count_);
  defs_ += "<clipPath id=\"" + id + "\"><rect" + Attr("x", x) + Attr("y", y) + Attr("width", w) +
           Attr("height", h) + "/></clipPath>\n";
  return id;
}

void SvgWriter::BeginGroup(double opacity, std::string_view clip_id) {
  if (!std::isfinite(opacity) || opacity < 0.0 || opacity > 1.0) {
    throw InvalidArgument("SvgWriter::BeginGroup: opacity must be in [0, 1]");
  }
  body_ += "<g";
  if (opacity != 1.0) body_ += " opacity=\"" + FormatNumber(opacity, 3) + "\"";
  if (!clip_id.empty()) body_ += " clip-path=\"url(#" + EscapeXml(clip_id) + ")\"";
  body_ += ">\n";
  ++open_groups_;
}

void SvgWriter::EndGroup() {
  if (open_groups_ == 0) throw InvalidArgument("SvgWriter::EndGroup: no open group");
  body_ += "</g>\n";
  --open_groups_;
}

std::string SvgWriter::Finish() const {
  if (open_groups_ != 0) {
    throw InvalidArgument("SvgWriter::Finish: " + std::to_string(open_groups_) +
                          " group(s) still open");
  }
  std::string doc = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  doc += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\"" + Attr("width", width_) +
         Attr("height", height_) + " viewBox=\"0 0 " + FormatNumber(width_) + " " +
         FormatNumber(height_) + "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n";
  if (!defs_.empty()) doc += "<defs>\n" + defs_ + "</defs>\n";
  doc += "<rect x=\"0\" y=\"0\"" + Attr("width", width_) + Attr("height", height_) +
         " fill=\"#ffffff\"/>\n";
  doc += body_;
  doc += "</svg>\n";
  return doc;
}

}  // namespace bipedlqr::plot
