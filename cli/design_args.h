// The options `gait`, `linearize` and `lqr` share (a variant, an operating point on its gait, the
// LQR weights), their checks, and the JSON the commands print, for the command line and the Python
// module (python/).
#pragma once

#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/cli_common.h"
#include "runtime/control/lqr_design.h"
#include "runtime/gait/gait.h"
#include "runtime/gait/gait_samples.h"
#include "runtime/linearize/linearize.h"
#include "runtime/preset/thesis.h"

namespace bipedlqr::cli {

/// The options of `linearize` and `lqr` as text, before validation. The defaults are the thesis' t_f,
/// Δ and γ with the physical operating torque, as for simulate.
struct DesignArgs {
  std::string model = thesis::kModel, variant = "right_ssp", torque = "inverse-dynamics", method = "auto";
  std::string q_diag, r_diag, at = "0";
  std::string ssp = default_text(thesis::kSspDuration), step = default_text(thesis::kStep),
              gamma = default_text(thesis::kGamma);
  std::string gait_file;  ///< --gait; empty: the thesis' Table 4
  std::string model_file, model_lib;
  bool reduced = false, json_out = false;
  bool ssp_given = false;  ///< --ssp on the command line (a designed gait fixes t_f)
};

/// What linearize and lqr share, parsed and checked.
struct DesignInputs {
  const Model* model = nullptr;
  const Variant* variant = nullptr;
  double at = 0, ssp = 0, step = 0;
  gait::GaitConditions gait;  ///< the variant's phase's
  LinearizationOptions linearization;
};

/// --model (--model-file, --model-lib), --variant, --ssp, --gait, --at, --step, --operating-torque,
/// --reduced.
void add_design_options(CLI::App* command, DesignArgs& args);
/// lqr's weights and method: --gamma, --q-diag, --r-diag, --method.
void add_lqr_options(CLI::App* command, DesignArgs& args);
/// The options checked and resolved (the model must be loaded: resolve_model_source). Throws
/// InvalidArgument naming the option.
DesignInputs resolve_design(const DesignArgs& args);
/// The variant (or its reduced model with --reduced) linearized at --at.
LinearModel linearize_design(const DesignArgs& args, const DesignInputs& inputs, const gait::Gait& gait);

/// The LQR design of `lqr` and the options it was made with.
struct LqrRun {
  LqrDesignOptions options;
  LqrDesign design;
};
/// Designs it: γ or the --q-diag / --r-diag diagonals (one weight per state and input, named in the
/// message when wrong), --method. Throws InvalidArgument naming the option, NoSolution when the CARE
/// has no stabilizing solution.
LqrRun design_lqr(const DesignArgs& args, const DesignInputs& inputs, const gait::Gait& gait);

/// The JSON `linearize --json` and `lqr --json` print (README).
json linearize_json(const DesignArgs& args, const DesignInputs& inputs, const LinearModel& linear);
json lqr_json(const DesignArgs& args, const DesignInputs& inputs, const LqrRun& run);

/// The gait command's options on `args` (--model…, --ssp, --step, --gait) and its --phase.
void add_gait_options(CLI::App* command, DesignArgs& args, std::string& phase);
/// The sampled gait of `phase` ("right" or "left"; the model must be loaded). Throws InvalidArgument
/// naming the option.
gait::GaitSamples sample_design_gait(const DesignArgs& args, const std::string& phase);

}  // namespace bipedlqr::cli
