// The thesis' experimental programme (Leines 2010, chapter 4) on the default model with the thesis'
// settings, and the same study with the physically consistent choices and every single-joint fault:
// the definition of `bipedlqr reproduce`. Its Markdown and JSON renderings live in the command line
// (cli/reproduce_report.h); this is what runs.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "runtime/control/lqr_design.h"
#include "runtime/experiment/experiment.h"
#include "runtime/fault/fault_study.h"
#include "runtime/gait/gait_samples.h"
#include "runtime/gait_design/gait_design.h"
#include "runtime/walk/poincare.h"
#include "runtime/walk/walk.h"

namespace bipedlqr::thesis {

/// One run of the study. A run that falls is also continued to t_f (OnFailure::continue_to_end), as
/// the thesis' permeable ground plane let its runs go on, and its tables scored them over the whole
/// SSP: `continued` holds that run (empty for a run that completed or failed numerically).
struct StudyRun {
  std::string label;
  ExperimentResult run;
  std::optional<ExperimentResult> continued;
};

struct ThesisStudy {
  std::string model;
  bool quick = false;
  std::vector<double> gammas;  ///< the γ of every sweep
  std::vector<double> ssps;    ///< the t_f of sections 3 and 4, s

  gait::GaitSamples gait;             ///< 1. Table 6: the right SSP at t_f = 0.9 s, Δ = 0.1 s
  LqrDesign gain_full, gain_reduced;  ///< 2. K at t = 0, γ = 1e-7 (Fig. 31), left knee free (Fig. 42)
  std::vector<StudyRun> gamma_sweep;  ///< 3. fully actuated, for each t_f then each γ (Fig. 19, 27)
  struct SecondController {
    double ssp = 0;
    std::vector<StudyRun> runs;       ///< "t = 0 only", "0 and <t> s" …, "every step"
    std::optional<double> best_time;  ///< the completed second-controller time of least position PI
    double best_pi = 0;
  };
  std::vector<SecondController> second_controller;  ///< 4. Fig. 26 / 30
  StudyRun free_full_controller;                    ///< 5. the full γ = 1e-7 controller, left knee free (Fig. 33)
  std::vector<StudyRun> free_reduced;               ///< 5. the reduced controller per γ (Fig. 37, Table 12)
  StudyRun locked_left_knee;                        ///< 7. the knee locked, a 4-DOF design
  struct PhysicalRow {
    std::string model;
    OperatingTorque torque = OperatingTorque::thesis;
    std::vector<StudyRun> runs;  ///< per γ
  };
  std::vector<PhysicalRow> physical;  ///< 8. thesis vs physical operating torque, two torso readings
  struct FaultRow {
    std::string phase, joint;
    StudyRun free, locked;
  };
  std::vector<FaultRow> single_joint_faults;  ///< 9. every joint free and locked on both phases
  std::vector<StudyRun> left_sweep;           ///< 9. the left SSP, fully actuated, per γ
  /// 10. Beyond the thesis: walking. The thesis' gait and γ = 1e-7 controller (with the physical
  /// operating torque) over kWalkSteps steps, touchdown by event, with the thesis' reset and with
  /// the impact map; the Poincaré analysis of the impact walk (not in quick mode).
  struct Walking {
    WalkResult reset, impact;
    std::optional<PoincareResult> poincare;
  };
  std::optional<Walking> walking;
  /// 11. Beyond the thesis: a designed gait. The gait `bipedlqr gait design` designs with its
  /// defaults beside the thesis' gait: each measured by inverse dynamics along it (the same
  /// objective, peak torque, swing-foot height, friction ratio), run for one SSP and walked
  /// kWalkSteps steps (event touchdown, the impact map, no friction check: the ratio is reported)
  /// under the same LQR recipe — γ = 1e-7, the physical operating torque with feed-forward, a new
  /// controller every Δ — each on its own reference (the thesis' interpolated samples; the designed
  /// gait's polynomial); the Poincaré analysis of both walks (not in quick mode).
  struct GaitRow {
    std::string label;
    gait_design::GaitMargins margins;
    StudyRun ssp;
    WalkResult walk;
    std::optional<PoincareResult> poincare;
  };
  struct DesignedGait {
    gait_design::GaitDesignResult design;
    GaitRow thesis, designed;
  };
  std::optional<DesignedGait> designed_gait;
  /// 12. Beyond the thesis: fault-tolerant walking. The fault study (`bipedlqr faults`) of
  /// kFaultScenarios seeded scenarios of kFaultSteps steps with every strategy, on the walk `bipedlqr
  /// walk` makes by default (the thesis' gait, γ = 1e-7, the physical operating torque) and on section
  /// 11's designed gait (its polynomial reference, feed-forward), when the design is feasible; the same
  /// seed, so the same faults on both (quick: 10 scenarios of 2 steps, the thesis' gait only).
  struct FaultTolerance {
    FaultStudyResult thesis_gait;
    std::optional<FaultStudyResult> designed_gait;
  };
  std::optional<FaultTolerance> fault_tolerance;
  /// 13. Beyond the thesis: time-varying LQR and MPC. On the thesis' SSP (its gait's polynomial
  /// reference, γ = 1e-7, the physical operating torque): the LQR of t = 0 and the one of every 0.1 s
  /// (the thesis' best), both with feed-forward; the TV-LQR (1 kHz) with and without its feed-forward;
  /// the t = 0 LQR and the TV-LQR saturated at kControllerTorqueLimit; the MPC under the same limit
  /// (horizon kMpcHorizon at 1 kHz; quick: 10 ms periods). Each row a run, labelled.
  /// The walks: the same controllers walked kWalkSteps steps (quick: kQuickControllerWalkSteps;
  /// event touchdown, the impact map, the TV-LQR periodic through it: Walker::tvlqr_design) on
  /// section 11's designed gait (its polynomial reference; when the design is feasible) under
  /// kWalkTorqueLimit, and on the thesis' gait (the SSP's reference) under kControllerTorqueLimit;
  /// the TV-LQR and the MPC at kWalkControlPeriod, the MPC's horizon kWalkMpcHorizon. A walk that
  /// fails is a row with its failure.
  struct ControllerWalkRow {
    std::string label;
    WalkResult walk;
    /// TV-LQR and MPC: the two phases' designs and the cycle's closing, and the MPC's solves, over
    /// the walk's control steps (an LQR's designs are once per phase and schedule time: none).
    std::optional<double> cpu_per_control_step_s;
  };
  struct ControllerWalk {
    std::string gait;
    double torque_limit = 0;    ///< N·m
    double control_period = 0;  ///< s, the TV-LQR's and the MPC's
    std::vector<ControllerWalkRow> runs;
  };
  struct ControllerComparison {
    double torque_limit = 0;
    std::vector<StudyRun> runs;
    std::vector<ControllerWalk> walks;  ///< the designed gait's (if feasible), then the thesis'
  };
  std::optional<ControllerComparison> controllers;
  double wall_time_s = 0;
};

/// Section 13's torque limit (N·m: below the unlimited LQR's peak of about 720 N·m) and MPC horizon (s).
inline constexpr double kControllerTorqueLimit = 300, kMpcHorizon = 0.05;
/// Section 13's walks on the designed gait: the torque limit, N·m — below the peak of about 18 N·m
/// that its inverse-dynamics torque and the TV-LQR need, so that it binds, yet enough for the MPC to
/// walk on. The SSP's 300 N·m is far above what this gait needs: it would bind only on the t = 0
/// LQR's answer to the impacts.
inline constexpr double kWalkTorqueLimit = 12;
/// Section 13's walks: the TV-LQR's and MPC's control period (the SSP's 1 ms; quick mode 10 ms, a
/// tenth of the MPC's solves) and the MPC's horizon, s.
inline constexpr double kWalkControlPeriod = 0.001, kQuickWalkControlPeriod = 0.01, kWalkMpcHorizon = 0.1;
/// The steps of section 13's walks in quick mode.
inline constexpr int kQuickControllerWalkSteps = 2;
/// The steps of section 10's walks.
inline constexpr int kWalkSteps = 10;
/// Section 12's study: scenarios, steps per walk, seed.
inline constexpr int kFaultScenarios = 200, kFaultSteps = 4;
inline constexpr unsigned kFaultSeed = 1;

struct StudyOptions {
  /// A reduced set (two γ, one t_f, two joints) for tests.
  bool quick = false;
  /// Called after each section with its name and wall time, s (progress on stderr in the CLI).
  std::function<void(const std::string& section, double seconds)> on_section;
};

/// Runs the study on thesis::kModel. Throws NoSolution if a design of the thesis' has no
/// stabilizing solution (none has).
ThesisStudy run_thesis_study(const StudyOptions& options = {});

}  // namespace bipedlqr::thesis
