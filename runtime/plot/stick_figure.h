// Stick figures of the biped as SVG: the whole SSP as overlaid frames (like Leines 2010, Fig. 8 and
// 36) and the final pose beside the ideal one (like Fig. 20–22).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace bipedlqr::plot {

/// One link drawn as a straight segment between two points of the sagittal plane, in m: x forward,
/// y up (the ground is y = ground_height). `style` picks the color: 0 → near-black, 1 → blue,
/// 2 → red, 3 → green, then the series_color palette (e.g. torso 0, stance leg 1, swing leg 2).
/// A segment with a non-finite coordinate, or one beyond 10⁶ m, is skipped (a failed run's last
/// frame).
struct Segment {
  Eigen::Vector2d from = Eigen::Vector2d::Zero();
  Eigen::Vector2d to = Eigen::Vector2d::Zero();
  int style = 0;
};
using StickFrame = std::vector<Segment>;

/// A legend entry: a sample of segment style `style` (or of the dashed ideal pose, `ghost`) and its text.
struct StickLegendEntry {
  int style = 0;
  std::string label;
  bool ghost = false;  ///< the light dashed style of render_pose_comparison's ideal pose
};

struct StickFigureOptions {
  double width = 720.0;   ///< px, ≥ 100
  double height = 420.0;  ///< px, ≥ 100
  std::string title;      ///< empty: none
  std::string subtitle;   ///< a second heading line, regular weight; empty: none
  /// One row of samples under the heading (e.g. stance leg, swing leg, torso); empty: none.
  std::vector<StickLegendEntry> legend;
  /// render_stick_sequence only: one label per frame (e.g. "0.3 s"), empty: none. They make a key
  /// at the bottom right — a sample at each frame's opacity above its label, labels thinned out to
  /// stay apart — and label the first and the last frame above their highest point.
  std::vector<std::string> frame_labels;
  std::string frame_key_caption = "frames at";  ///< left of the key; empty: none
  double ground_height = 0.0;                   ///< m
  double min_opacity = 0.15;                    ///< of the first frame, in [0, 1]
  double max_opacity = 1.0;                     ///< of the last frame, in [min_opacity, 1]
  double line_width = 3.0;                      ///< px, > 0
  bool mark_joints = true;                      ///< dots at the segment ends
  bool scale_bar = true;                        ///< a length scale in m, bottom left
  /// render_pose_comparison only: also draw the ideal pose, dashed and light, under the actual one.
  bool ghost_ideal = true;
};

/// The frames overlaid on one drawing with equal x/y scale, frame f of F drawn with opacity
/// min + (max − min)·f/(F − 1) (a single frame with max_opacity), and the ground line. Throws
/// InvalidArgument if frames is empty, frame_labels is neither empty nor one per frame, or an
/// option is out of range.
std::string render_stick_sequence(const std::vector<StickFrame>& frames, const StickFigureOptions& options = {});

/// Two panels side by side at the same scale: `ideal` (left, titled ideal_title) and `actual`
/// (right, titled actual_title), each with the ground line. Throws as render_stick_sequence.
std::string render_pose_comparison(const StickFrame& ideal, const StickFrame& actual,
                                   std::string_view ideal_title = "Ideal pose",
                                   std::string_view actual_title = "Final pose",
                                   const StickFigureOptions& options = {});

}  // namespace bipedlqr::plot
