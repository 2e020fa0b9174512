#include "cli/walk_args.h"

#include <cmath>
#include <string>
#include <utility>

#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/fault/fault_walk_json.h"
#include "runtime/walk/walk_json.h"

namespace bipedlqr::cli {

void add_walk_options(CLI::App* c, WalkArgs& a, int default_steps) {
  a.steps = default_steps;
  add_number_option(c, "--steps", a.steps, "steps to walk (1 … 1000)", {1, 1000})->capture_default_str();
  c->add_option("--touchdown", a.touchdown,
                "event (the swing foot's height crosses zero downwards) | time (the thesis' switch at t_f)")
      ->capture_default_str();
  c->add_option("--dsp", a.dsp,
                "impact (the rigid plastic impact map) | reset (the thesis: each step starts on its reference)")
      ->capture_default_str();
  add_number_option(c, "--friction", a.friction,
                    "friction coefficient μ of the stance foot: a step whose |F_t|/F_n exceeds it slips (default: no "
                    "slip check; the ratio is reported)");
  add_number_option(c, "--min-step-fraction", a.min_step_fraction,
                    "touchdown counts from this fraction of t_f on, in (0, 1) (scuffing before it is ignored)")
      ->capture_default_str();
  add_number_option(c, "--max-overrun", a.max_overrun,
                    "a step may last up to t_f·(1 + this) waiting for touchdown (event), 0 … 10")
      ->capture_default_str();
}

void add_fault_tolerance_options(CLI::App* c, FaultToleranceArgs& a, bool per_walk) {
  const DetectionOptions d;
  const BrakeOptions b;
  const MjlsOptions m;
  const FaultWalkSpec w;
  if (per_walk) {
    c->add_option("--strategy", a.strategy,
                  "the reaction to a fault: none (the controller keeps running) | switch (per-mode LQR) | mjls "
                  "(Markov-jump gains) | switch+brakes | mjls+brakes (default: none)");
    c->add_option("--detect", a.detect,
                  "observer (the momentum observer's residual) | delay:<s> (told the true fault that long after)")
        ->capture_default_str();
    add_number_option(c, "--noise-q", a.noise_q, "sensor noise on every q, rad (standard deviation; default 0)");
    add_number_option(c, "--noise-qd", a.noise_qd, "sensor noise on every q̇, rad/s (default 0)");
    add_number_option(c, "--noise-seed", a.noise_seed, "seed of the sensor noise", kNonNegative)->capture_default_str();
  }
  add_number_option(c, "--detect-period", a.detect_period,
                    "sampling period of the sensors and the supervisor, s (default " + format_number(d.period) + ")");
  add_number_option(c, "--threshold", a.threshold,
                    "residual threshold, N·m, above the noise margin (default " + format_number(d.threshold) + ")");
  add_number_option(c, "--noise-margin", a.noise_margin,
                    "the residual's velocity-noise standard deviations added to the threshold (default " +
                        format_number(d.noise_margin) + ")");
  add_number_option(c, "--dwell", a.dwell,
                    "the residual stays above the threshold this long before a fault is declared, s (default " +
                        format_number(d.dwell) + ")");
  add_number_option(c, "--observer-gain", a.observer_gain,
                    "the momentum observer's gain K_O, 1/s (default " + format_number(d.observer_gain) + ")");
  add_number_option(c, "--lock-rate", a.lock_rate,
                    "a fault whose joint moves slower than this all through the dwell is 'locked', rad/s (default " +
                        format_number(d.lock_rate) + ")");
  add_number_option(c, "--blank", a.blank,
                    "the observer restarts this long after an impact or a brake's impulse, s (default " +
                        format_number(d.blank) + ")");
  add_number_option(c, "--brake-window", a.brake_window,
                    "brakes: lock a free joint within this of its reference angle, rad (default " +
                        format_number(b.lock_window) + ")");
  add_number_option(c, "--brake-release", a.brake_release,
                    "brakes: release when the locked angle is this far from the reference, rad (default " +
                        format_number(b.release_error) + ")");
  add_number_option(c, "--brake-guard", a.brake_guard,
                    "brakes: a swing-leg joint is locked only before (1 − this)·t_f (default " +
                        format_number(b.touchdown_guard) + ")");
  add_number_option(c, "--bumpless", a.bumpless,
                    "bumpless transfer: the command's step at a switch decays with this time constant, s; 0 switches "
                    "hard (default " +
                        format_number(w.bumpless_time) + ")");
  add_number_option(c, "--lock-bucket", a.lock_bucket,
                    "locked designs are made at the nearest multiple of this angle, rad (default " +
                        format_number(w.lock_bucket) + ")");
  add_number_option(c, "--mjls-fault-rate", a.mjls_fault_rate,
                    "MJLS: rate of leaving the full mode, 1/s (default " + format_number(m.fault_rate) + ")");
  add_number_option(c, "--mjls-brake-rate", a.mjls_brake_rate,
                    "MJLS with brakes: rate free → locked, 1/s (default " + format_number(m.brake_rate) + ")");
  add_number_option(c, "--mjls-release-rate", a.mjls_release_rate,
                    "MJLS with brakes: rate locked → free, 1/s (default " + format_number(m.release_rate) + ")");
}

WalkSpec make_walk_spec(WalkArgs a, bool without_faults) {
  if (a.gait_file == "thesis") a.gait_file.clear();
  if (a.on_failure != "stop")
    throw InvalidArgument("--on-failure: a walk ends at its first failure (only 'stop' applies)");
  if (without_faults) a.faults.clear();
  for (const std::string& f : a.faults)
    if (f.find("@step:") != std::string::npos)
      throw InvalidArgument("--fault '" + f +
                            "': @step:<k>:<t> is a fault walk's, which --controller reduced and a "
                            "passive --variant leave (their joint is passive from the first step); use --fault-step K");
  WalkSpec w;
  w.step = make_spec(a);
  if (w.step.controller_kind != ControllerKind::lqr && !w.step.faults.empty())
    throw InvalidArgument("--controller " + a.controller + ": a walk whose joint is passive from the first step (" +
                          a.variant +
                          ") runs LQR designs; the TV-LQR and the MPC are the healthy biped's, the nominal controller "
                          "of a fault walk: give the full phase and --fault");
  w.steps = a.steps;
  if (!without_faults) {
    const int fault_step = a.fault_step ? a.fault_step : 1;
    if (find_variant(find_model(w.step.model), a.variant).kind != VariantKind::full && fault_step != 1)
      throw InvalidArgument("--fault-step: a passive variant is passive from the first step; use --fault");
    w.fault_step = fault_step - 1;
    if (fault_step != 1 && a.faults.empty())
      throw InvalidArgument("--fault-step: there is no --fault to place in step " + std::to_string(fault_step));
    if (fault_step != 1 && w.step.reduced)
      throw InvalidArgument(
          "--fault-step: --controller reduced leaves the joint's motor idle from the first step (its design has no "
          "input there), so the fault cannot wait for step " +
          std::to_string(fault_step) + "; use --strategy switch for a controller that switches at the fault");
    if (fault_step > a.steps)
      throw InvalidArgument("--fault-step: step " + std::to_string(fault_step) + " is beyond the walk's " +
                            std::to_string(a.steps) + " steps");
  }
  w.touchdown = parse_touchdown_mode(a.touchdown, "--touchdown");
  w.dsp = parse_double_support_mode(a.dsp, "--dsp");
  if (!a.friction.empty()) w.friction = parse_number(a.friction, "--friction", kPositive);
  w.min_step_fraction = parse_number(a.min_step_fraction, "--min-step-fraction", {0, 1, true});
  if (!(w.min_step_fraction < 1))
    throw InvalidArgument("--min-step-fraction: must be below 1 (got " + a.min_step_fraction + ")");
  w.max_overrun = parse_number(a.max_overrun, "--max-overrun", {0, kMaxTouchdownOverrun});
  return w;
}

bool is_fault_walk(const WalkArgs& a) {
  if (!a.fault_tolerance.strategy.empty()) return true;
  if (a.faults.empty() || a.controller == "reduced") return false;
  return find_variant(find_model(a.model), a.variant).kind == VariantKind::full;
}

void apply_fault_tolerance(const FaultToleranceArgs& a, FaultWalkSpec& s) {
  DetectionOptions& d = s.detection;
  auto set = [](const std::string& text, const char* option, double& value, const NumberRange& range) {
    if (!text.empty()) value = parse_number(text, option, range);
  };
  set(a.detect_period, "--detect-period", d.period, {0, 0.1, true});
  set(a.threshold, "--threshold", d.threshold, kPositive);
  set(a.noise_margin, "--noise-margin", d.noise_margin, kNonNegative);
  set(a.dwell, "--dwell", d.dwell, kPositive);
  set(a.observer_gain, "--observer-gain", d.observer_gain, kPositive);
  set(a.lock_rate, "--lock-rate", d.lock_rate, kPositive);
  set(a.blank, "--blank", d.blank, kNonNegative);
  set(a.brake_window, "--brake-window", s.brakes.lock_window, kPositive);
  set(a.brake_release, "--brake-release", s.brakes.release_error, kPositive);
  set(a.brake_guard, "--brake-guard", s.brakes.touchdown_guard, {0, 1});
  set(a.bumpless, "--bumpless", s.bumpless_time, {0, 10});
  set(a.lock_bucket, "--lock-bucket", s.lock_bucket, {0, 1, true});
  set(a.mjls_fault_rate, "--mjls-fault-rate", s.mjls.fault_rate, {0, 1e6});
  set(a.mjls_brake_rate, "--mjls-brake-rate", s.mjls.brake_rate, {0, 1e6});
  set(a.mjls_release_rate, "--mjls-release-rate", s.mjls.release_rate, {0, 1e6});
  if (!(s.brakes.touchdown_guard < 1)) throw InvalidArgument("--brake-guard: must be below 1");
  check_detection_options(d, "--detect-period, --dwell, --observer-gain");
}

void check_fault_walk_start(const WalkArgs& a) {
  const Variant& v = find_variant(find_model(a.model), a.variant);
  if (v.kind != VariantKind::full)
    throw InvalidArgument("--variant: a fault walk starts on a support phase's full model (" + std::string(v.phase) +
                          "), its faults given by --fault; " + a.variant +
                          " makes the joint passive from the first step, a walk without --strategy");
  if (a.controller == "reduced")
    throw InvalidArgument(
        "--controller reduced: a fault walk's controllers after a detection are the strategy's "
        "(switch designs the reduced controller of a free joint when the fault is detected); drop "
        "--controller, or give the nominal controller before it: full, tvlqr or mpc");
}

FaultWalkSpec make_fault_walk_spec(const WalkArgs& a) {
  check_fault_walk_start(a);
  FaultWalkSpec s;
  s.walk = make_walk_spec(a, true);
  const FaultToleranceArgs& ft = a.fault_tolerance;
  s.strategy = ft.strategy.empty() ? FaultStrategy::none : parse_fault_strategy(ft.strategy, "--strategy");
  parse_detection(ft.detect, s.detection, "--detect");
  if (!ft.noise_q.empty()) s.detection.noise_q = parse_number(ft.noise_q, "--noise-q", {0, 1});
  if (!ft.noise_qd.empty()) s.detection.noise_qd = parse_number(ft.noise_qd, "--noise-qd", {0, 10});
  s.detection.seed = ft.noise_seed;
  apply_fault_tolerance(ft, s);
  if (a.fault_step > a.steps)
    throw InvalidArgument("--fault-step: step " + std::to_string(a.fault_step) + " is beyond the walk's " +
                          std::to_string(a.steps) + " steps");
  for (const std::string& text : a.faults) {
    WalkFault f = parse_walk_fault(text, "--fault");
    if (a.fault_step > 0 && f.step >= 0)
      throw InvalidArgument("--fault-step: applies to a fault given with a bare time, not to '" + text +
                            "', which names its step");
    if (a.fault_step > 0) f.step = a.fault_step - 1;
    s.faults.push_back(f);
  }
  {
    Walker walker(s.walk);
    try {
      check_walk_faults(s.faults, failable_joints(walker), s.walk.steps, s.walk.step.ssp, s.walk.max_overrun);
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(std::string("--fault: ") + e.what());
    }
  }
  return s;
}

void add_walk_command_options(CLI::App* c, WalkArgs& a) {
  add_experiment_options(c, a);
  add_walk_options(c, a, 10);
  add_number_option(c, "--fault-step", a.fault_step,
                    "the step (from 1) in which a --fault given as <kind>:<joint>@<t> happens, t s into it (default: "
                    "t is the walk's time)",
                    {1, 1000});
  add_fault_tolerance_options(c, a.fault_tolerance, true);
  c->add_flag("--poincare", a.poincare,
              "find the fixed point of the step-to-step map (Newton) and print its Floquet multipliers");
}

namespace {

// A walk without faults tolerates nothing: an option of the fault tolerance given to it would
// change nothing, so it is refused rather than ignored.
void refuse_fault_tolerance_options(const FaultToleranceArgs& ft) {
  const std::pair<const char*, const std::string*> options[] = {
      {"--noise-q", &ft.noise_q},
      {"--noise-qd", &ft.noise_qd},
      {"--detect-period", &ft.detect_period},
      {"--threshold", &ft.threshold},
      {"--noise-margin", &ft.noise_margin},
      {"--dwell", &ft.dwell},
      {"--observer-gain", &ft.observer_gain},
      {"--lock-rate", &ft.lock_rate},
      {"--blank", &ft.blank},
      {"--brake-window", &ft.brake_window},
      {"--brake-release", &ft.brake_release},
      {"--brake-guard", &ft.brake_guard},
      {"--bumpless", &ft.bumpless},
      {"--lock-bucket", &ft.lock_bucket},
      {"--mjls-fault-rate", &ft.mjls_fault_rate},
      {"--mjls-brake-rate", &ft.mjls_brake_rate},
      {"--mjls-release-rate", &ft.mjls_release_rate},
  };
  for (const auto& option : options)
    if (!option.second->empty())
      throw InvalidArgument(std::string(option.first) +
                            ": only a fault-tolerant walk reads it (--strategy, or --fault on the full variant "
                            "with the full, tvlqr or mpc controller)");
  if (ft.detect != "observer")
    throw InvalidArgument("--detect: only a fault-tolerant walk reads it (--strategy, or --fault on the full variant)");
}

}  // namespace

WalkRun run_walk(const WalkArgs& a) {
  WalkRun run;
  if (is_fault_walk(a)) {
    if (a.poincare)
      throw InvalidArgument(
          "--poincare: the step-to-step map of a supervised walk with faults is not built; "
          "run --poincare on the walk without --fault and --strategy");
    run.fault_spec = make_fault_walk_spec(a);
    run.fault = run_fault_walk(*run.fault_spec);
    return run;
  }
  refuse_fault_tolerance_options(a.fault_tolerance);
  const WalkSpec spec = make_walk_spec(a);
  Walker walker(spec);
  run.plain = walker.walk();
  const WalkResult& w = run.plain;
  if (a.poincare) {
    std::optional<PoincareResult>& p = run.poincare;
    if (w.steps.empty() || !w.steps.front().touched_down || w.steps.front().failure_kind != WalkFailure::none) {
      p.emplace();
      p->residual = std::nan("");
      p->message = "not run: the walk's first step did not make a step (" + w.failure +
                   "), so there is no pre-impact state to start the search from";
    } else {
      const metrics::Trajectory& tr = w.steps.front().run.trajectory;
      p = analyze_poincare(spec, tr.state.row(tr.num_samples() - 1).transpose());
    }
  }
  return run;
}

nlohmann::json walk_run_json(const WalkRun& run) {
  if (run.fault) return fault_walk_json(*run.fault_spec, *run.fault);
  nlohmann::json j = walk_json(run.plain);
  if (const auto& p = run.poincare)
    j["poincare"] = poincare_json(*p), j["fixed_point_found"] = p->fixed_point_found,
    j["floquet_multipliers"] = j["poincare"]["floquet_multipliers"];
  return j;
}

}  // namespace bipedlqr::cli
