#include "cli/reproduce_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "cli/cli_common.h"
#include "cli/experiment.h"
#include "runtime/fault/fault_study.h"
#include "runtime/preset/thesis.h"
#include "runtime/report/json_values.h"
#include "runtime/walk/walk_figures.h"
#include "runtime/walk/walk_json.h"

namespace bipedlqr::cli {

namespace {

using thesis::StudyRun;
using thesis::ThesisStudy;

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
std::string sci(double v) { return std::isfinite(v) ? fmt("%.4g", v) : "–"; }

std::string outcome(const ExperimentResult& r) {
  if (r.sim.completed) return "completed";
  return std::string(r.sim.failure_kind == FailureKind::fall ? "fell" : "failed numerically") + " at " +
         fmt("%.3f", r.sim.failed_at) + " s";
}
std::string outcome(const StudyRun& r) { return outcome(r.run); }

// A PI figure: for a run that fell, over the instants it reached ("to K s") and, continued through
// the ground plane as the thesis' runs were, over the whole SSP.
std::string pi_cell(const StudyRun& r, bool position, bool actuated = false) {
  auto value = [&](const ExperimentResult& x) {
    const auto& pi = actuated ? x.score.metrics->subset : x.score.metrics->all;
    return sci(position ? pi.position : pi.velocity);
  };
  if (!r.run.score.metrics) return "–";
  if (r.run.sim.completed) return value(r.run);
  std::string cell = value(r.run) + " (to " + fmt("%.1f", r.run.score.scored_duration) + " s)";
  if (r.continued && r.continued->score.metrics)
    cell += "; " + value(*r.continued) + " continued to " + fmt("%.1f", r.continued->score.scored_duration) + " s";
  return cell;
}
std::string swing_foot_cell(const ExperimentResult& r) {
  return r.score.swing_foot_error_m ? fmt("%.4f", *r.score.swing_foot_error_m) : "–";
}

// The time a run's torque spends above `limit` and at it (within 1e-9 relative: a saturated run
// clipped there, or an MPC holding its constraint), s: the trapezoid-free sum of the sample
// intervals that start there.
std::pair<double, double> time_above_and_at(const metrics::Trajectory& tr, double limit) {
  double above = 0, at = 0;
  for (Eigen::Index i = 0; i + 1 < tr.time.size(); ++i) {
    const double dt = tr.time(i + 1) - tr.time(i);
    const double peak = tr.torque.cols() ? tr.torque.row(i).cwiseAbs().maxCoeff() : 0.0;
    if (peak > limit * (1 + 1e-9))
      above += dt;
    else if (peak >= limit * (1 - 1e-9))
      at += dt;
  }
  return {above, at};
}
std::pair<double, double> time_above_and_at(const ExperimentResult& r, double limit) {
  return time_above_and_at(r.sim.trajectory, limit);
}

// A walk of section 13: the figures its table and JSON give, over every step it ran (a failed
// step's up to its failure).
struct WalkFigures {
  double pi_position_mean = NAN, pi_velocity_mean = NAN, pi_position_total = NAN;  // over the steps with a PI
  double peak = 0, above = 0, at = 0;
};
WalkFigures walk_figures(const WalkResult& w, double limit) {
  WalkFigures f;
  int scored = 0;
  double position = 0, velocity = 0;
  for (const WalkStep& s : w.steps) {
    if (s.pi) ++scored, position += s.pi->position, velocity += s.pi->velocity;
    if (s.peak_torque.size()) f.peak = std::max(f.peak, s.peak_torque.maxCoeff());
    const auto [above, at] = time_above_and_at(s.run.trajectory, limit);
    f.above += above, f.at += at;
  }
  if (scored > 0)
    f.pi_position_total = position, f.pi_position_mean = position / scored, f.pi_velocity_mean = velocity / scored;
  return f;
}

json run_json(const StudyRun& r) {
  json o = summary_json(r.run);
  if (!r.label.empty()) o["label"] = r.label;
  o["continued"] = r.continued ? summary_json(*r.continued) : json(nullptr);
  return o;
}
json runs_json(const std::vector<StudyRun>& runs) {
  json a = json::array();
  for (const StudyRun& r : runs) a.push_back(run_json(r));
  return a;
}

json gain_json(const LqrDesign& d) {
  return {{"K", to_json(d.care.K)},
          {"state_names", d.linear.state_names},
          {"input_names", d.linear.input_names},
          {"nres", d.care.nres},
          {"method", to_string(d.care.method)},
          {"closed_loop_eigenvalues", to_json(d.care.closed_loop_eigenvalues)}};
}

class Markdown {
 public:
  void h2(const std::string& s) { md_ << "\n## " << s << "\n\n"; }
  void p(const std::string& s) { md_ << s << "\n\n"; }
  std::ostringstream& out() { return md_; }
  std::string str() const { return md_.str(); }

  // A gain in the thesis' layout: states θ5, θ3, θ2, θ1, θ4 (left knee, left hip, right hip, right
  // knee, right ankle) then their rates, rows in the same joint order.
  void gain(const LqrDesign& d) {
    const std::vector<std::string> order{"left_knee", "left_hip", "right_hip", "right_knee", "right_ankle"};
    std::vector<int> rows, cols;
    for (const auto& jn : order)
      for (size_t i = 0; i < d.linear.input_names.size(); ++i)
        if (d.linear.input_names[i] == jn) rows.push_back(static_cast<int>(i));
    for (const char* pre : {"q:", "qd:"})
      for (const auto& jn : order)
        for (size_t c = 0; c < d.linear.state_names.size(); ++c)
          if (d.linear.state_names[c] == pre + jn) cols.push_back(static_cast<int>(c));
    md_ << "| |";
    for (int c : cols) md_ << " " << d.linear.state_names[c] << " |";
    md_ << "\n|---|";
    for (size_t c = 0; c < cols.size(); ++c) md_ << "---:|";
    md_ << "\n";
    for (int r : rows) {
      md_ << "| " << d.linear.input_names[r] << " |";
      for (int c : cols) md_ << " " << fmt("%.4g", d.care.K(r, c)) << " |";
      md_ << "\n";
    }
    md_ << "\nnres " << sci(d.care.nres) << ", method " << to_string(d.care.method) << "; closed-loop eigenvalues:";
    for (long i = 0; i < d.care.closed_loop_eigenvalues.size(); ++i)
      md_ << " " << fmt("%.4g", d.care.closed_loop_eigenvalues[i].real())
          << (d.care.closed_loop_eigenvalues[i].imag() != 0 ? fmt("%+.3gi", d.care.closed_loop_eigenvalues[i].imag())
                                                            : "");
    md_ << "\n\n";
  }

 private:
  std::ostringstream md_;
};

// The run of a γ sweep at (t_f, γ), or null.
const StudyRun* sweep_run(const ThesisStudy& st, double ssp, double gamma) {
  for (const StudyRun& r : st.gamma_sweep)
    if (r.run.spec.ssp == ssp && r.run.spec.gamma == gamma) return &r;
  return nullptr;
}
const StudyRun* reduced_run(const ThesisStudy& st, double gamma) {
  for (const StudyRun& r : st.free_reduced)
    if (r.run.spec.gamma == gamma) return &r;
  return nullptr;
}

}  // namespace

ReproduceReport render_reproduce(const ThesisStudy& st) {
  ReproduceReport out;
  Markdown M;
  json& J = out.json;
  const Model& model = find_model(st.model);
  const IntegratorOptions integrator;

  M.out() << "# bipedlqr reproduce — Leines (2010), chapter 4\n\n";
  M.out() << "Model `" << model.name << "` (link table `" << model.link_table << "`, FNV-1a 64 `" << model.content_hash
          << "`). Thesis settings unless a section says otherwise (runtime/preset/thesis.h): Q = I, R = γI, one "
             "controller linearized at t = 0 with the `thesis` operating torque (u* = −(D q̈* + C q̇* + g) on the "
             "sampled gait), the Table 6 samples every "
          << thesis::kStep
          << " s presented by linear interpolation, no feed-forward, x(0) = x*(0) (first sample, at rest), "
             "integrator "
          << to_string(integrator.kind) << " (rtol " << sci(integrator.rtol) << ", atol " << sci(integrator.atol)
          << "). PI = Σ_k Σ_j e_j(t_k)² in degrees (eq. 35) at t_k = kΔ. A run fails when the state is non-finite or "
             "exploding (a numerical failure), the torso tilts beyond 1 rad or the hip drops below "
          << thesis::kMinHipHeight
          << " m (a fall). For a run that fell the PI is given over the instants it reached and, continued to t_f "
             "through the ground plane as the thesis' runs were (its tables score such runs over the whole SSP), over "
             "the whole SSP."
          << (st.quick ? " **Quick mode: a reduced set of stages.**" : "") << "\n";
  J["model"] = st.model;
  J["quick"] = st.quick;

  M.h2("1. The right-SSP gait (Table 6), t_f = 0.9 s, Δ = 0.1 s");
  {
    const gait::GaitSamples& s = st.gait;
    M.p("Positions (rad) and velocities (rad/s) as backward differences of the positions, zero at t = 0, as the "
        "thesis tabulates them.");
    M.out() << "| t (s) |";
    for (const auto& n : s.joint_names) M.out() << " " << n << " |";
    for (const auto& n : s.joint_names) M.out() << " d " << n << " |";
    M.out() << "\n|---|";
    for (int c = 0; c < 2 * s.num_joints(); ++c) M.out() << "---:|";
    M.out() << "\n";
    for (long k = 0; k < s.times.size(); ++k) {
      M.out() << "| " << fmt("%.1f", s.times[k]) << " |";
      for (int c = 0; c < s.num_joints(); ++c) M.out() << " " << fmt("%.4f", s.position(k, c)) << " |";
      for (int c = 0; c < s.num_joints(); ++c) M.out() << " " << fmt("%.4f", s.backward_velocity(k, c)) << " |";
      M.out() << "\n";
    }
    J["gait"] = gait_json(st.model, "right_ssp", s);
  }

  M.h2("2. Gains at t = 0, γ = 10⁻⁷ (thesis Fig. 31 and Fig. 42), thesis layout");
  M.p("Fully actuated, K 5×10:");
  M.gain(st.gain_full);
  M.p("Under-actuated, left knee free, reduced model (eq. 23–25), K 4×8:");
  M.gain(st.gain_reduced);
  J["gains"] = {{"full", gain_json(st.gain_full)}, {"reduced_left_knee", gain_json(st.gain_reduced)}};

  M.h2("3. Effect of γ, fully actuated (thesis Fig. 19 / Table 8 for 0.9 s, Fig. 27 / Table 10 for 1.8 s)");
  M.out() << "| t_f (s) | γ | outcome | PI position | PI velocity | peak |e| (deg) | swing foot error (m) "
             "|\n|---|---|---|---:|---:|---:|---:|\n";
  for (const StudyRun& r : st.gamma_sweep) {
    const ExperimentResult& x = r.run;
    M.out() << "| " << x.spec.ssp << " | " << sci(x.spec.gamma) << " | " << outcome(r) << " | " << pi_cell(r, true)
            << " | " << pi_cell(r, false) << " | "
            << (x.score.metrics ? fmt("%.3f", x.score.metrics->peak_position_error_deg.maxCoeff()) : "–") << " | "
            << swing_foot_cell(x) << " |\n";
  }
  M.out() << "\n";
  J["gamma_sweep_full"] = runs_json(st.gamma_sweep);

  M.h2(
      "4. A second controller at time t, and a new controller at every step (Fig. 26 / Table 9, Fig. 30 / Table 11), "
      "γ = 10⁻⁷");
  J["second_controller"] = json::array();
  for (const ThesisStudy::SecondController& sc : st.second_controller) {
    M.out() << "t_f = " << sc.ssp << " s:\n\n| schedule | outcome | PI position | PI velocity |\n|---|---|---:|---:|\n";
    for (const StudyRun& r : sc.runs) {
      M.out() << "| " << r.label << " | " << outcome(r) << " | " << pi_cell(r, true) << " | " << pi_cell(r, false)
              << " |\n";
      J["second_controller"].push_back(run_json(r));
    }
    M.out() << "\nBest second-controller time for t_f = " << sc.ssp
            << " s: " << (sc.best_time ? fmt("%.1f s", *sc.best_time) : std::string("none completed"))
            << " (position PI " << sci(sc.best_pi) << ").\n\n";
  }

  M.h2("5. Under-actuated: the left knee swings free from t = 0 (Fig. 33 / 37, Table 12)");
  M.p("The fully actuated γ = 10⁻⁷ controller on the free-knee plant: " + outcome(st.free_full_controller) +
      ", PI position " + pi_cell(st.free_full_controller, true) + ", over the actuated joints " +
      pi_cell(st.free_full_controller, true, true) + ".");
  M.out() << "The reduced-model controller (left knee free, K 4×8):\n\n| γ | outcome | PI position | PI velocity | PI "
             "position (actuated) | PI velocity (actuated) |\n|---|---|---:|---:|---:|---:|\n";
  for (const StudyRun& r : st.free_reduced)
    M.out() << "| " << sci(r.run.spec.gamma) << " | " << outcome(r) << " | " << pi_cell(r, true) << " | "
            << pi_cell(r, false) << " | " << pi_cell(r, true, true) << " | " << pi_cell(r, false, true) << " |\n";
  M.out() << "\n";
  J["under_actuated"] = {{"full_controller", run_json(st.free_full_controller)},
                         {"reduced", runs_json(st.free_reduced)}};

  M.h2("6. Peak and end position errors (deg), fully vs under-actuated (Table 13's layout)");
  M.out() << "| case | joint | peak |e| | end e |\n|---|---|---:|---:|\n";
  for (double gm : {1e-7, 1e-10}) {
    for (int which = 0; which < 2; ++which) {
      const StudyRun* r = which == 0 ? sweep_run(st, thesis::kSspDuration, gm) : reduced_run(st, gm);
      if (!r || !r->run.score.metrics) continue;
      const metrics::TrajectoryMetrics& m = *r->run.score.metrics;
      for (size_t i = 0; i < m.joint_names.size(); ++i)
        M.out() << "| " << (which == 0 ? "full" : "under-actuated") << ", γ = " << sci(gm) << " | " << m.joint_names[i]
                << " | " << fmt("%.3f", m.peak_position_error_deg[i]) << " | "
                << (r->run.sim.completed ? fmt("%.3f", m.end_position_error_deg[i]) : "– (failed)") << " |\n";
    }
  }
  M.out() << "\n";

  M.h2("7. Type I fault: the left knee locked at its initial angle, controller designed for the 4-DOF locked model");
  {
    const StudyRun& r = st.locked_left_knee;
    M.p("γ = 10⁻⁷: " + outcome(r) + ", PI position " + pi_cell(r, true) + ", velocity " + pi_cell(r, false) +
        (r.run.score.swing_foot_error_m ? "; swing-foot error at the end " + swing_foot_cell(r.run) + " m." : "."));
    J["locked_left_knee"] = run_json(r);
  }

  M.h2("8. The thesis' two slips: operating torque sign and torso reading");
  M.p("Position PI (completed runs) for γ = 10⁻⁵ … 10⁻¹⁰, t_f = 0.9 s: the thesis' settings beside the physical "
      "`inverse-dynamics` operating torque, on the thesis' model and on `leines2010-anatomical` (torso CoM 0.4114 m "
      "above the hip).");
  M.out() << "| model | operating torque |";
  for (double gm : st.gammas) M.out() << " γ = " << sci(gm) << " |";
  M.out() << "\n|---|---|";
  for (size_t i = 0; i < st.gammas.size(); ++i) M.out() << "---:|";
  M.out() << "\n";
  J["physical"] = json::array();
  for (const ThesisStudy::PhysicalRow& row : st.physical) {
    M.out() << "| " << row.model << " | " << to_string(row.torque) << " |";
    for (const StudyRun& r : row.runs) {
      M.out() << " " << (r.run.sim.completed ? pi_cell(r, true) : outcome(r)) << " |";
      J["physical"].push_back(run_json(r));
    }
    M.out() << "\n";
  }
  M.out() << "\n";

  M.h2("9. Beyond the thesis: every single-joint fault on both phases (γ = 10⁻⁷)");
  M.p("Free: the reduced-model controller of that free variant; locked: a controller designed for that locked model.");
  M.out() << "| phase | joint | free: outcome | free: PI position | locked: outcome | locked: PI position "
             "|\n|---|---|---|---:|---|---:|\n";
  J["single_joint_faults"] = json::array();
  for (const ThesisStudy::FaultRow& f : st.single_joint_faults) {
    M.out() << "| " << f.phase << " | " << f.joint << " | " << outcome(f.free) << " | " << pi_cell(f.free, true)
            << " | " << outcome(f.locked) << " | " << pi_cell(f.locked, true) << " |\n";
    J["single_joint_faults"].push_back(
        {{"phase", f.phase}, {"joint", f.joint}, {"free", run_json(f.free)}, {"locked", run_json(f.locked)}});
  }
  M.out() << "\nLeft SSP, fully actuated, γ sweep (the counterpart of section 3):\n\n| γ | outcome | PI position | PI "
             "velocity |\n|---|---|---:|---:|\n";
  for (const StudyRun& r : st.left_sweep)
    M.out() << "| " << sci(r.run.spec.gamma) << " | " << outcome(r) << " | " << pi_cell(r, true) << " | "
            << pi_cell(r, false) << " |\n";
  M.out() << "\n";
  J["left_sweep"] = runs_json(st.left_sweep);

  if (st.walking) {
    const ThesisStudy::Walking& w = *st.walking;
    M.h2("10. Beyond the thesis: walking");
    M.p("The thesis' gait and its γ = 10⁻⁷ controller, with the physical operating torque, over " +
        std::to_string(w.impact.spec.steps) +
        " steps, right and left SSPs alternating (the left walks the mirrored gait and design), touchdown when the "
        "swing foot's height crosses zero downwards after half the step (`bipedlqr walk`). `reset`: the thesis' "
        "assumption, each step starts exactly on its reference; `impact`: the rigid plastic impact map, each step "
        "starts where the last one's impact left it.");
    J["walking"] = json::object();
    for (const WalkResult* walk : {&w.reset, &w.impact}) {
      const std::string dsp = to_string(walk->spec.dsp);
      M.out() << "**--dsp " << dsp << "**: "
              << (walk->completed
                      ? "completed"
                      : "failed after " + std::to_string(walk->steps_completed) + " steps: " + walk->failure)
              << ".\n\n| step | phase | duration (s) | step length (m) | touchdown error (m) | ΔE transition (J) | PI "
                 "position | PI velocity | min F_n (N) | max F_t/F_n | hip progress (m) | deepest below ground (mm) "
                 "|\n|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
      for (std::size_t k = 0; k < walk->steps.size(); ++k) {
        const WalkStep& s = walk->steps[k];
        const bool transitioned = static_cast<int>(k) < walk->steps_completed;
        M.out() << "| " << k + 1 << " | " << s.phase << " | " << fmt("%.4f", s.duration) << " | "
                << fmt("%.4f", s.step_length) << " | " << sci(s.touchdown_error) << " | "
                << (transitioned ? sci(s.kinetic_energy_before - s.kinetic_energy_after) : "–") << " | "
                << (s.pi ? sci(s.pi->position) : "–") << " | " << (s.pi ? sci(s.pi->velocity) : "–") << " | "
                << fmt("%.1f", s.min_normal_force) << " | " << fmt("%.3f", s.max_friction_ratio) << " | "
                << fmt("%.4f", s.hip_progress) << " | "
                << (s.deepest_penetration
                        ? fmt("%.2f", s.deepest_penetration->depth * 1e3) + " (" + s.deepest_penetration->point + ")"
                        : "–")
                << " |\n";
      }
      M.out() << "\n";
      J["walking"][dsp] = walk_json(*walk);
      const Model& model = find_model(st.model);
      out.files.push_back({"walk_" + dsp + ".csv", walk_csv(model, *walk)});
      const std::string title = std::to_string(walk->steps.size()) + " steps, --dsp " + dsp;
      out.files.push_back({"walk_" + dsp + "_strip.svg", walk_strip(model, *walk, title)});
      out.files.push_back({"walk_" + dsp + "_animation.svg", walk_animation(model, *walk, title)});
      M.out() << "Figures: `walk_" << dsp << "_strip.svg` (the stick-figure strip), `walk_" << dsp
              << "_animation.svg` (the walk animated, SMIL: open it in a browser), `walk_" << dsp << ".csv`.\n\n";
    }
    if (w.poincare) {
      const PoincareResult& p = *w.poincare;
      std::string text = "Poincaré map of the impact walk (one step, the phases mirror each other): ";
      if (p.fixed_point_found)
        text += "fixed point found in " + std::to_string(p.iterations) + " Newton iterations; Floquet multipliers";
      else
        text += "no fixed point (" + p.message + "); the multipliers at the last iterate";
      for (const auto& l : p.multipliers)
        text += " " + sci(l.real()) + (l.imag() < 0 ? "−" : "+") + sci(std::abs(l.imag())) + "i";
      text += "; spectral radius " + sci(p.spectral_radius) + ": " +
              (p.stable ? "the periodic walk is locally exponentially stable."
                        : (p.fixed_point_found ? "the periodic walk is not stable." : "no periodic walk."));
      M.p(text + " One multiplier is zero by construction (runtime/walk/poincare.h).");
      J["walking"]["poincare"] = poincare_json(p);
    }
  }

  if (st.designed_gait) {
    const ThesisStudy::DesignedGait& dg = *st.designed_gait;
    const gait_design::GaitDesignResult& d = dg.design;
    M.h2("11. Beyond the thesis: a designed gait");
    M.p("`bipedlqr gait design` with its defaults: L = " + fmt("%.3g", d.options.step_length) +
        " m in T = " + fmt("%.3g", d.options.duration) + " s, Bézier degree " + std::to_string(d.options.degree) +
        ", objective ∫ uᵀu dt, periodic through the impact by construction, μ = " + fmt("%.2g", d.options.friction) +
        ", clearance profile peak " + fmt("%.3g", d.options.clearance) +
        " m: " + (d.feasible ? "feasible" : "INFEASIBLE (least violation " + sci(d.max_violation) + ")") + " after " +
        std::to_string(d.evaluations) + " evaluations in " + fmt("%.2f", d.wall_time_s) +
        " s. Both gaits measured by inverse dynamics along them (41 instants), run for one SSP and walked " +
        std::to_string(dg.thesis.walk.spec.steps) +
        " steps (event touchdown, the impact map; the friction ratio is reported, not enforced) under the same LQR "
        "recipe: γ = 10⁻⁷, the physical operating torque with feed-forward, a new controller every Δ = 0.1 s; the "
        "thesis' gait on its interpolated samples, the designed one on its polynomial.");
    M.out() << "| gait | ∫ uᵀu dt (N²m²s) | peak torque (N·m) | lowest swing foot (mm) | max F_t/F_n (gait) | SSP "
               "outcome | PI position | PI velocity | walk | max F_t/F_n (walk) | spectral radius |\n"
               "|---|---:|---:|---:|---:|---|---:|---:|---|---:|---:|\n";
    json rows = json::array();
    for (const ThesisStudy::GaitRow* r : {&dg.thesis, &dg.designed}) {
      if (r->label.empty()) continue;
      double walk_ratio = 0;
      for (const WalkStep& s : r->walk.steps) walk_ratio = std::max(walk_ratio, s.max_friction_ratio);
      const int done = r->walk.steps_completed;
      const std::string walk = std::to_string(done) + (done == 1 ? " step" : " steps") +
                               (r->walk.completed ? "" : ", then " + std::string(to_string(r->walk.failure_kind)));
      M.out() << "| " << r->label << " | " << sci(r->margins.cost) << " | " << fmt("%.1f", r->margins.peak_torque_nm)
              << " | " << fmt("%.1f", 1e3 * r->margins.min_swing_height_m) << " | "
              << fmt("%.3f", r->margins.max_friction_ratio) << " | " << outcome(r->ssp) << " | "
              << pi_cell(r->ssp, true) << " | " << pi_cell(r->ssp, false) << " | " << walk << " | " << sci(walk_ratio)
              << " | "
              << (!r->poincare                     ? "–"
                  : r->poincare->fixed_point_found ? sci(r->poincare->spectral_radius)
                                                   : "no fixed point")
              << " |\n";
      json j{{"label", r->label},
             {"cost", r->margins.cost},
             {"peak_torque_nm", r->margins.peak_torque_nm},
             {"min_swing_height_m", r->margins.min_swing_height_m},
             {"max_friction_ratio", r->margins.max_friction_ratio},
             {"ssp", run_json(r->ssp)},
             {"walk", walk_json(r->walk)},
             {"poincare", r->poincare ? poincare_json(*r->poincare) : json(nullptr)}};
      rows.push_back(j);
      const Model& model = find_model(st.model);
      const std::string stem = r == &dg.thesis ? "walk_gait_thesis" : "walk_gait_designed";
      const std::string title = r->label + ", " + std::to_string(r->walk.steps.size()) + " steps";
      out.files.push_back({stem + "_strip.svg", walk_strip(model, r->walk, title)});
    }
    M.out() << "\nFigures: `walk_gait_thesis_strip.svg` and `walk_gait_designed_strip.svg`, the two walks side by "
               "side.\n\n";
    J["designed_gait"] = json{{"feasible", d.feasible},
                              {"cost", d.margins.cost},
                              {"max_violation", d.max_violation},
                              {"evaluations", d.evaluations},
                              {"wall_time_s", d.wall_time_s},
                              {"joint_names", d.conditions.joint_names},
                              {"bezier_rad", to_json(d.conditions.bezier)},
                              {"gaits", rows}};
  }

  if (st.fault_tolerance) {
    const ThesisStudy::FaultTolerance& ft = *st.fault_tolerance;
    const FaultStudyResult& th = ft.thesis_gait;
    M.h2("12. Beyond the thesis: fault-tolerant walking");
    M.p("`bipedlqr faults --scenarios " + std::to_string(th.scenarios.size()) + " --seed " +
        std::to_string(th.options.seed) + " --steps " + std::to_string(th.options.walk.walk.steps) +
        "`: each scenario a joint of both phases failing free or locked at a random time in the walk, detected by "
        "the momentum observer (75 %, sensor noise σ_q̇ of 0, 10⁻³ or 10⁻² rad/s) or told after a delay of 5–50 "
        "ms (25 %), walked with every strategy: none (the controller keeps running), switch (the mode's LQR: "
        "reduced for a free joint, the locked variant's at the lock angle), mjls (the Markov-jump gains from the "
        "coupled Riccati equations), and either with brakes. A walk is completed when every step touched down and "
        "no check failed (the friction ratio is reported, not enforced).");
    auto table = [&](const FaultStudyResult& r, const std::string& label) {
      const json j = fault_study_json(r);
      M.out() << label << ":\n\n| strategy | walks completed | steps completed | mean PI position | worst PI "
              << "position | faults detected | mean latency (ms) | false alarms |\n|---|---:|---:|---:|---:|---:|---:|"
              << "---:|\n";
      for (const json& s : j["strategies"])
        M.out() << "| " << s["name"].get<std::string>() << " | " << s["walks_completed"].get<int>() << "/"
                << s["walks"].get<int>() << " | " << s["steps_completed"].get<int>() << " | "
                << (s["mean_pi_position"].is_null() ? "–" : sci(s["mean_pi_position"].get<double>())) << " | "
                << (s["worst_pi_position"].is_null() ? "–" : sci(s["worst_pi_position"].get<double>())) << " | "
                << s["faults_detected"].get<int>() << "/" << s["faults_reached"].get<int>() << " | "
                << (s["mean_detection_latency_s"].is_null()
                        ? std::string("–")
                        : fmt("%.1f", 1e3 * s["mean_detection_latency_s"].get<double>()))
                << " | " << s["false_alarms"].get<int>() << " |\n";
      M.out() << "\n";
      json k = j;
      k.erase("scenario_list");
      return k;
    };
    J["fault_tolerance"]["thesis_gait"] = table(th, "The thesis' gait (" + std::to_string(th.options.walk.walk.steps) +
                                                        " steps, the walk of section 10 with the impact map)");
    for (std::size_t s = 0; s < th.options.strategies.size(); ++s) {
      const std::string name = file_stem(th.options.strategies[s]);
      out.files.push_back({"faults_" + name + ".svg", fault_heat_map_svg(th, s)});
      if (ft.designed_gait)
        out.files.push_back({"faults_designed_" + name + ".svg", fault_heat_map_svg(*ft.designed_gait, s)});
    }
    if (ft.designed_gait)
      J["fault_tolerance"]["designed_gait"] = table(
          *ft.designed_gait, "Section 11's designed gait (its polynomial reference, feed-forward), the same faults");
    for (const MjlsReport& m : th.mjls)
      M.out() << "- MJLS gains of " << m.phase << (m.brakes ? " with brakes" : "") << ": " << m.modes.size()
              << " modes, " << m.iterations << " sweeps, largest coupled residual " << sci(m.max_residual) << "\n";
    M.out() << "\nHeat maps (walks completed by failed joint and type × fault time): `faults_<strategy>.svg`"
            << (ft.designed_gait ? ", and `faults_designed_<strategy>.svg` for the designed gait" : "") << ".\n";
  }

  if (st.controllers) {
    const ThesisStudy::ControllerComparison& c = *st.controllers;
    M.h2("13. Beyond the thesis: time-varying LQR and MPC");
    M.p("The thesis' SSP on its gait's polynomial reference (the gait's own velocities), γ = 1e-7, the physical "
        "operating torque: the LQR designed at t = 0 and the one redesigned every 0.1 s (the thesis' best, section "
        "4), both with feed-forward; the finite-horizon TV-LQR along the SSP (a gain every " +
        fmt("%.0f", 1e3 * c.runs[2].run.spec.control_period) +
        " ms, the DARE as terminal weight) with and without its feed-forward; the t = 0 LQR and the TV-LQR saturated "
        "at |u| ≤ " +
        fmt("%.0f", c.torque_limit) + " N·m; and the MPC under the same limit (horizon " +
        fmt("%.0f", 1e3 * c.runs.back().run.spec.mpc_horizon) +
        " ms, re-solved every period, its QP by an active set on the block-Riccati factorization, an interior point "
        "where the set does not settle). CPU per control step: the "
        "TV-LQR's design, and the MPC's solves, over the control steps (an LQR's design is once per run).");
    M.out() << "| controller | outcome | PI position | PI velocity | peak |u| (N·m) | time |u| > "
            << fmt("%.0f", c.torque_limit)
            << " (s) | time at the limit (s) | CPU per control step (s) |\n|---|---|---:|---:|---:|---:|---:|---:|\n";
    json rows = json::array();
    for (const StudyRun& r : c.runs) {
      const auto [above, at] = time_above_and_at(r.run, c.torque_limit);
      const double peak = r.run.score.peak_abs_torque.size() ? r.run.score.peak_abs_torque.maxCoeff() : 0.0;
      M.out() << "| " << r.label << " | " << outcome(r) << " | " << pi_cell(r, true) << " | " << pi_cell(r, false)
              << " | " << fmt("%.1f", peak) << " | " << fmt("%.3f", above) << " | " << fmt("%.3f", at) << " | "
              << (r.run.cpu_per_control_step_s ? sci(*r.run.cpu_per_control_step_s) : "–") << " |\n";
      json o = run_json(r);
      o["time_above_limit_s"] = above;
      o["time_at_limit_s"] = at;
      o["cpu_per_control_step_s"] = r.run.cpu_per_control_step_s ? json(*r.run.cpu_per_control_step_s) : json(nullptr);
      rows.push_back(o);
    }
    M.out() << "\n";
    json walks = json::array();
    if (!c.walks.empty()) {
      const ThesisStudy::ControllerWalk& w0 = c.walks.front();
      const WalkSpec& ws = w0.runs.front().walk.spec;
      M.p("The same controllers walked " + std::to_string(ws.steps) +
          " steps (event touchdown, the impact map; the TV-LQR of both phases periodic through it, `walk "
          "--controller tvlqr`) on section 11's designed gait (its polynomial reference) under |u| ≤ " +
          fmt("%.0f", thesis::kWalkTorqueLimit) +
          " N·m, below the peak its own torque needs, and on the thesis' gait (the SSP's reference) under the SSP's " +
          fmt("%.0f", thesis::kControllerTorqueLimit) + " N·m. The TV-LQR and the MPC at " +
          fmt("%.0f", 1e3 * w0.control_period) + " ms periods (the MPC's horizon " +
          fmt("%.0f", 1e3 * thesis::kWalkMpcHorizon) + " ms" +
          (w0.control_period > thesis::kWalkControlPeriod ? "; quick mode: the full study's are 1 ms" : "") +
          "). PI per step: the mean of the steps' "
          "eq. (35) (a failed step's up to its failure). CPU per control step: the two phases' TV-LQR designs and "
          "the cycle's closing, and the MPC's solves, over the walk's control steps.");
    }
    for (const ThesisStudy::ControllerWalk& cw : c.walks) {
      M.out() << "On the " << cw.gait << ", |u| ≤ " << fmt("%.0f", cw.torque_limit)
              << " N·m:\n\n| controller | steps completed | PI position per step | PI velocity per step | peak |u| "
                 "(N·m) | time |u| > "
              << fmt("%.0f", cw.torque_limit)
              << " (s) | time at the limit (s) | CPU per control step (s) |\n|---|---|---:|---:|---:|---:|---:|---:|\n";
      json wrows = json::array();
      std::vector<std::string> notes;
      for (const ThesisStudy::ControllerWalkRow& r : cw.runs) {
        const WalkResult& w = r.walk;
        const WalkFigures f = walk_figures(w, cw.torque_limit);
        const std::string done = std::to_string(w.steps_completed) + " of " + std::to_string(w.spec.steps) +
                                 (w.completed ? "" : ", then " + std::string(to_string(w.failure_kind)));
        M.out() << "| " << r.label << " | " << done << " | " << sci(f.pi_position_mean) << " | "
                << sci(f.pi_velocity_mean) << " | " << fmt("%.1f", f.peak) << " | " << fmt("%.3f", f.above) << " | "
                << fmt("%.3f", f.at) << " | " << (r.cpu_per_control_step_s ? sci(*r.cpu_per_control_step_s) : "–")
                << " |\n";
        if (!w.completed) notes.push_back(r.label + ": " + w.failure);
        if (w.mpc)
          notes.push_back(r.label + ": " + std::to_string(w.mpc->solves) + " solves, " +
                          std::to_string(w.mpc->unconverged) + " stopped short of the tolerance (worst KKT residual " +
                          sci(w.mpc->max_stationarity) + ", duality gap " + sci(w.mpc->max_complementarity) +
                          "), largest |u| " + fmt("%.3f", w.mpc->max_abs_command) + " N·m");
        json o{{"label", r.label},
               {"status", w.completed ? "completed" : "failed"},
               {"steps_completed", w.steps_completed},
               {"failure", w.completed ? json(nullptr) : json(w.failure)},
               {"failure_kind", w.completed ? json(nullptr) : json(to_string(w.failure_kind))},
               {"pi_position_mean", report::json_number(f.pi_position_mean)},
               {"pi_velocity_mean", report::json_number(f.pi_velocity_mean)},
               {"pi_position_total", report::json_number(f.pi_position_total)},
               {"peak_abs_torque_nm", report::json_number(f.peak)},
               {"time_above_limit_s", f.above},
               {"time_at_limit_s", f.at},
               {"cpu_per_control_step_s", r.cpu_per_control_step_s ? json(*r.cpu_per_control_step_s) : json(nullptr)},
               {"walk", walk_json(w)}};
        wrows.push_back(o);
      }
      M.out() << "\n";
      for (const std::string& n : notes) M.out() << "- " << n << "\n";
      if (!notes.empty()) M.out() << "\n";
      const WalkSpec& ws = cw.runs.front().walk.spec;
      walks.push_back(json{{"gait", cw.gait},
                           {"torque_limit_nm", cw.torque_limit},
                           {"steps_requested", ws.steps},
                           {"control_period_s", ws.step.control_period},
                           {"mpc_horizon_s", ws.step.mpc_horizon},
                           {"runs", wrows}});
    }
    J["controllers"] = json{{"torque_limit_nm", c.torque_limit}, {"runs", rows}, {"walks", walks}};
  }

  M.h2("14. Plots");
  auto add_sticks = [&](const ExperimentResult& r, const std::string& stem, const std::string& title) {
    auto [sequence, pose] = stick_svgs(r, title);
    out.files.push_back({stem + "_sequence.svg", sequence});
    out.files.push_back({stem + "_final_pose.svg", pose});
  };
  std::vector<std::pair<std::string, const ExperimentResult*>> plots;
  for (double gm : {1e-7, 1e-10})
    if (const StudyRun* r = sweep_run(st, thesis::kSspDuration, gm))
      plots.push_back({"errors_full_gamma" + fmt("%.0e", gm), &r->run});
  for (double gm : {1e-7, 1e-10})
    if (const StudyRun* r = reduced_run(st, gm))
      plots.push_back({"errors_free_left_knee_gamma" + fmt("%.0e", gm), &r->run});
  for (auto& [stem, r] : plots) {
    out.files.push_back({stem + ".svg", error_plot_svg(*r, stem)});
    out.files.push_back({stem + ".csv", trajectory_csv(*r)});
    M.out() << "- `" << stem << ".svg`, `" << stem << ".csv`\n";
  }
  if (const StudyRun* r = sweep_run(st, thesis::kSspDuration, 1e-7))
    add_sticks(r->run, "stick_full_gamma1e-07", "fully actuated, γ = 1e-7");
  if (const StudyRun* r = reduced_run(st, 1e-7))
    add_sticks(r->run, "stick_free_left_knee_gamma1e-07", "left knee free, γ = 1e-7");
  for (double gm : {1e-5, 1e-6, 1e-7})
    if (const StudyRun* r = sweep_run(st, thesis::kSspDuration, gm))
      add_sticks(r->run, "pose_gamma" + fmt("%.0e", gm), "γ = " + sci(gm));
  M.out() << "- stick figures and final poses: `stick_*_sequence.svg`, `*_final_pose.svg`\n";

  M.out() << "\nTotal wall time: " << fmt("%.2f", st.wall_time_s) << " s.\n";
  J["wall_time_s"] = st.wall_time_s;
  out.markdown = M.str();
  return out;
}

}  // namespace bipedlqr::cli
