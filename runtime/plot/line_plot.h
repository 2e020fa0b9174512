// Line plots of series over time as SVG: a grid of panels with axes, ticks, labels and legends —
// for the per-joint position and velocity errors of a run (like Leines 2010, Fig. 23–25).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace bipedlqr::plot {

/// A glyph drawn at every point of a series.
enum class PointMarker { none, dot, cross, square };

/// One curve. x and y have the same size; a point with a non-finite coordinate is not drawn and
/// breaks the line there (a failed run's last samples).
struct Series {
  std::string label;  ///< legend text; empty: not in the legend
  Eigen::VectorXd x;
  Eigen::VectorXd y;
  std::string color;  ///< SVG color; empty: series_color(index in the panel)
  bool dashed = false;
  bool line = true;                        ///< join the points (false: the markers only)
  PointMarker marker = PointMarker::none;  ///< at every finite point
  /// false: the y axis is made from the other series (outliers that would flatten them, e.g. a
  /// penalty), and this one's points beyond it are drawn in a band above (or below) the axis,
  /// labelled Panel::off_scale_label. When the series that set the range have no finite point, all do.
  bool sets_range = true;
};

/// Where a panel's legend goes; best_fit: the corner (in this order on a tie) over the fewest
/// drawn points and line pixels.
enum class LegendCorner { top_right, top_left, bottom_right, bottom_left, best_fit };

/// An event at x (a fault, a failure): a vertical line across the panel, its label at the bottom
/// of the plot area on a light background, beside the line (right of it, or left of it in the
/// panel's right third). Successive labels of a panel stack upwards so that close events stay legible.
struct Marker {
  double x = 0;
  std::string label;              ///< empty: the line only
  std::string color = "#444444";  ///< SVG color of the line and its label
  bool dashed = true;
};

struct Panel {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;
  bool legend = true;  ///< drawn when at least one series has a label
  LegendCorner legend_at = LegendCorner::top_right;
  std::string off_scale_label = "off scale";  ///< beside the band of off-scale points (Series::sets_range)
  /// Drawn over the series. They do not widen the x axis: a marker outside it is not drawn.
  std::vector<Marker> markers;
  /// The x axis' ends (e.g. 0 … t_f for a run that stopped early); default: the data's. Taken
  /// together when both are finite and x_min < x_max.
  std::optional<double> x_min, x_max;
};

struct FigureOptions {
  std::string title;            ///< above the grid; empty: none
  std::string subtitle;         ///< a second heading line under the title (regular weight); empty: none
  int columns = 2;              ///< panels per row, ≥ 1
  double panel_width = 380.0;   ///< px, ≥ 120
  double panel_height = 230.0;  ///< px, ≥ 100
};

/// The i-th color of a 10-color qualitative palette (Tableau 10), cycling.
std::string series_color(int i);

/// A "nice" axis: lo and hi are multiples of step, step ∈ {1, 2, 5}·10^e nearest to
/// (max − min)/target_ticks, and [lo, hi] ⊇ [min, max]. A degenerate range (min = max) is widened
/// by ±1 (or ±10 % of |min|); a non-finite input or range gives [0, 1] with step 0.2.
struct Axis {
  double lo = 0.0;
  double hi = 1.0;
  double step = 0.2;
};
Axis nice_axis(double min, double max, int target_ticks = 5);

/// Renders the panels row by row. Throws InvalidArgument if panels is empty, a series has x and y
/// of different sizes, or an option is out of range. The x axis spans the data tightly (or
/// Panel::x_min … x_max); the y axis is nice_axis of the data.
std::string render_line_plots(const std::vector<Panel>& panels, const FigureOptions& options = {});

enum class JointErrorLayout {
  panel_per_joint,  ///< one row per joint: position error (deg) left, velocity error (deg/s) right
  overlay,          ///< two panels, all joints in each with a legend
};

/// The errors e = r − x of a run over time. time: T (s); position_error_deg and
/// velocity_error_deg_per_s: T × n (metrics::position_error_deg / velocity_error_deg_per_s); joint_names:
/// n. Throws InvalidArgument on mismatched sizes or an empty input.
std::string render_joint_errors(const Eigen::VectorXd& time, const Eigen::MatrixXd& position_error_deg,
                                const Eigen::MatrixXd& velocity_error_deg_per_s,
                                const std::vector<std::string>& joint_names,
                                JointErrorLayout layout = JointErrorLayout::panel_per_joint,
                                std::string_view title = {});

}  // namespace bipedlqr::plot
