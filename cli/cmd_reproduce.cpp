// bipedlqr reproduce: the thesis' experimental programme (Leines 2010, chapter 4) on the default
// model, with the thesis' settings, and the same study with the physically consistent choices.
// Markdown on stdout and in --out, with JSON, CSV and SVG files; progress on stderr.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli/cli_common.h"
#include "cli/experiment.h"
#include "runtime/common/error.h"
#include "runtime/gait/gait_samples.h"
#include "runtime/plot/line_plot.h"
#include "runtime/plot/stick_figure.h"
#include "runtime/preset/thesis.h"

namespace bipedlqr::cli {

namespace {

using Clock = std::chrono::steady_clock;

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
std::string sci(double v) { return std::isfinite(v) ? fmt("%.4g", v) : "–"; }

struct Reproduction {
  bool quick = false;
  std::string out_dir;
  std::ostringstream md;
  json j;
  Clock::time_point t0 = Clock::now();
  std::vector<std::pair<std::string, std::string>> files;  // name → content

  void stage(const std::string& name, const std::function<void()>& body) {
    auto t = Clock::now();
    body();
    std::fprintf(stderr, "reproduce: %-58s %7.3f s\n", name.c_str(),
                 std::chrono::duration<double>(Clock::now() - t).count());
  }
  void h2(const std::string& s) { md << "\n## " << s << "\n\n"; }
  void p(const std::string& s) { md << s << "\n\n"; }
};

std::string outcome(const ExperimentResult& r) {
  return r.sim.completed ? "completed" : "failed at " + fmt("%.3f", r.sim.failed_at) + " s";
}
std::string pi_cell(const ExperimentResult& r, bool position, bool actuated = false) {
  if (!r.score.metrics) return "–";
  const auto& pi = actuated ? r.score.metrics->subset : r.score.metrics->all;
  std::string v = sci(position ? pi.position : pi.velocity);
  return r.sim.completed ? v : v + " (to " + fmt("%.1f", r.score.scored_duration) + " s)";
}
std::string swing_foot_cell(const ExperimentResult& r) {
  return r.score.swing_foot_error_m ? fmt("%.4f", *r.score.swing_foot_error_m) : "–";
}
// A run's summary (the keys of `bipedlqr simulate --json`) with its γ, t_f and schedule.
json result_json(const ExperimentResult& r) {
  json o = summary_json(r);
  o["gamma"] = r.spec.gamma;
  o["ssp"] = r.spec.ssp;
  o["schedule"] = r.spec.schedule;
  return o;
}

// Thesis layout of a gain: states θ5, θ3, θ2, θ1, θ4 (left knee, left hip, right hip, right knee,
// right ankle) then their rates, rows in the same joint order.
void thesis_layout(Reproduction& R, const LqrDesign& d) {
  const std::vector<std::string> order{"left_knee", "left_hip", "right_hip", "right_knee", "right_ankle"};
  std::vector<int> rows, cols;
  for (const auto& jn : order)
    for (size_t i = 0; i < d.linear.input_names.size(); ++i)
      if (d.linear.input_names[i] == jn) rows.push_back(static_cast<int>(i));
  for (const char* pre : {"q:", "qd:"})
    for (const auto& jn : order)
      for (size_t c = 0; c < d.linear.state_names.size(); ++c)
        if (d.linear.state_names[c] == pre + jn) cols.push_back(static_cast<int>(c));
  R.md << "| |";
  for (int c : cols) R.md << " " << d.linear.state_names[c] << " |";
  R.md << "\n|---|";
  for (size_t c = 0; c < cols.size(); ++c) R.md << "---:|";
  R.md << "\n";
  for (int r : rows) {
    R.md << "| " << d.linear.input_names[r] << " |";
    for (int c : cols) R.md << " " << fmt("%.4g", d.care.K(r, c)) << " |";
    R.md << "\n";
  }
  R.md << "\n";
  R.md << "nres " << sci(d.care.nres) << ", method " << to_string(d.care.method) << "; closed-loop eigenvalues:";
  for (long i = 0; i < d.care.closed_loop_eigenvalues.size(); ++i)
    R.md << " " << fmt("%.4g", d.care.closed_loop_eigenvalues[i].real())
         << (d.care.closed_loop_eigenvalues[i].imag() != 0 ? fmt("%+.3gi", d.care.closed_loop_eigenvalues[i].imag())
                                                           : "");
  R.md << "\n\n";
}

void add_sticks(Reproduction& R, const ExperimentResult& r, const std::string& stem, const std::string& title) {
  auto [seq, pose] = stick_svgs(r, title);
  R.files.push_back({stem + "_sequence.svg", seq});
  R.files.push_back({stem + "_final_pose.svg", pose});
}

void run(Reproduction& R) {
  const std::vector<double> gammas =
      R.quick ? std::vector<double>{1e-6, 1e-7} : std::vector<double>{1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10};
  const std::vector<double> ssps = R.quick ? std::vector<double>{0.9} : std::vector<double>{0.9, 1.8};
  const Model& model = find_model("leines2010");
  R.md << "# bipedlqr reproduce — Leines (2010), chapter 4\n\n";
  R.md << "Model `" << model.name << "` (link table `" << model.link_table << "`, FNV-1a 64 `" << model.content_hash
       << "`). Thesis settings unless a section says otherwise: Q = I, R = γI, one controller linearized at t = 0 "
          "with the `thesis` operating torque (u* = −(D q̈* + C q̇* + g) on the sampled gait), the Table 6 samples every "
          "0.1 s presented by linear interpolation, no feed-forward, x(0) = x*(0) (first sample, at rest), integrator "
       << to_string(IntegratorOptions{}.kind) << " (rtol " << sci(IntegratorOptions{}.rtol) << ", atol "
       << sci(IntegratorOptions{}.atol)
       << "). PI = Σ_k Σ_j e_j(t_k)² in degrees (eq. 35) at t_k = kΔ. A run fails when "
          "the state is non-finite, the torso tilts beyond 1 rad or the hip drops below 0.4 m; its PI is then given "
          "over "
          "the instants reached."
       << (R.quick ? " **Quick mode: a reduced set of stages.**" : "") << "\n";
  R.j["model"] = model.name;
  R.j["quick"] = R.quick;

  R.stage("1. gait table (Table 6)", [&] {
    R.h2("1. The right-SSP gait (Table 6), t_f = 0.9 s, Δ = 0.1 s");
    gait::GaitSamples s = gait::sample_gait(thesis::gait(model, "right_ssp", 0.9), 0.1);
    R.p("Positions (rad) and velocities (rad/s) as backward differences of the positions, zero at t = 0, as the thesis "
        "tabulates them.");
    R.md << "| t (s) |";
    for (const auto& n : s.joint_names) R.md << " " << n << " |";
    for (const auto& n : s.joint_names) R.md << " d " << n << " |";
    R.md << "\n|---|";
    for (int c = 0; c < 2 * s.num_joints(); ++c) R.md << "---:|";
    R.md << "\n";
    for (long k = 0; k < s.times.size(); ++k) {
      R.md << "| " << fmt("%.1f", s.times[k]) << " |";
      for (int c = 0; c < s.num_joints(); ++c) R.md << " " << fmt("%.4f", s.position(k, c)) << " |";
      for (int c = 0; c < s.num_joints(); ++c) R.md << " " << fmt("%.4f", s.backward_velocity(k, c)) << " |";
      R.md << "\n";
    }
    R.j["gait"] = {{"joint_names", s.joint_names},
                   {"position", to_json(s.position)},
                   {"velocity_backward", to_json(s.backward_velocity)}};
  });

  const ExperimentSpec base = thesis::experiment();
  R.stage("2. gains at t = 0, gamma = 1e-7 (Fig. 31, 42)", [&] {
    R.h2("2. Gains at t = 0, γ = 10⁻⁷ (thesis Fig. 31 and Fig. 42), thesis layout");
    gait::Gait g = thesis::gait(model, "right_ssp", 0.9);
    LqrDesignOptions o;
    o.gamma = thesis::kGamma;
    o.linearization.torque = thesis::kOperatingTorque;
    o.linearization.step = thesis::kStep;
    LqrDesign full = design_lqr(model, "right_ssp", g, o);
    R.p("Fully actuated, K 5×10:");
    thesis_layout(R, full);
    o.reduced = true;
    LqrDesign red = design_lqr(model, "right_ssp_free_left_knee", g, o);
    R.p("Under-actuated, left knee free, reduced model (eq. 23–25), K 4×8:");
    thesis_layout(R, red);
    R.j["gains"] = {{"full",
                     {{"K", to_json(full.care.K)},
                      {"state_names", full.linear.state_names},
                      {"input_names", full.linear.input_names},
                      {"nres", full.care.nres}}},
                    {"reduced_left_knee",
                     {{"K", to_json(red.care.K)},
                      {"state_names", red.linear.state_names},
                      {"input_names", red.linear.input_names},
                      {"nres", red.care.nres}}}};
  });

  std::map<std::pair<double, double>, ExperimentResult> full_runs;  // (ssp, γ)
  R.stage("3. gamma sweep, fully actuated (Fig. 19, 27)", [&] {
    R.h2("3. Effect of γ, fully actuated (thesis Fig. 19 / Table 8 for 0.9 s, Fig. 27 / Table 10 for 1.8 s)");
    R.md << "| t_f (s) | γ | outcome | PI position | PI velocity | peak |e| (deg) | swing foot error (m) "
            "|\n|---|---|---|---:|---:|---:|---:|\n";
    json arr = json::array();
    for (double tf : ssps)
      for (double gm : gammas) {
        ExperimentSpec s = base;
        s.ssp = tf, s.gamma = gm;
        ExperimentResult r = run_experiment(s);
        R.md << "| " << tf << " | " << sci(gm) << " | " << outcome(r) << " | " << pi_cell(r, true) << " | "
             << pi_cell(r, false) << " | "
             << (r.score.metrics ? fmt("%.3f", r.score.metrics->peak_position_error_deg.maxCoeff()) : "–") << " | "
             << swing_foot_cell(r) << " |\n";
        arr.push_back(result_json(r));
        full_runs.emplace(std::make_pair(tf, gm), std::move(r));
      }
    R.md << "\n";
    R.j["gamma_sweep_full"] = arr;
  });

  R.stage("4. second controller and a controller every step (Fig. 26, 30)", [&] {
    R.h2(
        "4. A second controller at time t, and a new controller at every step (Fig. 26 / Table 9, Fig. 30 / Table 11), "
        "γ = 10⁻⁷");
    json arr = json::array();
    for (double tf : ssps) {
      R.md << "t_f = " << tf << " s:\n\n| schedule | outcome | PI position | PI velocity |\n|---|---|---:|---:|\n";
      const int N = static_cast<int>(std::lround(tf / 0.1));
      double best = NAN, best_pi = INFINITY;
      for (int k = 0; k <= N; ++k) {
        ExperimentSpec s = base;
        s.ssp = tf;
        if (k > 0 && k < N) s.schedule = {0.0, k * 0.1};
        if (k == N) {
          s.schedule.clear();
          for (int i = 0; i < N; ++i) s.schedule.push_back(i * 0.1);
        }
        if (R.quick && k > 1 && k < N) continue;
        ExperimentResult r = run_experiment(s);
        std::string label = k == 0 ? "t = 0 only" : k == N ? "every step" : "0 and " + fmt("%.1f", k * 0.1) + " s";
        R.md << "| " << label << " | " << outcome(r) << " | " << pi_cell(r, true) << " | " << pi_cell(r, false)
             << " |\n";
        if (k > 0 && k < N && r.sim.completed && r.score.metrics && r.score.metrics->all.position < best_pi)
          best_pi = r.score.metrics->all.position, best = k * 0.1;
        json o = result_json(r);
        o["label"] = label;
        arr.push_back(o);
      }
      R.md << "\nBest second-controller time for t_f = " << tf
           << " s: " << (std::isnan(best) ? std::string("none completed") : fmt("%.1f s", best)) << " (position PI "
           << sci(best_pi) << ").\n\n";
    }
    R.j["second_controller"] = arr;
  });

  std::map<double, ExperimentResult> red_runs;
  R.stage("5. under-actuated, left knee free (Fig. 33, 37)", [&] {
    R.h2("5. Under-actuated: the left knee swings free from t = 0 (Fig. 33 / 37, Table 12)");
    ExperimentSpec s = base;
    s.faults = {{0.0, FaultKind::free, "left_knee", {}}};
    ExperimentResult fullctl = run_experiment(s);
    R.p("The fully actuated γ = 10⁻⁷ controller on the free-knee plant: " + outcome(fullctl) + ", PI position " +
        pi_cell(fullctl, true) + ", over the actuated joints " + pi_cell(fullctl, true, true) + ".");
    R.md << "The reduced-model controller (left knee free, K 4×8):\n\n| γ | outcome | PI position | PI velocity | PI "
            "position (actuated) | PI velocity (actuated) |\n|---|---|---:|---:|---:|---:|\n";
    json arr = json::array();
    for (double gm : gammas) {
      ExperimentSpec r = s;
      r.gamma = gm;
      r.controller_variant = "right_ssp_free_left_knee";
      r.reduced = true;
      ExperimentResult x = run_experiment(r);
      R.md << "| " << sci(gm) << " | " << outcome(x) << " | " << pi_cell(x, true) << " | " << pi_cell(x, false) << " | "
           << pi_cell(x, true, true) << " | " << pi_cell(x, false, true) << " |\n";
      arr.push_back(result_json(x));
      red_runs.emplace(gm, std::move(x));
    }
    R.md << "\n";
    R.j["under_actuated"] = {{"full_controller", result_json(fullctl)}, {"reduced", arr}};
  });

  R.stage("6. peak and end errors (Table 13)", [&] {
    R.h2("6. Peak and end position errors (deg), fully vs under-actuated (Table 13's layout)");
    R.md << "| case | joint | peak |e| | end e |\n|---|---|---:|---:|\n";
    for (double gm : {1e-7, 1e-10}) {
      for (int which = 0; which < 2; ++which) {
        const ExperimentResult* r = nullptr;
        if (which == 0 && full_runs.count({0.9, gm})) r = &full_runs.at({0.9, gm});
        if (which == 1 && red_runs.count(gm)) r = &red_runs.at(gm);
        if (!r || !r->score.metrics) continue;
        const metrics::TrajectoryMetrics& m = *r->score.metrics;
        for (size_t i = 0; i < m.joint_names.size(); ++i)
          R.md << "| " << (which == 0 ? "full" : "under-actuated") << ", γ = " << sci(gm) << " | " << m.joint_names[i]
               << " | " << fmt("%.3f", m.peak_position_error_deg[i]) << " | "
               << (r->sim.completed ? fmt("%.3f", m.end_position_error_deg[i]) : "– (failed)") << " |\n";
      }
    }
    R.md << "\n";
  });

  R.stage("7. type I: left knee locked", [&] {
    R.h2("7. Type I fault: the left knee locked at its initial angle, controller designed for the 4-DOF locked model");
    ExperimentSpec s = base;
    s.faults = {{0.0, FaultKind::locked, "left_knee", {}}};
    s.controller_variant = "right_ssp_locked_left_knee";
    ExperimentResult r = run_experiment(s);
    R.p("γ = 10⁻⁷: " + outcome(r) + ", PI position " + pi_cell(r, true) + ", velocity " + pi_cell(r, false) +
        (r.score.swing_foot_error_m ? "; swing-foot error at the end " + swing_foot_cell(r) + " m." : "."));
    R.j["locked_left_knee"] = result_json(r);
  });

  R.stage("8. physically consistent choices", [&] {
    R.h2("8. The thesis' two slips: operating torque sign and torso reading");
    R.p("Position PI (completed runs) for γ = 10⁻⁵ … 10⁻¹⁰, t_f = 0.9 s: the thesis' settings beside the physical "
        "`inverse-dynamics` operating torque, on the thesis' model and on `leines2010-anatomical` (torso CoM 0.4114 m "
        "above the hip).");
    R.md << "| model | operating torque |";
    for (double gm : gammas) R.md << " γ = " << sci(gm) << " |";
    R.md << "\n|---|---|";
    for (size_t i = 0; i < gammas.size(); ++i) R.md << "---:|";
    R.md << "\n";
    json arr = json::array();
    for (const char* mdl : {"leines2010", "leines2010-anatomical"})
      for (OperatingTorque t : {OperatingTorque::thesis, OperatingTorque::inverse_dynamics}) {
        R.md << "| " << mdl << " | " << to_string(t) << " |";
        for (double gm : gammas) {
          ExperimentSpec s = thesis::experiment(mdl);
          s.torque = t, s.gamma = gm;
          ExperimentResult r = run_experiment(s);
          R.md << " " << (r.sim.completed ? pi_cell(r, true) : outcome(r)) << " |";
          json o = result_json(r);
          o["model"] = mdl, o["operating_torque"] = to_string(t);
          arr.push_back(o);
        }
        R.md << "\n";
      }
    R.md << "\n";
    R.j["physical"] = arr;
  });

  R.stage("9. every single-joint fault, both phases", [&] {
    R.h2("9. Beyond the thesis: every single-joint fault on both phases (γ = 10⁻⁷)");
    R.p("Free: the reduced-model controller of that free variant; locked: a controller designed for that locked "
        "model.");
    R.md << "| phase | joint | free: outcome | free: PI position | locked: outcome | locked: PI position "
            "|\n|---|---|---|---:|---|---:|\n";
    json arr = json::array();
    for (const char* ph : {"right_ssp", "left_ssp"}) {
      const Variant& full = find_variant(model, ph);
      for (int i = 0; i < full.num_q; ++i) {
        const std::string jn = full.coordinate_names[i];
        if (R.quick && jn != "left_knee" && jn != "right_knee") continue;
        ExperimentSpec f = thesis::experiment(model.name, ph);
        f.faults = {{0.0, FaultKind::free, jn, {}}};
        f.controller_variant = std::string(ph) + "_free_" + jn;
        f.reduced = true;
        ExperimentSpec l = thesis::experiment(model.name, ph);
        l.faults = {{0.0, FaultKind::locked, jn, {}}};
        l.controller_variant = std::string(ph) + "_locked_" + jn;
        ExperimentResult rf = run_experiment(f), rl = run_experiment(l);
        R.md << "| " << ph << " | " << jn << " | " << outcome(rf) << " | " << pi_cell(rf, true) << " | " << outcome(rl)
             << " | " << pi_cell(rl, true) << " |\n";
        json o{{"phase", ph}, {"joint", jn}, {"free", result_json(rf)}, {"locked", result_json(rl)}};
        arr.push_back(o);
      }
    }
    R.md << "\nLeft SSP, fully actuated, γ sweep (the counterpart of section 3):\n\n| γ | outcome | PI position | PI "
            "velocity |\n|---|---|---:|---:|\n";
    for (double gm : gammas) {
      ExperimentSpec s = thesis::experiment(model.name, "left_ssp");
      s.gamma = gm;
      ExperimentResult r = run_experiment(s);
      R.md << "| " << sci(gm) << " | " << outcome(r) << " | " << pi_cell(r, true) << " | " << pi_cell(r, false)
           << " |\n";
    }
    R.md << "\n";
    R.j["single_joint_faults"] = arr;
  });

  R.stage("10. plots and trajectories", [&] {
    R.h2("10. Plots");
    std::vector<std::pair<std::string, const ExperimentResult*>> plots;
    for (double gm : {1e-7, 1e-10})
      if (full_runs.count({0.9, gm}))
        plots.push_back({"errors_full_gamma" + fmt("%.0e", gm), &full_runs.at({0.9, gm})});
    for (double gm : {1e-7, 1e-10})
      if (red_runs.count(gm)) plots.push_back({"errors_free_left_knee_gamma" + fmt("%.0e", gm), &red_runs.at(gm)});
    for (auto& [stem, r] : plots) {
      R.files.push_back({stem + ".svg", error_plot_svg(*r, stem)});
      R.files.push_back({stem + ".csv", trajectory_csv(*r)});
      R.md << "- `" << stem << ".svg`, `" << stem << ".csv`\n";
    }
    if (full_runs.count({0.9, 1e-7}))
      add_sticks(R, full_runs.at({0.9, 1e-7}), "stick_full_gamma1e-07", "fully actuated, γ = 1e-7");
    if (red_runs.count(1e-7))
      add_sticks(R, red_runs.at(1e-7), "stick_free_left_knee_gamma1e-07", "left knee free, γ = 1e-7");
    for (double gm : {1e-5, 1e-6, 1e-7})
      if (full_runs.count({0.9, gm}))
        add_sticks(R, full_runs.at({0.9, gm}), "pose_gamma" + fmt("%.0e", gm), "γ = " + sci(gm));
    R.md << "- stick figures and final poses: `stick_*_sequence.svg`, `*_final_pose.svg`\n";
  });

  const double total = std::chrono::duration<double>(Clock::now() - R.t0).count();
  R.md << "\nTotal wall time: " << fmt("%.2f", total) << " s.\n";
  R.j["wall_time_s"] = total;
}

}  // namespace

Command add_reproduce_command(CLI::App& root) {
  auto out = std::make_shared<std::string>("reproduce");
  auto as_json = std::make_shared<bool>(false);
  auto quick = std::make_shared<bool>(false);
  CLI::App* c =
      root.add_subcommand("reproduce", "the thesis' whole experimental programme (chapter 4) on the default model");
  c->add_option("--out", *out, "output directory (report.md, reproduce.json, CSV, SVG)")->capture_default_str();
  c->add_flag("--json", *as_json, "print the JSON summary instead of the Markdown report");
  c->add_flag("--quick", *quick, "a reduced set of stages (for tests)");
  return {c, [out, as_json, quick] {
            Reproduction R;
            R.quick = *quick;
            run(R);
            std::filesystem::create_directories(*out);
            for (const auto& [name, content] : R.files) write_file(*out + "/" + name, content);
            write_file(*out + "/reproduce.json", R.j.dump(2) + "\n");
            write_file(*out + "/report.md", R.md.str());
            if (*as_json)
              std::cout << R.j.dump(2) << "\n";
            else
              std::cout << R.md.str();
          }};
}

}  // namespace bipedlqr::cli
