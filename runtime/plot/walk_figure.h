// Figures of a multi-step walk on one ground line: a stick-figure strip of the whole walk and an
// animated SVG (SMIL, no script) that plays it in any browser. Model-independent: the input is the
// links' end points in the world frame, each step's poses already offset by the world position of
// its stance foot (the sum of the previous steps' touchdown points).
#pragma once

#include <array>
#include <string>
#include <vector>

namespace bipedlqr::plot {

/// The pose at one instant: per link, its upper and lower end in the world frame (m, x forward,
/// y up): x_top, y_top, x_bottom, y_bottom — the layout of Variant::link_endpoints, offset.
struct WalkFrame {
  double time = 0.0;  ///< s
  std::vector<std::array<double, 4>> links;
};

struct WalkFigureInput {
  std::vector<std::string> link_names;  ///< one per link, e.g. Variant::link_names
  int trunk = -1;                       ///< the trunk link's index (drawn thicker), or -1
  /// "right", "left" or "" per link (legs coloured by side); empty: from the names, "right" or
  /// "left" where a name starts with it ("right_shank"), else "".
  std::vector<std::string> link_sides;
  std::vector<WalkFrame> frames;  ///< increasing times, the whole walk
  /// The time each step starts (its touchdown; the first is the walk's start), increasing, within
  /// the frames' times; empty: no step marked.
  std::vector<double> step_starts;
  /// The world (x, y) of each step's stance foot, one per step start; empty: at each step start, the
  /// lowest lower link end (within 1 cm of it, the most forward one: the foot just landed ahead of
  /// the trailing one).
  std::vector<std::array<double, 2>> step_feet;
  std::string title;  ///< empty: none
};

/// The whole walk as poses at evenly spaced instants on one ground line, equal scale on both axes.
struct WalkStripOptions {
  int poses = 12;              ///< instants from the first frame to the last, ≥ 1 (1: the first)
  double pose_interval = 0.0;  ///< s; > 0: a pose every pose_interval from the first frame instead
  double width = 960.0;        ///< px, the document's largest width, ≥ 200
  double max_height = 520.0;   ///< px, the document's largest height, ≥ 150
  double min_opacity = 0.25;   ///< of the first pose, in [0, 1]
  double max_opacity = 1.0;    ///< of the last pose, in [min_opacity, 1]
  double line_width = 2.5;     ///< px, > 0 (the trunk 1.6 times that)
  double ground_height = 0.0;  ///< m
  bool footprints = true;      ///< a footprint at each step's stance foot, labelled with its start time
};

/// The walk animated in real time (or slowed down) over a static ground line.
struct WalkAnimationOptions {
  double slow_down = 1.0;      ///< the animation lasts the walk's duration times this, in (0, 1000]
  int max_key_frames = 400;    ///< in [2, 2000]: key frames min(this, number of frames) at even instants
  double width = 960.0;        ///< px, the document's largest width, ≥ 200
  double max_height = 520.0;   ///< px, the document's largest height, ≥ 150
  double line_width = 3.0;     ///< px, > 0 (the trunk 1.6 times that)
  double ground_height = 0.0;  ///< m
  bool footprints = true;      ///< static footprints at the step starts, as in the strip
  /// A label "t = 1.25 s · step 3" stepping every time_label_interval (0: a nice step giving at most
  /// 50 labels) and a progress bar; false: neither.
  bool time_label = true;
  double time_label_interval = 0.0;  ///< s, ≥ 0
};

/// The strip as SVG. Throws InvalidArgument on invalid input (validate_walk_figure_input) or an
/// option out of range.
std::string walk_strip_svg(const WalkFigureInput& input, const WalkStripOptions& options = {});

/// The animation as SVG: one <line> per link in link order, each with linear <animate>s of x1, y1,
/// x2, y2 (coordinates in m inside a world-to-px transform), key times 0…1 at even instants from
/// the first frame's time to the last's, the values interpolated linearly between the frames;
/// dur = (last − first time) × slow_down. Throws InvalidArgument on invalid input, fewer than two
/// frames, or an option out of range.
std::string walk_animation_svg(const WalkFigureInput& input, const WalkAnimationOptions& options = {});

/// The checks both figures make: at least one frame; finite, strictly increasing times; every frame
/// with one finite end-point quadruple per link name; trunk −1 or a link; link_sides empty or one of
/// "right", "left", "" per link; step_starts finite, increasing and within the frames' times;
/// step_feet empty or finite, one per step start. Throws InvalidArgument naming the caller, the
/// field and where (frame, link, step).
void validate_walk_figure_input(const WalkFigureInput& input, const char* caller = "validate_walk_figure_input");

}  // namespace bipedlqr::plot
