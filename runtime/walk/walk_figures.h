// A walk's outputs beside its JSON: the trajectory of every step as one CSV, and its figures (the
// stick-figure strip of the whole walk on one ground line, the animated walk, per-step errors).
#pragma once

#include <string>

#include "runtime/model/model_registry.h"
#include "runtime/plot/walk_figure.h"
#include "runtime/report/output_set.h"
#include "runtime/walk/walk.h"

namespace bipedlqr {

/// The walk as CSV, one line per sample of every step: time_s (walk time), step (from 1), phase,
/// stance_foot_x_m, then for the k-th coordinate of the step's phase (the two phases' k-th
/// coordinates mirror each other in a mirrored walker; the header names both, e.g.
/// "q1:right_knee|left_knee") q<k> (rad), qd<k> (rad/s), r<k>, rd<k> (the reference) and u<k>
/// (N·m, the torque the plant received). Numbers at full precision.
std::string walk_csv(const Model& model, const WalkResult& walk);

/// The walk's poses in its world frame (runtime/plot/walk_figure.h): every sample of every step,
/// its links offset by the step's stance foot, a time repeated at a touchdown or a fault kept once
/// (the later sample); the trunk and the legs' sides from the model; the steps' starts and feet.
plot::WalkFigureInput walk_figure_input(const Model& model, const WalkResult& walk, const std::string& title);
/// The stick-figure strip of the whole walk on one ground line, and the walk animated (SMIL).
std::string walk_strip(const Model& model, const WalkResult& walk, const std::string& title);
std::string walk_animation(const Model& model, const WalkResult& walk, const std::string& title);

/// Writes into `set`: walk_strip.svg (the stick-figure strip), walk_animation.svg (SMIL, plays in
/// any browser) and step-<k>-errors.svg per step. Throws IoError naming the path.
void write_walk_figures(const Model& model, const WalkResult& walk, report::OutputSet& set);

}  // namespace bipedlqr
