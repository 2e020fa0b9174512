#include "runtime/plot/heat_map.h"

#include <algorithm>
#include <cmath>

#include "runtime/common/error.h"
#include "runtime/plot/svg.h"

namespace bipedlqr::plot {

namespace {

// Red (0) through yellow to green (1).
std::string rate_color(double v) {
  const double r = v < 0.5 ? 1.0 : 2.0 * (1.0 - v), g = v < 0.5 ? 2.0 * v : 1.0;
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", static_cast<int>(std::lround(40 + 200 * r)),
                static_cast<int>(std::lround(40 + 170 * g)), 60);
  return buf;
}

}  // namespace

std::string heat_map_svg(const HeatMap& m) {
  const std::size_t R = m.rows.size(), C = m.columns.size();
  if (R == 0 || C == 0) throw InvalidArgument("heat_map_svg: no rows or no columns");
  if (m.values.size() != R ||
      std::any_of(m.values.begin(), m.values.end(), [&](const auto& r) { return r.size() != C; }))
    throw InvalidArgument("heat_map_svg: the values must be " + std::to_string(R) + " rows of " + std::to_string(C));
  if (!m.cell_text.empty() && (m.cell_text.size() != R || std::any_of(m.cell_text.begin(), m.cell_text.end(),
                                                                      [&](const auto& r) { return r.size() != C; })))
    throw InvalidArgument("heat_map_svg: the cell texts must match the values");
  for (const auto& row : m.values)
    for (const auto& v : row)
      if (v && !(std::isfinite(*v) && *v >= 0 && *v <= 1))
        throw InvalidArgument("heat_map_svg: a value outside [0, 1]");
  double label_w = 0;
  for (const std::string& r : m.rows) label_w = std::max(label_w, estimate_text_width(r, 12));
  const double left = 30 + label_w, top = 50, cell_w = 64, cell_h = 32, bar = 40;
  const double width = left + C * cell_w + 30 + bar + 20, height = top + R * cell_h + 60;
  SvgWriter w(width, height);
  w.rect(0, 0, width, height, fill_style("#ffffff"));
  TextStyle title;
  title.size = 14, title.bold = true;
  w.text(10, 22, m.title, title);
  TextStyle cell;
  cell.anchor = "middle", cell.size = 11;
  for (std::size_t r = 0; r < R; ++r) {
    TextStyle row;
    row.anchor = "end";
    w.text(left - 6, top + (static_cast<double>(r) + 0.6) * cell_h, m.rows[r], row);
    for (std::size_t c = 0; c < C; ++c) {
      const double x = left + static_cast<double>(c) * cell_w, y = top + static_cast<double>(r) * cell_h;
      const auto& v = m.values[r][c];
      Style s = fill_style(v ? rate_color(*v) : "#d0d0d0");
      s.stroke = "#ffffff";
      w.rect(x, y, cell_w, cell_h, s);
      std::string text = !m.cell_text.empty() ? m.cell_text[r][c] : std::string();
      if (text.empty()) text = v ? format_fixed(100 * *v, 0) + "%" : "–";
      w.text(x + cell_w / 2, y + cell_h * 0.62, text, cell);
    }
  }
  for (std::size_t c = 0; c < C; ++c) {
    TextStyle col;
    col.anchor = "middle", col.size = 10;
    w.text(left + (static_cast<double>(c) + 0.5) * cell_w, top + R * cell_h + 16, m.columns[c], col);
  }
  TextStyle axis;
  axis.anchor = "middle";
  w.text(left + C * cell_w / 2, top + R * cell_h + 40, m.x_label, axis);
  TextStyle yl;
  yl.anchor = "middle", yl.rotate = -90;
  w.text(14, top + R * cell_h / 2, m.y_label, yl);
  // The colour bar: 0 at the bottom, 1 at the top.
  const double bx = left + C * cell_w + 30, bh = R * cell_h;
  for (int i = 0; i < 20; ++i)
    w.rect(bx, top + bh * (19 - i) / 20.0, 16, bh / 20.0 + 0.5, fill_style(rate_color((i + 0.5) / 20.0)));
  TextStyle tick;
  tick.size = 10;
  w.text(bx + 20, top + 8, "100%", tick);
  w.text(bx + 20, top + bh, "0%", tick);
  return w.finish();
}

}  // namespace bipedlqr::plot
