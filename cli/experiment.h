// One closed-loop experiment of the thesis' programme: design, simulate, score. Shared by
// `bipedlqr simulate`, `sweep` and `reproduce`.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/control/lqr_design.h"
#include "runtime/metrics/performance_index.h"
#include "runtime/simulate/simulate.h"

namespace bipedlqr::cli {

struct ExperimentSpec {
  std::string model = "leines2010";
  std::string phase = "right_ssp";
  std::string controller_variant;     ///< variant the controller is designed on; default: the phase
  bool reduced = false;               ///< reduced under-actuated design (free controller_variant)
  double gamma = 1e-7;
  double ssp = 0.9, step = 0.1;
  OperatingTorque torque = OperatingTorque::thesis;
  gait::ReferenceMode reference = gait::ReferenceMode::kInterpolated;
  std::vector<double> schedule{0.0};  ///< linearization times; each controller acts from its time
  std::vector<FaultEvent> faults;
  bool feedforward = false;
  std::optional<double> torque_limit;
  IntegratorOptions integrator;
  std::optional<double> lock_angle;   ///< for a locked controller_variant
};

struct ExperimentResult {
  ExperimentSpec spec;
  SimulationResult sim;
  std::vector<LqrDesign> designs;
  /// Scored over the step instants reached (all of them when completed).
  std::optional<metrics::TrajectoryMetrics> metrics;
  std::vector<std::string> actuated;  ///< joints with a working motor
  double swing_foot_error_m = 0;      ///< end swing-foot position vs the reference's final pose
};

ExperimentResult run_experiment(const ExperimentSpec& spec);

/// The trajectory as CSV: time, q:<joint>…, qd:<joint>…, r:<joint>…, rd:<joint>…, u:<joint>….
std::string trajectory_csv(const ExperimentResult& r);
/// Per-joint position and velocity errors over time (thesis Fig. 23–25).
std::string error_plot_svg(const ExperimentResult& r, const std::string& title);
/// The stick figure of the SSP as overlaid frames every Δ (Fig. 8, 36), and the final pose beside
/// the ideal one (Fig. 20–22).
std::pair<std::string, std::string> stick_svgs(const ExperimentResult& r, const std::string& title);
/// The documented JSON summary of a run (README, "bipedlqr simulate").
nlohmann::json summary_json(const ExperimentResult& r);

}  // namespace bipedlqr::cli
