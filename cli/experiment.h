// One experiment (runtime/experiment) as the command line names it — the options of `simulate`
// and `sweep`, the keys of `tune --scenario` — and its outputs as the commands print and write them.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/cli_common.h"
#include "runtime/experiment/experiment.h"
#include "runtime/gait/gait_samples.h"
#include "runtime/preset/thesis.h"
#include "runtime/report/output_set.h"

namespace bipedlqr::cli {

/// An experiment's options as text, before validation. The defaults are the thesis' t_f, Δ and γ
/// (runtime/preset/thesis.h) with the physical operating torque.
struct ExperimentArgs {
  std::string model = thesis::kModel, variant = "right_ssp", reference = "interpolated", torque = "inverse-dynamics";
  std::string controller = "full", schedule = "0", integrator = "rodas", on_failure = "stop";
  std::vector<std::string> faults;  ///< --fault, repeatable, in time order
  std::string gamma = default_text(thesis::kGamma), ssp = default_text(thesis::kSspDuration),
              step = default_text(thesis::kStep);
  std::string torque_limit, dt, min_hip_height;
  std::string fall_detection = "on";
  std::string ground = "rigid", ground_stiffness, ground_damping, ground_friction;
  std::string model_file, model_lib;                ///< --model-file, --model-lib (resolve_model_source)
  std::string gait_file;                            ///< --gait; empty: the thesis' Table 4
  std::string period = "0.001", terminal = "dare";  ///< --controller tvlqr's and mpc's
  std::string horizon = "0.2", resolve_period;      ///< --controller mpc's
  bool feedforward = false;
  bool period_given = false, terminal_given = false, horizon_given = false;
  bool ssp_given = false, reference_given = false;  ///< given on the command line (a designed gait's defaults)
};

/// Adds the experiment's options to a command (`--gamma` unless `with_gamma` is false: sweep takes
/// --gammas instead).
void add_experiment_options(CLI::App* command, ExperimentArgs& args, bool with_gamma = true);

/// Resolves the arguments: a passive variant becomes a fault at t = 0, --controller reduced designs
/// on the free variant, the gait is the thesis' (Table 4, mirrored for the left SSP) on the phase's
/// coordinates; a designed (Bézier) gait file sets t_f (ssp_for_gait) and, unless --reference is
/// given, the polynomial reference (its velocities are not zero at t = 0, which the tabulated
/// backward differences are). Throws InvalidArgument naming the option that is wrong.
ExperimentSpec make_spec(const ExperimentArgs& args);

/// The controller of a run in words: kind, design variant, γ (and a schedule's gains, a TV-LQR's or
/// MPC's period, horizon and limit), for the text report and the figures' subtitles.
std::string controller_text(const ExperimentResult& r);
/// The trajectory as CSV: time, q:<joint>…, qd:<joint>…, r:<joint>…, rd:<joint>…, u:<joint>….
std::string trajectory_csv(const ExperimentResult& r);
/// Per-joint position and velocity errors over time (thesis Fig. 23–25): report::render_joint_errors.
std::string error_plot_svg(const ExperimentResult& r, const std::string& title);
/// The stick figure of the SSP as overlaid frames every Δ (Fig. 8, 36), and the final pose beside
/// the ideal one (Fig. 20–22): report::render_stick_sequence and render_final_pose.
std::pair<std::string, std::string> stick_svgs(const ExperimentResult& r, const std::string& title);
/// The three figures of a run as (name, SVG) under `prefix`: errors.svg, stick_sequence.svg,
/// final_pose.svg.
std::vector<std::pair<std::string, std::string>> run_svg_files(const ExperimentResult& r, const std::string& prefix,
                                                               const std::string& title);
/// The three figures of a run written into `set` under `prefix` ("" or "gamma-1e-07/"):
/// errors.svg, stick_sequence.svg, final_pose.svg. Throws IoError naming the path.
void write_run_svgs(const ExperimentResult& r, report::OutputSet& set, const std::string& prefix,
                    const std::string& title);
/// The documented JSON of a run (README, "bipedlqr simulate"): experiment_json.
nlohmann::json summary_json(const ExperimentResult& r);
/// The sampled gait as `bipedlqr gait --json` prints it (and `reproduce` embeds it).
nlohmann::json gait_json(const std::string& model, const std::string& phase, const gait::GaitSamples& samples);

}  // namespace bipedlqr::cli
