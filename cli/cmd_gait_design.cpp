// bipedlqr gait design: a gait periodic through the impact, optimized with NLopt
// (runtime/gait_design/), checked by an open-loop re-simulation and a closed-loop walk with LQR,
// written as a gait file every command reads with --gait FILE.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

#include "cli/cli_common.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/gait/gait_file.h"
#include "runtime/gait_design/gait_design.h"
#include "runtime/gait_design/gait_verification.h"
#include "runtime/preset/thesis.h"
#include "runtime/walk/poincare.h"
#include "runtime/walk/walk_json.h"

namespace bipedlqr::cli {

namespace {

using gait_design::GaitDesignOptions;
using gait_design::GaitDesignResult;
using gait_design::GaitMargins;
using nlohmann::json;

struct GaitDesignArgs {
  std::string model = thesis::kModel, model_file, model_lib, phase = "right";
  std::string step_length = "0.4", duration, speed, degree = "5", objective = "torque";
  std::string torque_limit, friction = "0.6", min_normal_force, clearance = "0.02", landing_speed = "0.05";
  std::string samples = "40", starts = "4", seed = "1", max_evaluations = "600";
  std::string out, gamma = default_text(thesis::kGamma), verify_steps = "10", max_trunk_tilt = "1", free_joint;
  bool json_out = false;
};

GaitDesignOptions make_options(const GaitDesignArgs& a) {
  GaitDesignOptions o;
  o.model = a.model;
  if (a.phase != "right" && a.phase != "left")
    throw InvalidArgument("--phase: '" + a.phase + "' is not one of right, left");
  o.phase = a.phase + "_ssp";
  o.step_length = parse_number(a.step_length, "--step-length", kPositive);
  if (!a.duration.empty() && !a.speed.empty())
    throw InvalidArgument("--duration and --speed: give one (the duration is the step length over the speed)");
  if (!a.speed.empty()) {
    o.duration = o.step_length / parse_number(a.speed, "--speed", kPositive);
  } else if (!a.duration.empty()) {
    o.duration = parse_number(a.duration, "--duration", kPositive);
  }
  o.degree = static_cast<int>(parse_number(a.degree, "--degree", {3, 12, false, true}));
  o.objective = gait_design::parse_gait_objective(a.objective, "--objective");
  if (!a.torque_limit.empty()) o.torque_limit = parse_number(a.torque_limit, "--torque-limit", kPositive);
  o.friction = parse_number(a.friction, "--friction", kPositive);
  if (!a.min_normal_force.empty())
    o.min_normal_force = parse_number(a.min_normal_force, "--min-normal-force", kNonNegative);
  o.clearance = parse_number(a.clearance, "--clearance", kNonNegative);
  o.landing_speed = parse_number(a.landing_speed, "--landing-speed", kNonNegative);
  o.max_trunk_tilt = parse_number(a.max_trunk_tilt, "--max-trunk-tilt", kPositive);
  o.free_joint = a.free_joint;
  o.samples = static_cast<int>(parse_number(a.samples, "--samples", {4, 2000, false, true}));
  o.starts = static_cast<int>(parse_number(a.starts, "--starts", {1, 1000, false, true}));
  o.seed = static_cast<unsigned long long>(parse_number(a.seed, "--seed", {0, 1e15, false, true}));
  o.max_evaluations = static_cast<int>(parse_number(a.max_evaluations, "--max-evaluations", {1, 1e6, false, true}));
  gait_design::validate(o);
  return o;
}

// The closed-loop check: the gait walked with LQR (a new controller every Δ, the thesis' best
// schedule, with the feed-forward of the operating torque) through real impacts.
WalkSpec verification_walk(const GaitDesignResult& r, double gamma, int steps) {
  const GaitDesignOptions& o = r.options;
  ExperimentSpec s;
  s.model = o.model;
  s.phase = o.phase;
  s.gait = r.conditions;
  s.ssp = o.duration;
  const int intervals = std::max(1, static_cast<int>(std::lround(o.duration / 0.1)));
  s.step = o.duration / intervals;
  s.gamma = gamma;
  s.reference = gait::ReferenceMode::polynomial;
  s.schedule.clear();
  for (int k = 0; k < intervals; ++k) s.schedule.push_back(k * s.step);
  s.feedforward = true;
  if (!o.free_joint.empty()) {
    // The limping walk: the joint free from the start, the reduced controller of each phase's free
    // variant, each step its own gait.
    s.faults = {{0.0, FaultKind::free, o.free_joint, {}}};
    s.controller_variant = o.phase + "_free_" + o.free_joint;
    s.reduced = true;
    s.next_gait = r.next_conditions;
  }
  WalkSpec w;
  w.step = s;
  w.steps = steps;
  w.friction = o.friction;
  return w;
}

json margins_json(const GaitMargins& m) {
  return json{{"min_clearance_m", m.min_clearance_m},
              {"min_normal_force_n", m.min_normal_force_n},
              {"max_friction_ratio", std::isfinite(m.max_friction_ratio) ? json(m.max_friction_ratio) : json()},
              {"max_torque_ratio", m.max_torque_ratio},
              {"peak_torque_nm", m.peak_torque_nm},
              {"periodicity_error", m.periodicity_error},
              {"landing_velocity_m_s", m.landing_velocity_m_s},
              {"touchdown_error_m", m.touchdown_error_m},
              {"impulse_n_s", {m.impulse.x(), m.impulse.y()}},
              {"liftoff_velocity_m_s", m.liftoff_velocity_m_s}};
}

gait::GaitFile gait_file_of(const GaitDesignResult& r, std::optional<double> thesis_cost) {
  const GaitDesignOptions& o = r.options;
  gait::GaitFile f;
  f.phase = o.phase;
  f.conditions = r.conditions;
  if (r.next_conditions) {
    f.next_phase = find_variant(find_model(o.model), o.phase).touchdown_phase;
    f.next = r.next_conditions;
  }
  gait::GaitDesignRecord d;
  d.model = o.model;
  d.objective = gait_design::to_string(o.objective);
  d.free_joint = o.free_joint;
  d.feasible = r.feasible;
  const GaitMargins& m = r.margins;
  d.figures = {{"cost", m.cost},
               {"step_length_m", o.step_length},
               {"duration_s", o.duration},
               {"speed_m_s", o.step_length / o.duration},
               {"degree", o.degree},
               {"clearance_m", o.clearance},
               {"friction", o.friction},
               {"min_clearance_m", m.min_clearance_m},
               {"min_normal_force_n", m.min_normal_force_n},
               {"max_friction_ratio", m.max_friction_ratio},
               {"max_torque_ratio", m.max_torque_ratio},
               {"periodicity_error", m.periodicity_error},
               {"landing_velocity_m_s", m.landing_velocity_m_s},
               {"max_violation", r.max_violation},
               {"landing_speed_m_s", o.landing_speed},
               {"max_trunk_tilt_rad", o.max_trunk_tilt},
               {"samples", o.samples},
               {"max_evaluations", o.max_evaluations},
               {"seed", static_cast<double>(o.seed)},
               {"starts", o.starts},
               {"evaluations", r.evaluations}};
  if (o.torque_limit) d.figures.emplace_back("torque_limit_nm", *o.torque_limit);
  if (r.next_conditions) d.figures.emplace_back("passive_fit_error_rad", r.passive_fit_error);
  if (o.min_normal_force) d.figures.emplace_back("normal_force_margin_n", *o.min_normal_force);
  if (thesis_cost) d.figures.emplace_back("thesis_gait_cost", *thesis_cost);
  f.design = d;
  return f;
}

void print_margins(const char* title, const GaitMargins& m, bool limited) {
  std::printf(
      "%s: clearance above the profile ≥ %s m, normal force ≥ %s N, friction ratio ≤ %s, peak torque %s N·m%s, "
      "periodicity error %s, landing at %s m/s\n",
      title, format_number(m.min_clearance_m, 4).c_str(), format_number(m.min_normal_force_n, 5).c_str(),
      format_number(m.max_friction_ratio, 4).c_str(), format_number(m.peak_torque_nm, 4).c_str(),
      limited ? (" (" + format_number(100 * m.max_torque_ratio, 3) + " % of its limit)").c_str() : "",
      format_number(m.periodicity_error, 3).c_str(), format_number(m.landing_velocity_m_s, 4).c_str());
}

}  // namespace

Command add_gait_design_command(CLI::App& gait) {
  auto a = std::make_shared<GaitDesignArgs>();
  CLI::App* c = gait.add_subcommand(
      "design", "optimize a gait periodic through the impact (Bézier, NLopt SLSQP) and check it by re-simulation");
  add_model_options(c, a->model, a->model_file, a->model_lib);
  c->add_option("--phase", a->phase, "right | left: the support phase designed (the other walks its mirror)")
      ->capture_default_str();
  add_number_option(c, "--step-length", a->step_length, "L, m: the swing foot lands at (L, 0)")->capture_default_str();
  add_number_option(c, "--duration", a->duration, "T, s, the step's duration (default 0.8; 0.01 … 10)");
  add_number_option(c, "--speed", a->speed, "v, m/s: T = L / v instead of --duration");
  add_number_option(c, "--degree", a->degree, "Bézier degree M per joint (3 … 12)")->capture_default_str();
  c->add_option("--objective", a->objective,
                "torque (∫ uᵀu dt) | energy (positive mechanical work) | cot (cost of transport)")
      ->capture_default_str();
  add_number_option(c, "--torque-limit", a->torque_limit,
                    "|u| ≤ limit for every joint, N·m (default: the link table's torque_limit)");
  add_number_option(c, "--friction", a->friction, "μ: |F_t| ≤ μ F_n at the stance foot and the impact")
      ->capture_default_str();
  add_number_option(c, "--min-normal-force", a->min_normal_force,
                    "the stance foot's least normal force, N (default 10 % of the weight)");
  add_number_option(c, "--clearance", a->clearance, "c, m: the swing foot stays above 4c·s(1 − s), s = t/T")
      ->capture_default_str();
  add_number_option(c, "--landing-speed", a->landing_speed, "the swing foot's least downward speed at touchdown, m/s")
      ->capture_default_str();
  add_number_option(c, "--max-trunk-tilt", a->max_trunk_tilt,
                    "the trunk's largest tilt from vertical, rad (0 … π/2; the walk's fall criterion is 1)")
      ->capture_default_str();
  c->add_option("--free", a->free_joint,
                "a joint whose actuator has failed free: a limping gait of two steps, the joint following its zero "
                "dynamics (a joint of both phases)");
  add_number_option(c, "--samples", a->samples, "N: constraint and quadrature instants per step, even (4 … 2000)")
      ->capture_default_str();
  add_number_option(c, "--starts", a->starts, "multi-start points (1 … 1000)")->capture_default_str();
  add_number_option(c, "--seed", a->seed, "the random starts' seed")->capture_default_str();
  add_number_option(c, "--max-evaluations", a->max_evaluations, "SLSQP evaluations per start")->capture_default_str();
  add_number_option(c, "--gamma", a->gamma, "R = γ I of the closed-loop check's LQR")->capture_default_str();
  add_number_option(c, "--verify-steps", a->verify_steps,
                    "steps of the closed-loop check walk with LQR and its Poincaré analysis (0: none)")
      ->capture_default_str();
  c->add_option("--out", a->out, "write the gait file (TOML) here when the design is feasible");
  c->add_flag("--json", a->json_out, "print JSON");
  return {
      c, [a] {
        if (!a->out.empty()) check_output_file(a->out, "--out");
        resolve_model_source(a->model, a->model_file, a->model_lib);
        const GaitDesignOptions o = make_options(*a);
        const double gamma = parse_number(a->gamma, "--gamma", kWeight);
        const int verify_steps =
            static_cast<int>(parse_number(a->verify_steps, "--verify-steps", {0, 1000, false, true}));
        const GaitDesignResult r = gait_design::design_gait(o);
        const gait_design::GaitProblem problem(o);
        const bool limited =
            std::any_of(problem.torque_limits().begin(), problem.torque_limits().end(), [](double l) { return l > 0; });
        // The thesis' gait under the same objective, where the model walks it.
        std::optional<double> thesis_cost;
        if (o.free_joint.empty()) try {
            thesis_cost = problem.cost_of(
                gait::Gait(thesis::gait_conditions(find_model(o.model), o.phase), thesis::kSspDuration));
          } catch (const InvalidArgument&) {}
        std::optional<gait_design::OpenLoopCheck> replay;
        if (r.constraints_hold) replay = r.verification;
        std::optional<WalkResult> walk;
        std::optional<PoincareResult> poincare;
        std::string closed_loop_problem;  // why the closed-loop check did not walk every step
        if (r.feasible && verify_steps > 0) {
          const WalkSpec w = verification_walk(r, gamma, verify_steps);
          walk = Walker(w).walk();
          if (!walk->completed) closed_loop_problem = walk->failure;
          if (!walk->steps.empty() && walk->steps.front().touched_down &&
              walk->steps.front().failure_kind == WalkFailure::none) {
            const metrics::Trajectory& tr = walk->steps.front().run.trajectory;
            poincare = analyze_poincare(w, tr.state.row(tr.num_samples() - 1).transpose(),
                                        gait_design::verification_poincare_options());
            if (!poincare->stable)
              closed_loop_problem += std::string(closed_loop_problem.empty() ? "" : "; ") +
                                     (poincare->fixed_point_found ? "the periodic walk is not stable"
                                                                  : "no periodic walk: " + poincare->message);
          }
        }
        if (r.feasible && !a->out.empty())
          write_file(a->out, gait::gait_file_text(gait_file_of(r, thesis_cost),
                                                  "bipedlqr gait design: a gait periodic through the impact\n"
                                                  "(runtime/gait_design/); every command reads it with --gait FILE"));
        const std::string infeasible_why =
            r.feasible ? ""
            : !r.constraints_hold
                ? "the best start still violates a constraint by " + format_number(r.max_violation, 4) +
                      " (scaled: cm, weights, limits)"
                : "the optimizer's gait holds its constraints at the " + std::to_string(o.samples + 1) +
                      " instants, but its re-simulation breaks them between them: " + r.verification_failures +
                      " (more --samples)";
        if (a->json_out) {
          json j{{"model", o.model},
                 {"phase", o.phase},
                 {"objective", gait_design::to_string(o.objective)},
                 {"step_length_m", o.step_length},
                 {"duration_s", o.duration},
                 {"degree", o.degree},
                 {"friction", o.friction},
                 {"clearance_m", o.clearance},
                 {"torque_limit_nm", o.torque_limit ? json(*o.torque_limit) : json()},
                 {"min_normal_force_n_margin", o.min_normal_force ? *o.min_normal_force : 0.1 * problem.weight()},
                 {"landing_speed_m_s", o.landing_speed},
                 {"max_trunk_tilt_rad", o.max_trunk_tilt},
                 {"samples", o.samples},
                 {"starts", o.starts},
                 {"seed", o.seed},
                 {"max_evaluations", o.max_evaluations},
                 {"gamma", gamma},
                 {"verify_steps", verify_steps},
                 {"feasible", r.feasible},
                 {"constraints_hold", r.constraints_hold},
                 {"infeasible_reason", r.feasible ? json() : json(infeasible_why)},
                 {"closed_loop_ok", walk ? json(closed_loop_problem.empty()) : json()},
                 {"cost", r.margins.cost},
                 {"thesis_gait_cost", thesis_cost ? json(*thesis_cost) : json()},
                 {"max_violation", r.max_violation},
                 {"evaluations", r.evaluations},
                 {"best_start", r.best_start},
                 {"wall_time_s", r.wall_time_s},
                 {"out", r.feasible && !a->out.empty() ? json(a->out) : json()},
                 {"joint_names", r.conditions.joint_names},
                 {"bezier_rad", to_json(r.conditions.bezier)},
                 {"free_joint", o.free_joint.empty() ? json() : json(o.free_joint)},
                 {"passive_fit_error_rad", r.next_conditions ? json(r.passive_fit_error) : json()},
                 {"next_joint_names", r.next_conditions ? json(r.next_conditions->joint_names) : json()},
                 {"next_bezier_rad", r.next_conditions ? to_json(r.next_conditions->bezier) : json()}};
          j.update(margins_json(r.margins));
          json start_list = json::array();
          for (const auto& s : r.starts)
            start_list.push_back({{"start", s.start},
                                  {"evaluations", s.evaluations},
                                  {"cost", std::isfinite(s.cost) ? json(s.cost) : json()},
                                  {"max_violation", std::isfinite(s.max_violation) ? json(s.max_violation) : json()},
                                  {"feasible", s.feasible},
                                  {"status", s.status}});
          j["starts_run"] = start_list;
          j["open_loop"] = nullptr;
          if (replay) {
            j["open_loop"] = margins_json(replay->margins);
            j["open_loop"]["completed"] = replay->completed;
            j["open_loop"]["max_deviation"] = replay->max_deviation;
            j["open_loop"]["samples"] = replay->samples;
            j["open_loop"]["failures"] = r.verification_failures;
          }
          j["walk"] = walk ? walk_json(*walk) : json();
          j["poincare"] = poincare ? poincare_json(*poincare) : json();
          j["floquet_multipliers"] = poincare ? j["poincare"]["floquet_multipliers"] : json();
          std::cout << j.dump(2) << "\n";
        } else {
          std::printf("gait design on %s/%s: L = %s m in T = %s s (%s m/s), Bézier degree %d, objective %s\n",
                      o.model.c_str(), o.phase.c_str(), format_number(o.step_length).c_str(),
                      format_number(o.duration).c_str(), format_number(o.step_length / o.duration, 4).c_str(), o.degree,
                      gait_design::to_string(o.objective));
          if (!o.free_joint.empty())
            std::printf(
                "limping: %s free, a cycle of two steps (the cost is both's), its motion the zero dynamics; "
                "fitted to degree %d within %s rad\n",
                o.free_joint.c_str(), gait::kMaxBezierDegree, format_number(r.passive_fit_error, 3).c_str());
          std::printf("%s after %d evaluations over %d start%s (best: start %d) in %s s: cost %s%s\n",
                      r.feasible ? "feasible" : "INFEASIBLE", r.evaluations, o.starts, o.starts == 1 ? "" : "s",
                      r.best_start, format_number(r.wall_time_s, 3).c_str(), format_number(r.margins.cost, 6).c_str(),
                      thesis_cost ? (" (the thesis' gait: " + format_number(*thesis_cost, 6) + ")").c_str() : "");
          print_margins("design", r.margins, limited);
          if (replay) {
            std::printf("open-loop re-simulation with the feed-forward torques: %s, deviation from the gait ≤ %s\n",
                        replay->completed ? "completed" : replay->message.c_str(),
                        format_number(replay->max_deviation, 3).c_str());
            print_margins("re-simulated", replay->margins, limited);
          }
          if (walk)
            std::printf("closed loop (γ = %s, a controller every %s s): %d of %d steps%s%s\n",
                        format_number(gamma).c_str(), format_number(walk->spec.step.step).c_str(),
                        walk->steps_completed, verify_steps, walk->completed ? "" : ", then ",
                        walk->completed ? "" : walk->failure.c_str());
          if (poincare) {
            if (poincare->fixed_point_found)
              std::printf("Poincaré: fixed point found, spectral radius %s%s\n",
                          format_number(poincare->spectral_radius, 4).c_str(),
                          poincare->stable ? " (locally exponentially stable)" : " (not stable)");
            else
              std::printf("Poincaré: %s\n", poincare->message.c_str());
          }
          if (r.feasible && !a->out.empty()) std::printf("wrote %s\n", a->out.c_str());
        }
        if (!r.feasible) std::fprintf(stderr, "bipedlqr: gait design: infeasible: %s\n", infeasible_why.c_str());
        if (!closed_loop_problem.empty())
          std::fprintf(stderr,
                       "bipedlqr: gait design: warning: the closed-loop check with LQR (γ = %s) did not walk the gait: "
                       "%s\n",
                       format_number(gamma).c_str(), closed_loop_problem.c_str());
        return r.feasible ? 0 : 3;
      }};
}

}  // namespace bipedlqr::cli
