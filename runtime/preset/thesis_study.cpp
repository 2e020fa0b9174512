#include "runtime/preset/thesis_study.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "runtime/common/format.h"
#include "runtime/gait_design/gait_verification.h"
#include "runtime/preset/thesis.h"

namespace bipedlqr::thesis {

namespace {

using Clock = std::chrono::steady_clock;

StudyRun study_run(const ExperimentSpec& spec, std::string label = {}) {
  StudyRun r{std::move(label), run_experiment(spec), std::nullopt};
  if (r.run.sim.failure_kind == FailureKind::fall) {
    ExperimentSpec on = spec;
    on.on_failure = OnFailure::continue_to_end;
    r.continued = run_experiment(on);
  }
  return r;
}

void section(const StudyOptions& o, const std::string& name, const std::function<void()>& body) {
  const auto t = Clock::now();
  body();
  if (o.on_section) o.on_section(name, std::chrono::duration<double>(Clock::now() - t).count());
}

// Section 13's controllers' common spec: the thesis' SSP on its gait's polynomial reference, γ = 1e-7,
// the physical operating torque with feed-forward.
ExperimentSpec controller_spec(const std::string& model) {
  ExperimentSpec s = experiment(model);
  s.torque = OperatingTorque::inverse_dynamics;
  s.reference = gait::ReferenceMode::polynomial;
  s.gamma = kGamma;
  s.feedforward = true;
  return s;
}

// Section 13's controllers, labelled, from `s` (the t = 0 LQR with feed-forward): the LQR redesigned
// every Δ (the thesis' best), the TV-LQR with and without feed-forward, the t = 0 LQR and the TV-LQR
// saturated at `limit`, the MPC under it.
std::vector<std::pair<std::string, ExperimentSpec>> compared_controllers(const ExperimentSpec& s, double limit) {
  std::vector<std::pair<std::string, ExperimentSpec>> out;
  out.emplace_back("LQR at t = 0", s);
  ExperimentSpec every = s;
  every.schedule.clear();
  for (int k = 0; k * s.step < s.ssp - 1e-9; ++k) every.schedule.push_back(k * s.step);
  out.emplace_back("LQR every " + format_number(s.step, 6) + " s", every);
  ExperimentSpec tv = s;
  tv.controller_kind = ControllerKind::tvlqr;
  out.emplace_back("TV-LQR", tv);
  tv.feedforward = false;
  out.emplace_back("TV-LQR without feed-forward", tv);
  tv.feedforward = true;
  ExperimentSpec limited = s;
  limited.torque_limit = limit;
  out.emplace_back("LQR at t = 0, saturated", limited);
  tv.torque_limit = limit;
  out.emplace_back("TV-LQR, saturated", tv);
  ExperimentSpec mpc = tv;
  mpc.controller_kind = ControllerKind::mpc;
  out.emplace_back("MPC", mpc);
  return out;
}

// Section 13's controllers walked `steps` steps from `s` (the first step: its gait, t_f, reference)
// under `limit`.
ThesisStudy::ControllerWalk controller_walk(const std::string& gait, ExperimentSpec s, double limit, int steps,
                                            double period) {
  ThesisStudy::ControllerWalk c{gait, limit, period, {}};
  s.control_period = period;
  s.mpc_horizon = kWalkMpcHorizon;
  auto add = [&](const std::string& label, const ExperimentSpec& spec) {
    WalkSpec w;
    w.step = spec;
    w.steps = steps;
    Walker walker(w);
    // The periodic TV-LQR is designed once, on first use: timed apart so that its cost can be
    // spread over the control steps as the SSP's design is.
    double design_s = 0;
    if (spec.controller_kind != ControllerKind::lqr) {
      const auto t = Clock::now();
      walker.tvlqr_design(0);
      design_s = std::chrono::duration<double>(Clock::now() - t).count();
    }
    ThesisStudy::ControllerWalkRow r{label, walker.walk(), std::nullopt};
    if (spec.controller_kind != ControllerKind::lqr) {
      long control_steps = 0;
      double solves_s = 0;
      if (r.walk.mpc) {
        control_steps = r.walk.mpc->control_steps, solves_s = r.walk.mpc->solve_time_s;
      } else {
        for (const WalkStep& st : r.walk.steps)
          control_steps += static_cast<long>(std::ceil(st.duration / spec.control_period - 1e-9));
      }
      r.cpu_per_control_step_s = (design_s + solves_s) / static_cast<double>(std::max(1L, control_steps));
    }
    c.runs.push_back(std::move(r));
  };
  for (const auto& [label, spec] : compared_controllers(s, limit)) add(label, spec);
  return c;
}

}  // namespace

ThesisStudy run_thesis_study(const StudyOptions& o) {
  const auto t0 = Clock::now();
  ThesisStudy st;
  st.model = kModel;
  st.quick = o.quick;
  st.gammas = o.quick ? std::vector<double>{1e-6, 1e-7} : std::vector<double>{1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10};
  st.ssps = o.quick ? std::vector<double>{kSspDuration} : std::vector<double>{kSspDuration, 2 * kSspDuration};
  const Model& model = find_model(st.model);
  const ExperimentSpec base = experiment(st.model);

  section(o, "1. gait table (Table 6)",
          [&] { st.gait = gait::sample_gait(gait(model, "right_ssp", kSspDuration), kStep); });

  section(o, "2. gains at t = 0, gamma = 1e-7 (Fig. 31, 42)", [&] {
    const gait::Gait g = gait(model, "right_ssp", kSspDuration);
    LqrDesignOptions d;
    d.gamma = kGamma;
    d.linearization = linearization_options();
    st.gain_full = design_lqr(model, "right_ssp", g, d);
    d.reduced = true;
    st.gain_reduced = design_lqr(model, "right_ssp_free_left_knee", g, d);
  });

  section(o, "3. gamma sweep, fully actuated (Fig. 19, 27)", [&] {
    for (double tf : st.ssps)
      for (double gm : st.gammas) {
        ExperimentSpec s = base;
        s.ssp = tf, s.gamma = gm;
        st.gamma_sweep.push_back(study_run(s));
      }
  });

  section(o, "4. second controller and a controller every step (Fig. 26, 30)", [&] {
    for (double tf : st.ssps) {
      ThesisStudy::SecondController sc;
      sc.ssp = tf;
      sc.best_pi = INFINITY;
      const int N = static_cast<int>(std::lround(tf / kStep));
      for (int k = 0; k <= N; ++k) {
        if (o.quick && k > 1 && k < N) continue;
        ExperimentSpec s = base;
        s.ssp = tf;
        if (k > 0 && k < N) s.schedule = {0.0, k * kStep};
        if (k == N) {
          s.schedule.clear();
          for (int i = 0; i < N; ++i) s.schedule.push_back(i * kStep);
        }
        const std::string label = k == 0   ? "t = 0 only"
                                  : k == N ? "every step"
                                           : "0 and " + format_number(k * kStep, 6) + " s";
        StudyRun r = study_run(s, label);
        const ExperimentResult& x = r.run;
        if (k > 0 && k < N && x.sim.completed && x.score.metrics && x.score.metrics->all.position < sc.best_pi)
          sc.best_pi = x.score.metrics->all.position, sc.best_time = k * kStep;
        sc.runs.push_back(std::move(r));
      }
      st.second_controller.push_back(std::move(sc));
    }
  });

  section(o, "5. under-actuated, left knee free (Fig. 33, 37)", [&] {
    ExperimentSpec s = base;
    s.faults = {{0.0, FaultKind::free, "left_knee", {}}};
    st.free_full_controller = study_run(s, "full controller");
    for (double gm : st.gammas) {
      ExperimentSpec r = s;
      r.gamma = gm;
      r.controller_variant = "right_ssp_free_left_knee";
      r.reduced = true;
      st.free_reduced.push_back(study_run(r, "reduced controller"));
    }
  });

  section(o, "7. type I: left knee locked", [&] {
    ExperimentSpec s = base;
    s.faults = {{0.0, FaultKind::locked, "left_knee", {}}};
    s.controller_variant = "right_ssp_locked_left_knee";
    st.locked_left_knee = study_run(s, "locked left knee");
  });

  section(o, "8. physically consistent choices", [&] {
    for (const char* mdl : {kModel, "leines2010-anatomical"})
      for (OperatingTorque t : {OperatingTorque::thesis, OperatingTorque::inverse_dynamics}) {
        ThesisStudy::PhysicalRow row{mdl, t, {}};
        for (double gm : st.gammas) {
          ExperimentSpec s = experiment(mdl);
          s.torque = t, s.gamma = gm;
          row.runs.push_back(study_run(s));
        }
        st.physical.push_back(std::move(row));
      }
  });

  section(o, "9. every single-joint fault, both phases", [&] {
    for (const char* ph : {"right_ssp", "left_ssp"}) {
      const Variant& full = find_variant(model, ph);
      for (int i = 0; i < full.num_q; ++i) {
        const std::string jn = full.coordinate_names[i];
        if (o.quick && jn != "left_knee" && jn != "right_knee") continue;
        ExperimentSpec f = experiment(st.model, ph);
        f.faults = {{0.0, FaultKind::free, jn, {}}};
        f.controller_variant = std::string(ph) + "_free_" + jn;
        f.reduced = true;
        ExperimentSpec l = experiment(st.model, ph);
        l.faults = {{0.0, FaultKind::locked, jn, {}}};
        l.controller_variant = std::string(ph) + "_locked_" + jn;
        st.single_joint_faults.push_back({ph, jn, study_run(f, "free"), study_run(l, "locked")});
      }
    }
    for (double gm : st.gammas) {
      ExperimentSpec s = experiment(st.model, "left_ssp");
      s.gamma = gm;
      st.left_sweep.push_back(study_run(s));
    }
  });

  section(o, "10. beyond the thesis: walking", [&] {
    WalkSpec w;
    w.step = experiment(st.model);
    w.step.torque = OperatingTorque::inverse_dynamics;
    w.steps = o.quick ? 3 : kWalkSteps;
    ThesisStudy::Walking walking;
    w.dsp = DoubleSupportMode::reset;
    walking.reset = Walker(w).walk();
    w.dsp = DoubleSupportMode::impact;
    walking.impact = Walker(w).walk();
    if (!o.quick && !walking.impact.steps.empty() && walking.impact.steps.front().touched_down) {
      const metrics::Trajectory& tr = walking.impact.steps.front().run.trajectory;
      walking.poincare = analyze_poincare(w, tr.state.row(tr.num_samples() - 1).transpose());
    }
    st.walking = std::move(walking);
  });

  section(o, "11. beyond the thesis: a designed gait", [&] {
    gait_design::GaitDesignOptions d;
    d.model = st.model;
    if (o.quick) d.starts = 1;
    ThesisStudy::DesignedGait dg;
    dg.design = gait_design::design_gait(d);
    const gait_design::GaitProblem problem(d);
    auto row = [&](const std::string& label, const gait::GaitConditions& conditions, double ssp,
                   gait::ReferenceMode reference) {
      ThesisStudy::GaitRow r;
      r.label = label;
      r.margins = problem.measure(gait::Gait(conditions, ssp));
      ExperimentSpec s = experiment(st.model);
      s.gait = conditions;
      s.ssp = ssp;
      s.torque = OperatingTorque::inverse_dynamics;
      s.feedforward = true;
      s.reference = reference;
      s.schedule.clear();
      for (int k = 0; k * s.step < ssp - 1e-9; ++k) s.schedule.push_back(k * s.step);
      r.ssp = study_run(s, label);
      WalkSpec w;
      w.step = s;
      w.steps = o.quick ? 3 : kWalkSteps;
      r.walk = Walker(w).walk();
      if (!o.quick && !r.walk.steps.empty() && r.walk.steps.front().touched_down &&
          r.walk.steps.front().failure_kind == WalkFailure::none) {
        const metrics::Trajectory& tr = r.walk.steps.front().run.trajectory;
        r.poincare = analyze_poincare(w, tr.state.row(tr.num_samples() - 1).transpose(),
                                      gait_design::verification_poincare_options());
      }
      return r;
    };
    dg.thesis = row("thesis gait", right_ssp_conditions(), kSspDuration, gait::ReferenceMode::interpolated);
    if (dg.design.feasible)
      dg.designed = row("designed gait", dg.design.conditions, d.duration, gait::ReferenceMode::polynomial);
    st.designed_gait = std::move(dg);
  });

  section(o, "12. beyond the thesis: fault-tolerant walking", [&] {
    FaultStudyOptions f;
    f.scenarios = o.quick ? 10 : kFaultScenarios;
    f.seed = kFaultSeed;
    f.walk.walk.step = experiment(st.model);
    f.walk.walk.step.torque = OperatingTorque::inverse_dynamics;
    f.walk.walk.steps = o.quick ? 2 : kFaultSteps;
    ThesisStudy::FaultTolerance ft{run_fault_study(f), std::nullopt};
    if (!o.quick && st.designed_gait && st.designed_gait->design.feasible) {
      ExperimentSpec& s = f.walk.walk.step;
      s.gait = st.designed_gait->design.conditions;
      s.ssp = st.designed_gait->design.options.duration;
      s.reference = gait::ReferenceMode::polynomial;
      s.feedforward = true;
      ft.designed_gait = run_fault_study(f);
    }
    st.fault_tolerance = std::move(ft);
  });

  section(o, "13. beyond the thesis: time-varying LQR and MPC", [&] {
    ThesisStudy::ControllerComparison c;
    c.torque_limit = kControllerTorqueLimit;
    ExperimentSpec s = controller_spec(st.model);
    s.control_period = o.quick ? 0.01 : 1e-3;
    s.mpc_horizon = o.quick ? 0.1 : kMpcHorizon;
    auto add = [&](const std::string& label, ExperimentSpec spec) { c.runs.push_back(study_run(spec, label)); };
    for (const auto& [label, spec] : compared_controllers(s, c.torque_limit)) add(label, spec);
    st.controllers = std::move(c);
  });

  section(o, "13. beyond the thesis: TV-LQR and MPC walking", [&] {
    const int steps = o.quick ? kQuickControllerWalkSteps : kWalkSteps;
    const double period = o.quick ? kQuickWalkControlPeriod : kWalkControlPeriod;
    ExperimentSpec s = controller_spec(st.model);
    if (st.designed_gait && st.designed_gait->design.feasible) {
      ExperimentSpec d = s;
      d.gait = st.designed_gait->design.conditions;
      d.ssp = st.designed_gait->design.options.duration;
      st.controllers->walks.push_back(controller_walk("designed gait", d, kWalkTorqueLimit, steps, period));
    }
    st.controllers->walks.push_back(controller_walk("thesis gait", s, kControllerTorqueLimit, steps, period));
  });

  st.wall_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return st;
}

}  // namespace bipedlqr::thesis
