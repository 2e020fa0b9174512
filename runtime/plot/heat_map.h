// A heat map: a grid of cells, each a value in [0, 1] (a rate) or missing, with row and column labels
// and a colour bar. Deterministic SVG (runtime/plot/svg.h).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace bipedlqr::plot {

struct HeatMap {
  std::string title;
  std::string x_label, y_label;
  std::vector<std::string> columns;  ///< column labels, left to right
  std::vector<std::string> rows;     ///< row labels, top to bottom
  /// rows × columns values in [0, 1]; unset: no data (drawn grey, "–").
  std::vector<std::vector<std::optional<double>>> values;
  /// Optional text per cell (e.g. "3/4"); empty: the value as a percentage.
  std::vector<std::vector<std::string>> cell_text;
};

/// The SVG document. Throws InvalidArgument if the grid's sizes do not match the labels, it is
/// empty, or a value lies outside [0, 1] or is not finite.
std::string heat_map_svg(const HeatMap& map);

}  // namespace bipedlqr::plot
