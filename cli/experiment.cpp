#include "cli/experiment.h"

#include <cmath>

#include "cli/cli_common.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/experiment/experiment_json.h"
#include "runtime/report/run_plots.h"
#include "runtime/report/trajectory_csv.h"

namespace bipedlqr::cli {

void add_experiment_options(CLI::App* c, ExperimentArgs& a, bool with_gamma) {
  add_model_options(c, a.model, a.model_file, a.model_lib);
  c->add_option("--variant", a.variant,
                "plant variant: a phase (right_ssp), or <phase>_free_<joint> / <phase>_locked_<joint> "
                "for a joint that is passive from t = 0")
      ->capture_default_str();
  if (with_gamma) add_number_option(c, "--gamma", a.gamma, "R = γ I (Q = I; 1e-20 … 1e20)")->capture_default_str();
  add_number_option(c, "--ssp", a.ssp, "SSP duration t_f, s (0.01 … 10; a designed gait's own by default)")
      ->capture_default_str()
      ->each([&a](const std::string&) { a.ssp_given = true; });
  c->add_option("--gait", a.gait_file,
                "gait file (TOML: the phase's boundary conditions, or a designed gait from `bipedlqr gait design`; "
                "`bipedlqr gait --write-template`); default: the thesis' Table 4, for models with its joint names");
  add_number_option(c, "--step", a.step, "regulator step Δ, s (≥ 1e-4, divides t_f into at most 10⁴ steps)")
      ->capture_default_str();
  c->add_option("--reference", a.reference, "interpolated | held | polynomial (a designed gait's default)")
      ->capture_default_str()
      ->each([&a](const std::string&) { a.reference_given = true; });
  c->add_option("--operating-torque", a.torque,
                "inverse-dynamics (physical) | gravity | zero | thesis (the thesis' sign-flipped torque its "
                "published gains use)")
      ->capture_default_str();
  c->add_option("--controller", a.controller,
                "full (LQR on the full-order model) | reduced (free variants) | tvlqr (time-varying LQR along the "
                "SSP, a gain every --period) | mpc (receding-horizon MPC under --torque-limit, on tvlqr's model)")
      ->capture_default_str();
  add_number_option(c, "--period", a.period,
                    "--controller tvlqr|mpc: the control period h, s (dividing the SSP; gains and inputs are held "
                    "over it)")
      ->capture_default_str()
      ->each([&a](const std::string&) { a.period_given = true; });
  c->add_option("--terminal", a.terminal,
                "--controller tvlqr: the horizon's terminal weight, dare (the last knot's DARE solution) | zero")
      ->capture_default_str()
      ->each([&a](const std::string&) { a.terminal_given = true; });
  add_number_option(c, "--horizon", a.horizon,
                    "--controller mpc: the horizon, s (a whole number of --period; shrinks at the SSP's end)")
      ->capture_default_str()
      ->each([&a](const std::string&) { a.horizon_given = true; });
  add_number_option(c, "--resolve-period", a.resolve_period,
                    "--controller mpc: the time between solves, s (a whole number of --period; default --period)");
  add_list_option(c, "--schedule", a.schedule,
                  "comma-separated linearization times, s, from 0, increasing; each controller acts from its time")
      ->capture_default_str();
  c->add_option("--fault", a.faults,
                "free:<joint>@<t>, locked:<joint>@<t> or repair:<joint>@<t>: the joint's actuator fails (or is "
                "repaired) at t s; repeatable, in time order, one failed joint at a time");
  c->add_flag("--feedforward", a.feedforward, "add the operating torque u* to K(r − x)");
  add_number_option(c, "--torque-limit", a.torque_limit, "actuator saturation |u| ≤ limit, N·m (default: none)");
  c->add_option("--integrator", a.integrator, "rodas | bdf | dopri5 | rk4")->capture_default_str();
  add_number_option(c, "--dt", a.dt, "rk4's fixed step, s (default 1e-4; at most 5·10⁵ steps a run)");
  c->add_option("--on-failure", a.on_failure,
                "stop | continue: after a fall, end the run or integrate on to t_f (the PI then covers the whole "
                "SSP; the first failure is still reported)")
      ->capture_default_str();
  c->add_option("--fall-detection", a.fall_detection,
                "on | off: end the run (or mark it failed) when the model's trunk tilts past 1 rad or its lower end, "
                "the hip, drops below --min-hip-height")
      ->capture_default_str();
  add_number_option(c, "--min-hip-height", a.min_hip_height,
                    "fall criterion: the hip height below which the biped has fallen, m (default: half the model's "
                    "standing hip height)");
  c->add_option("--ground", a.ground,
                "rigid | compliant: the ground under every point but the stance foot; rigid lets them pass "
                "through it (reported only), compliant holds them up with a spring, a damper and friction")
      ->capture_default_str();
  const CompliantGround g;
  add_number_option(c, "--ground-stiffness", a.ground_stiffness,
                    "the compliant ground's stiffness k, N/m (default " + format_number(g.stiffness) + ")");
  add_number_option(c, "--ground-damping", a.ground_damping,
                    "the compliant ground's damping c, N·s/m (default " + format_number(g.damping) + ")");
  add_number_option(c, "--ground-friction", a.ground_friction,
                    "the compliant ground's friction coefficient μ (default " + format_number(g.friction) + ")");
}

namespace {

FaultEvent parse_fault(const std::string& text, const gait::StepGrid& grid) {
  const auto colon = text.find(':'), at = text.find('@');
  if (colon == std::string::npos || at == std::string::npos || at < colon)
    throw InvalidArgument("--fault: '" + text + "' is not free:<joint>@<t>, locked:<joint>@<t> or repair:<joint>@<t>");
  FaultEvent f;
  f.kind = parse_fault_kind(text.substr(0, colon), "--fault");
  f.joint = text.substr(colon + 1, at - colon - 1);
  if (f.joint.empty()) throw InvalidArgument("--fault: '" + text + "' names no joint");
  f.time = parse_gait_time(text.substr(at + 1), "--fault (time)", grid);
  return f;
}

}  // namespace

ExperimentSpec make_spec(const ExperimentArgs& a) {
  ExperimentSpec s;
  s.model = a.model;
  const Model& m = find_model(a.model);
  const Variant& v = find_variant(m, a.variant);
  s.phase = v.phase;
  s.gait = gait_conditions_for(m, s.phase, a.gait_file);
  s.next_gait = next_gait_conditions_for(m, s.phase, a.gait_file);
  const gait::StepGrid grid = parse_ssp_and_step(ssp_for_gait(s.gait, a.ssp, a.ssp_given), a.step);
  s.ssp = grid.duration;
  s.step = parse_number(a.step, "--step");
  s.gamma = parse_number(a.gamma, "--gamma", kWeight);
  s.torque = parse_operating_torque(a.torque, "--operating-torque");
  s.reference = gait::parse_reference_mode(a.reference, "--reference");
  if (s.gait.is_bezier() && !a.reference_given) s.reference = gait::ReferenceMode::polynomial;
  s.integrator.kind = parse_integrator(a.integrator, "--integrator");
  s.on_failure = parse_on_failure(a.on_failure, "--on-failure");
  if (a.fall_detection != "on" && a.fall_detection != "off")
    throw InvalidArgument("--fall-detection: '" + a.fall_detection + "' is not one of on, off");
  s.detect_falls = a.fall_detection == "on";
  if (!a.min_hip_height.empty()) s.min_hip_height = parse_number(a.min_hip_height, "--min-hip-height", kPositive);
  s.feedforward = a.feedforward;
  const GroundKind ground = parse_ground_kind(a.ground, "--ground");
  if (ground == GroundKind::compliant) {
    CompliantGround g;
    if (!a.ground_stiffness.empty()) g.stiffness = parse_number(a.ground_stiffness, "--ground-stiffness", kPositive);
    if (!a.ground_damping.empty()) g.damping = parse_number(a.ground_damping, "--ground-damping", kPositive);
    if (!a.ground_friction.empty()) g.friction = parse_number(a.ground_friction, "--ground-friction", kPositive);
    check_compliant_ground(g, "--ground compliant");
    s.ground = g;
  } else {
    for (const auto& [option, text] :
         {std::pair<const char*, const std::string&>{"--ground-stiffness", a.ground_stiffness},
          {"--ground-damping", a.ground_damping},
          {"--ground-friction", a.ground_friction}})
      if (!text.empty())
        throw InvalidArgument(std::string(option) + ": applies to --ground compliant (the ground is " + a.ground + ")");
  }
  if (!a.torque_limit.empty()) s.torque_limit = parse_number(a.torque_limit, "--torque-limit", kPositive);
  s.schedule.clear();
  for (const std::string& item : split(a.schedule, ',')) {
    const double t = parse_gait_time(item, "--schedule", grid);
    if (s.schedule.empty() && t != 0)
      throw InvalidArgument("--schedule: the first time must be 0 (got " + item + "): a controller acts from t = 0");
    if (!s.schedule.empty() && !(t > s.schedule.back()))
      throw InvalidArgument("--schedule: the times must increase (" + item + " s after " +
                            format_number(s.schedule.back()) + " s)");
    s.schedule.push_back(t);
  }
  if (v.kind != VariantKind::full) {
    const std::string joint = v.passive_names[0];
    if (v.num_passive != 1) throw InvalidArgument("--variant: simulate supports single-joint passive variants");
    s.faults.push_back({0.0, v.kind == VariantKind::free ? FaultKind::free : FaultKind::locked, joint, {}});
    if (v.kind == VariantKind::locked) s.controller_variant = a.variant;  // a 4-DOF design for the locked plant
  }
  if (!a.faults.empty() && !s.faults.empty()) throw InvalidArgument("--fault: the variant already has a passive joint");
  for (const std::string& f : a.faults) s.faults.push_back(parse_fault(f, grid));
  if (!a.dt.empty()) {
    if (s.integrator.kind != IntegratorKind::rk4)
      throw InvalidArgument("--dt: the fixed step applies to --integrator rk4 only (the others adapt their step)");
    s.integrator.step = parse_number(a.dt, "--dt", kPositive);
    // Each step instant, switch and fault cuts the run into a stretch that rk4 covers in
    // ceil(length/dt) steps; a cut adds at most one, so this bounds the run's steps from above.
    const double steps = grid.count * std::ceil(grid.step / s.integrator.step - 1e-9) +
                         static_cast<double>(s.schedule.size() + s.faults.size());
    if (steps > kMaxRunSteps)
      throw InvalidArgument("--dt: " + a.dt + " s needs about " + format_number(steps, 3) +
                            " rk4 steps over t_f = " + format_number(grid.duration) +
                            " s, more than a run's budget of " + std::to_string(kMaxRunSteps) + " steps");
  }
  if (a.controller == "reduced") {
    if (s.faults.empty() || s.faults[0].kind != FaultKind::free)
      throw InvalidArgument("--controller reduced needs a free joint (a free variant or --fault free:<joint>@<t>)");
    s.controller_variant = s.phase + "_free_" + s.faults[0].joint;
    s.reduced = true;
  } else if (a.controller == "tvlqr") {
    s.controller_kind = ControllerKind::tvlqr;
    if (s.schedule.size() != 1)
      throw InvalidArgument("--schedule: --controller tvlqr has a gain every --period; it takes no schedule");
    if (s.torque == OperatingTorque::thesis)
      throw InvalidArgument(
          "--operating-torque thesis: exists only at the step instants kΔ; --controller tvlqr "
          "needs the torque at every --period (use inverse-dynamics, gravity or zero)");
    if (v.kind == VariantKind::free)
      throw InvalidArgument(
          "--controller tvlqr: designs on the full-order model; a free variant's passive joint "
          "is not actuated (give the full phase and a --fault, or --controller reduced)");
  } else if (a.controller != "full" && a.controller != "mpc") {
    throw InvalidArgument("--controller: '" + a.controller + "' is not one of full, reduced, tvlqr, mpc");
  }
  if (a.controller == "mpc") {
    s.controller_kind = ControllerKind::mpc;
    if (s.schedule.size() != 1)
      throw InvalidArgument("--schedule: --controller mpc solves every --resolve-period; it takes no schedule");
    if (s.torque == OperatingTorque::thesis)
      throw InvalidArgument(
          "--operating-torque thesis: exists only at the step instants kΔ; --controller mpc "
          "needs the torque at every --period (use inverse-dynamics, gravity or zero)");
    if (v.kind != VariantKind::full)
      throw InvalidArgument(
          "--controller mpc: reads the phase's full state; give the phase as --variant (and a "
          "--fault for a passive joint)");
    s.mpc_horizon = parse_number(a.horizon, "--horizon", kPositive);
    if (!a.resolve_period.empty()) s.mpc_resolve_period = parse_number(a.resolve_period, "--resolve-period", kPositive);
  } else if (a.horizon_given || !a.resolve_period.empty()) {
    throw InvalidArgument(std::string(a.horizon_given ? "--horizon" : "--resolve-period") +
                          ": applies to --controller mpc (the controller is " + a.controller + ")");
  }
  if (a.controller != "tvlqr" && a.controller != "mpc" && (a.period_given || a.terminal_given))
    throw InvalidArgument(std::string(a.period_given ? "--period" : "--terminal") +
                          ": applies to --controller tvlqr or mpc (the controller is " + a.controller + ")");
  s.control_period = parse_number(a.period, "--period", kPositive);
  s.terminal = tvlqr::parse_terminal_weight(a.terminal, "--terminal");
  if (s.controller_kind != ControllerKind::lqr) tvlqr::periods_in(s.ssp, s.control_period, "--period");
  return s;
}

std::string controller_text(const ExperimentResult& r) {
  const ExperimentSpec& s = r.spec;
  const std::string variant = s.controller_variant.empty() ? s.phase : s.controller_variant;
  std::string label;
  if (s.controller_kind == ControllerKind::lqr) {
    label = report::controller_label(s.reduced, variant, s.gamma, s.schedule);
  } else {
    label = std::string(to_string(s.controller_kind)) + " (" + variant + "), γ = " + format_number(s.gamma, 4) +
            ", h = " + format_number(s.control_period, 4) + " s, terminal " + tvlqr::to_string(s.terminal);
    if (s.controller_kind == ControllerKind::mpc)
      label += ", horizon " + format_number(s.mpc_horizon, 4) + " s" +
               (s.torque_limit ? ", |u| ≤ " + format_number(*s.torque_limit, 4) + " N·m" : ", no torque limit");
  }
  if (!s.q_by_state.empty() || !s.r_by_input.empty()) label += ", weighted Q/R";
  return label;
}

namespace {
report::PlotOptions plot_options(const ExperimentResult& r, const std::string& title) {
  report::PlotOptions o;
  o.title = title;
  o.faults = r.spec.faults;
  o.controller = controller_text(r);
  return o;
}
}  // namespace

std::string trajectory_csv(const ExperimentResult& r) { return report::trajectory_csv(r.sim.trajectory); }

std::string error_plot_svg(const ExperimentResult& r, const std::string& title) {
  return report::render_joint_errors(r.sim, plot_options(r, title));
}

std::pair<std::string, std::string> stick_svgs(const ExperimentResult& r, const std::string& title) {
  const Model& m = find_model(r.spec.model);
  const report::PlotOptions o = plot_options(r, title);
  return {report::render_stick_sequence(m, r.spec.phase, r.sim, o),
          report::render_final_pose(m, r.spec.phase, r.sim, o)};
}

std::vector<std::pair<std::string, std::string>> run_svg_files(const ExperimentResult& r, const std::string& prefix,
                                                               const std::string& title) {
  auto [sequence, pose] = stick_svgs(r, title);
  return {{prefix + "errors.svg", error_plot_svg(r, title)},
          {prefix + "stick_sequence.svg", std::move(sequence)},
          {prefix + "final_pose.svg", std::move(pose)}};
}

void write_run_svgs(const ExperimentResult& r, report::OutputSet& set, const std::string& prefix,
                    const std::string& title) {
  for (const auto& [name, text] : run_svg_files(r, prefix, title)) set.write(name, text);
}

nlohmann::json summary_json(const ExperimentResult& r) { return experiment_json(r); }

}  // namespace bipedlqr::cli
