// A downstream program on the installed runtime (bipedlqr::runtime) and the kernels it generated
// from its own link table (my_walker.toml): reads the gait file it ships, designs LQR controllers of
// the right support phase about the gait at t = 0, 0.1, ... s (linearize + CARE: design_lqr),
// simulates that SSP in closed loop on the nonlinear plant, switching to each controller at its
// time, with feed-forward of its operating torque, and scores the run. Prints the figures and
// "app: OK"; exits 0 only when every design is stabilizing and accurate and the run completed with a
// finite trajectory that tracks the gait within kMaxPeakErrorDeg at the step instants.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "my_walker/registry.h"
#include "runtime/control/lqr_design.h"
#include "runtime/gait/gait_file.h"
#include "runtime/metrics/performance_index.h"
#include "runtime/simulate/simulate.h"

namespace {

constexpr double kSsp = 0.6;              // t_f, s
constexpr double kStep = 0.05;            // Δ, s
constexpr double kScheduleStep = 0.1;     // a controller designed every 0.1 s of the gait
constexpr double kGamma = 1e-6;           // R = γ·I, Q = I
constexpr double kMaxPeakErrorDeg = 2.5;  // max over the step instants and joints of |r − x|, deg (0.87 measured)

int failures = 0;

void check(bool ok, const std::string& what) {
  if (!ok) {
    std::fprintf(stderr, "app: FAILED: %s\n", what.c_str());
    ++failures;
  }
}

int run(const std::string& gait_path) {
  const bipedlqr::Model& model = bipedlqr::generated::my_walker::model();
  const bipedlqr::Variant& right = bipedlqr::find_variant(model, "right_ssp");
  check(std::string(model.name) == "my_walker", "the registry is my_walker's");
  check(right.num_q == 5 && right.num_u == 5, "right_ssp: 5 coordinates, 5 inputs");

  const bipedlqr::gait::GaitFile file = bipedlqr::gait::read_gait_file(gait_path);
  const std::vector<std::string> coordinates(right.coordinate_names, right.coordinate_names + right.num_q);
  const bipedlqr::gait::Gait gait(bipedlqr::gait::gait_for_phase(file, "right_ssp", coordinates), kSsp);

  // One controller per schedule time, each acting until the next.
  bipedlqr::LqrDesignOptions design_options;
  design_options.gamma = kGamma;
  std::vector<bipedlqr::ScheduledController> schedule;
  double slowest = -1e300, worst_nres = 0;
  for (int k = 0; k * kScheduleStep < kSsp - 1e-9; ++k) {
    design_options.at = k * kScheduleStep;
    const bipedlqr::LqrDesign design = bipedlqr::design_lqr(model, "right_ssp", gait, design_options);
    const double s = design.care.closed_loop_eigenvalues.real().maxCoeff();
    check(design.care.accurate, "the CARE solution at t = " + std::to_string(design_options.at) +
                                    " s is accurate (nres " + std::to_string(design.care.nres) + ")");
    check(s < 0, "the closed loop at t = " + std::to_string(design_options.at) + " s is stable (slowest eigenvalue " +
                     std::to_string(s) + ")");
    check(design.controller.K.rows() == 5 && design.controller.K.cols() == 10, "K is 5×10");
    slowest = std::max(slowest, s);
    worst_nres = std::max(worst_nres, design.care.nres);
    schedule.push_back({design_options.at, design.controller});
  }

  bipedlqr::SimulationOptions sim_options;
  sim_options.duration = kSsp;
  sim_options.step = kStep;
  sim_options.reference = bipedlqr::gait::ReferenceMode::polynomial;
  sim_options.feedforward = true;
  const bipedlqr::SimulationResult sim = bipedlqr::simulate(model, "right_ssp", gait, schedule, {}, sim_options);
  check(sim.completed, "the run completed (" + sim.failure + ")");
  const bipedlqr::metrics::Trajectory& tr = sim.trajectory;
  check(tr.num_samples() > 1 && tr.state.allFinite() && tr.torque.allFinite(), "a finite trajectory");
  check(tr.num_samples() > 0 && tr.time(tr.num_samples() - 1) == kSsp, "the trajectory reaches t_f");

  bipedlqr::metrics::MetricsOptions metrics_options;
  metrics_options.duration = kSsp;
  metrics_options.step = kStep;
  const bipedlqr::metrics::TrajectoryMetrics m = bipedlqr::metrics::compute_metrics(tr, metrics_options);
  const double peak = m.peak_position_error_deg.maxCoeff();
  check(peak < kMaxPeakErrorDeg,
        "peak position error " + std::to_string(peak) + " deg below " + std::to_string(kMaxPeakErrorDeg) + " deg");

  std::printf("model %s: %d variants; right_ssp coordinates:", model.name, model.num_variants);
  for (const std::string& c : coordinates) std::printf(" %s", c.c_str());
  std::printf("\n%zu LQR designs (gamma %g): slowest closed-loop eigenvalue %.4g, largest nres %.3g\n", schedule.size(),
              kGamma, slowest, worst_nres);
  std::printf("SSP %.2f s: %s, %ld steps, PI position %.4g deg^2, peak position error %.4g deg, peak torque %.4g N m\n",
              kSsp, sim.completed ? "completed" : "failed", sim.steps, m.all.position, peak,
              m.peak_abs_torque.maxCoeff());
  return failures == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string gait_path = argc > 1 ? argv[1] : MY_WALKER_GAIT_FILE;
  try {
    if (run(gait_path) != 0) return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "app: FAILED: %s\n", e.what());
    return 1;
  }
  std::printf("app: OK\n");
  return 0;
}
