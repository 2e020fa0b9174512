// The SVG figures of a simulated run, drawn with runtime/plot (no plotting dependency): the joint
// errors over time (like Leines 2010, Fig. 23–25), the whole SSP as overlaid stick figures (Fig. 8
// and 36), and the final pose beside the ideal one (Fig. 20–22).
#pragma once

#include <string>
#include <vector>

#include "runtime/gait/gait.h"
#include "runtime/model/model_registry.h"
#include "runtime/plot/stick_figure.h"
#include "runtime/simulate/simulate.h"

namespace bipedlqr::report {

/// What the figures say about the run besides its trajectory. The failure (time, cause) and the
/// timing (t_f, the time axes' end; Δ, the stick frames' interval) come from the SimulationResult
/// itself.
struct PlotOptions {
  std::string title;  ///< prefixed to each figure's title; empty: the phase name
  /// The run's actuator faults (the ones given to simulate()): each is named in the figures'
  /// subtitle ("left_knee free at 0.30 s") and marked at its time in every panel over time.
  std::vector<FaultEvent> faults;
  /// The controller, as the subtitle names it (e.g. "reduced (right_ssp_free_left_knee), γ = 1e-07");
  /// empty: not named.
  std::string controller;
};

/// The run described in one line, for the figures' subtitle: the faults ("no fault" when a
/// controller is named but no fault), "controller: <controller>", and "fell at 0.495 s" (or
/// "integration failed at …") for a failed run, joined by " — "; empty when there is nothing to say.
std::string run_description(const SimulationResult& result, const PlotOptions& options);

/// A PlotOptions::controller text: "reduced (right_ssp_free_left_knee), γ = 1e-07", plus
/// ", 9 gains scheduled from 0 to 0.8 s" for a schedule of more than one linearization time.
std::string controller_label(bool reduced, const std::string& design_variant, double gamma,
                             const std::vector<double>& schedule);

/// "left_knee free at 0.30 s", "left_knee locked at 0.30 s" (", at 12.0°" with a lock angle).
std::string fault_label(const FaultEvent& fault);

/// The biped at coordinates q (num_q of the phase's full variant) as segments from the variant's
/// link_endpoints kernel: the trunk (Model::trunk_link) style 0, the stance leg's links (their name contains the
/// stance foot's name, e.g. "right" in right_ssp) style 1, the others style 2.
plot::StickFrame stick_frame(const Variant& phase, const double* q, const std::string& trunk_link);

/// The rows of result.trajectory at the step instants t_k = kΔ that the run reached (the last row
/// within 1e-9 s of each, as the metrics take it), plus its last row when that is not a step instant
/// (a failed run's final state). Throws InvalidArgument for a bad result.duration/step (run_step_grid).
std::vector<int> stick_frame_rows(const SimulationResult& result);

/// The three documents, titled "<title>: <what>" with run_description as the subtitle. Each throws
/// InvalidArgument if the phase is not a support phase of `model` or the trajectory does not fit it,
/// and the first two if result.duration/step are invalid (run_step_grid).
///
/// render_stick_sequence: the state every Δ, with a legend of stick_frame's styles and each frame's
/// time.
///
/// render_joint_errors: one row per joint of four panels over time — the reference r and the state x
/// (position, deg), the position error r − x (deg), the velocity error (deg/s), and the torque the
/// plant receives (N·m; zero on a failed joint). Every panel marks each fault at its time and, for a
/// failed run, the failure.
std::string render_joint_errors(const SimulationResult& result, const PlotOptions& options = {});
std::string render_stick_sequence(const Model& model, const std::string& phase, const SimulationResult& result,
                                  const PlotOptions& options = {});
/// Left the reference pose r at the last sample (t_f for a completed run, the failure's time for a
/// failed one), right the simulated pose x there over r dashed; the panel titles and the legend say so.
std::string render_final_pose(const Model& model, const std::string& phase, const SimulationResult& result,
                              const PlotOptions& options = {});

/// The paths written by write_plots.
struct PlotFiles {
  std::string joint_errors;    ///< <directory>/joint_errors.svg
  std::string stick_sequence;  ///< <directory>/stick_sequence.svg
  std::string final_pose;      ///< <directory>/final_pose.svg
};

/// Renders the three figures and writes each atomically into `directory` (created if missing).
/// Throws InvalidArgument (bad input) or IoError (naming the path).
PlotFiles write_plots(const std::string& directory, const Model& model, const std::string& phase,
                      const SimulationResult& result, const PlotOptions& options = {});

}  // namespace bipedlqr::report
