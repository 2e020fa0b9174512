// The outputs of one experiment (runtime/experiment) as the commands print and write them.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/experiment/experiment.h"
#include "runtime/preset/thesis.h"

namespace bipedlqr::cli {

/// An experiment as the command line names it (`bipedlqr simulate`'s options, `tune --scenario` keys).
struct ExperimentArgs {
  std::string model = thesis::kModel, variant = "right_ssp", reference = "interpolated", torque = "inverse-dynamics";
  std::string controller = "full", schedule = "0", fault, integrator = "rodas";
  double gamma = thesis::kGamma, ssp = thesis::kSspDuration, step = thesis::kStep, torque_limit = 0;
  bool feedforward = false;
};

/// Resolves the arguments: a passive variant becomes a fault at t = 0, --controller reduced designs
/// on the free variant. Throws InvalidArgument naming the option that is wrong.
ExperimentSpec make_spec(const ExperimentArgs& args);

/// The trajectory as CSV: time, q:<joint>…, qd:<joint>…, r:<joint>…, rd:<joint>…, u:<joint>….
std::string trajectory_csv(const ExperimentResult& r);
/// Per-joint position and velocity errors over time (thesis Fig. 23–25): report::render_joint_errors.
std::string error_plot_svg(const ExperimentResult& r, const std::string& title);
/// The stick figure of the SSP as overlaid frames every Δ (Fig. 8, 36), and the final pose beside
/// the ideal one (Fig. 20–22): report::render_stick_sequence and render_final_pose.
std::pair<std::string, std::string> stick_svgs(const ExperimentResult& r, const std::string& title);
/// The documented JSON summary of a run (README, "bipedlqr simulate").
nlohmann::json summary_json(const ExperimentResult& r);

}  // namespace bipedlqr::cli
