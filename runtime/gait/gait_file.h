// A gait file: the boundary conditions of one single-support phase for any model, in TOML, so that
// a model other than the thesis' walks a gait of its own (the thesis' Table 4 stays in
// runtime/preset/thesis.h). The conditions are those of thesis eq. (2), one cubic per joint between
// them; the other support phase walks their mirror (right ↔ left in every name, gait::mirror). The
// SSP's duration t_f is not part of the file: the same conditions hold for any t_f (--ssp).
//
//   # bipedlqr gait
//   phase = "right_ssp"      # the support phase these conditions describe
//   [[joint]]
//   name = "right_knee"      # a coordinate of the model's phase
//   q0_rad = 0.2443          # q(0)
//   qf_rad = 0.0             # q(t_f)
//   qd0_rad_s = 0.0          # q̇(0), optional (default 0)
//   qdf_rad_s = 0.0          # q̇(t_f), optional (default 0)
//
// A designed gait (`bipedlqr gait design`, runtime/gait_design/) gives each joint's Bézier
// coefficients in the phase s = t/t_f instead of the boundary conditions, the SSP duration it was
// designed for, and a [design] table with what the design achieved (informative: read back and
// reported, never used to evaluate the gait):
//
//   phase = "right_ssp"
//   duration_s = 0.8         # the t_f the gait was designed for (the default --ssp of a command)
//   [[joint]]
//   name = "right_knee"
//   bezier_rad = [0.31, 0.35, 0.12, -0.02, 0.05, 0.1]   # α_0 … α_M, the same M for every joint
//   [design]
//   objective = "torque"     # and model, feasible, cost, step_length_m, min_clearance_m, …
//
// Every key is checked: unknown keys, missing or non-numeric values, non-finite numbers, duplicate
// joints, a joint with both kinds, degrees that differ and angles beyond ±2π are refused naming
// file, line and key.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "runtime/gait/gait.h"

namespace bipedlqr::gait {

/// What a gait design achieved, as its file records it: the model, the objective, whether every
/// constraint held, and named figures (cost, margins, settings; units in the names).
struct GaitDesignRecord {
  std::string model;
  std::string objective;
  std::string free_joint;  ///< a limping gait's failed joint ("" for none)
  bool feasible = false;
  std::vector<std::pair<std::string, double>> figures;  ///< in the file's order
};

struct GaitFile {
  std::string source;  ///< the file's path (or a label), for messages
  std::string phase;   ///< the support phase the conditions describe, e.g. "right_ssp"
  GaitConditions conditions;
  std::optional<GaitDesignRecord> design;  ///< a designed gait's [design] table
  /// A gait of two different steps (a limping gait, `gait design --free`): the other phase's own
  /// conditions, its [next] table (phase, [[next.joint]]: the same keys, kind and degree, the file's
  /// duration_s), walked instead of the mirror.
  std::string next_phase;
  std::optional<GaitConditions> next;
};

/// Reads a gait file's text. Throws InvalidArgument "<source>:<line>: <key>: <problem>".
GaitFile parse_gait_file(const std::string& text, const std::string& source);
/// Reads the file at `path`. Throws IoError when it cannot be read, InvalidArgument as parse_gait_file.
GaitFile read_gait_file(const std::string& path);

/// The conditions for `phase` in the order `coordinates` (the phase's coordinate names): the
/// file's own when `phase` is the file's, its [next] when it is that one's, their mirror when it is
/// the mirrored phase (left_ssp for right_ssp) and the file has no [next]. Throws InvalidArgument naming the file when
/// the phase is neither, or when the joints are not exactly the coordinates (the missing and the extra names).
GaitConditions gait_for_phase(const GaitFile& file, const std::string& phase,
                              const std::vector<std::string>& coordinates);

/// The text of a gait file that parse_gait_file reads back to the same numbers, bit for bit
/// (17 significant digits): boundary conditions, or the Bézier coefficients with duration_s, and
/// the [design] table when there is one. `header` is written first, each line as a comment.
/// (report::write_file_atomic writes it to a file.) Throws InvalidArgument if the conditions are
/// invalid or a design figure is not finite.
std::string gait_file_text(const GaitFile& file, const std::string& header = "");

/// A gait file to start from: the given phase and joints, every angle and velocity 0, with comments.
std::string gait_file_template(const std::string& model, const std::string& phase,
                               const std::vector<std::string>& coordinates);

}  // namespace bipedlqr::gait
