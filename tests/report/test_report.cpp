// The outputs of a simulated run: the trajectory CSV (header, rows, full precision, atomic write),
// the JSON summary (every documented key; completed, failed and under-actuated runs) and the SVG
// plots (rendered with rsvg-convert).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/gait/gait.h"
#include "runtime/linearize/linearize.h"
#include "runtime/metrics/performance_index.h"
#include "runtime/preset/thesis.h"
#include "runtime/report/atomic_file.h"
#include "runtime/report/run_plots.h"
#include "runtime/report/run_summary.h"
#include "runtime/report/trajectory_csv.h"
#include "runtime/riccati/lqr.h"
#include "runtime/simulate/simulate.h"
#include "tests/gait/svg_render_check.h"

using namespace bipedlqr;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const Model& leines() { return find_model("leines2010"); }
gait::Gait right_gait() { return gait::Gait(thesis::right_ssp_conditions(), 0.9); }

ControllerDesign design(const LinearModel& lm, double gamma) {
  CareResult r = lqr_identity_weights(lm.A, lm.B, gamma);
  return ControllerDesign{r.K, lm.state_names, lm.input_names, lm.u_star, "test"};
}

ControllerDesign thesis_controller(double gamma) {
  LinearizationOptions o = thesis::linearization_options();
  return design(linearize_at(find_variant(leines(), "right_ssp"), right_gait(), 0.0, o), gamma);
}

// The runs are computed once and shared by the test cases.
const SimulationResult& completed_run() {
  static const SimulationResult r =
      simulate(leines(), "right_ssp", right_gait(), {{0.0, thesis_controller(1e-7)}}, {}, thesis::simulation_options());
  return r;
}
const SimulationResult& collapsed_run() {  // u = 0: the stance knee buckles, failing after t_1
  static const SimulationResult r = [] {
    ControllerDesign none = thesis_controller(1e-7);
    none.K.setZero();
    return simulate(leines(), "right_ssp", right_gait(), {{0.0, none}}, {}, thesis::simulation_options());
  }();
  return r;
}

const SimulationResult& faulted_run() {  // the left knee swings free from 0.3 s, full controller
  static const SimulationResult r = simulate(leines(), "right_ssp", right_gait(), {{0.0, thesis_controller(1e-7)}},
                                             {{0.3, FaultKind::free, "left_knee", {}}}, thesis::simulation_options());
  return r;
}

std::string out_dir() { return BIPEDLQR_TEST_OUTPUT_DIR; }

std::size_t count(const std::string& s, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t at = s.find(part); at != std::string::npos; at = s.find(part, at + 1)) ++n;
  return n;
}

// The thesis' t_f and Δ, which every run here uses (the reports read them from the result).
metrics::MetricsOptions metrics_options() {
  metrics::MetricsOptions o;
  o.duration = thesis::kSspDuration;
  o.step = thesis::kStep;
  return o;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in.good());
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::stringstream ss(line);
  while (std::getline(ss, item, sep)) out.push_back(item);
  return out;
}

bool temporaries_left(const std::string& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) return true;
  return false;
}

const std::set<std::string> kSummaryKeys = {"status",
                                            "failure_kind",
                                            "failed_at_s",
                                            "failure",
                                            "pi_position",
                                            "pi_velocity",
                                            "pi_position_actuated",
                                            "pi_velocity_actuated",
                                            "peak_position_error_deg",
                                            "end_position_error_deg",
                                            "peak_velocity_error_deg_s",
                                            "end_velocity_error_deg_s",
                                            "peak_torque_nm",
                                            "wall_time_s",
                                            "dense_peak_position_error_deg",
                                            "swing_foot_error_m",
                                            "scored_until_s",
                                            "steps",
                                            "plant_variants"};

std::set<std::string> keys(const json& j) {
  std::set<std::string> k;
  for (auto it = j.begin(); it != j.end(); ++it) k.insert(it.key());
  return k;
}

const std::vector<std::string> kJoints = {"right_knee", "right_hip", "left_hip", "right_ankle", "left_knee"};

}  // namespace

TEST_CASE("trajectory CSV: named columns, one row per sample, numbers that read back exactly") {
  const SimulationResult& r = completed_run();
  REQUIRE(r.completed);
  const metrics::Trajectory& t = r.trajectory;
  const std::string path = out_dir() + "/completed_trajectory.csv";
  report::write_trajectory_csv(path, r);
  report::write_trajectory_csv(path, r);  // overwriting an existing file
  CHECK_FALSE(temporaries_left(out_dir()));

  const std::vector<std::string> lines = split(slurp(path), '\n');
  std::vector<std::string> expected{"time"};
  for (const char* prefix : {"q:", "qd:", "r:", "rd:", "u:"})
    for (const std::string& j : kJoints) expected.push_back(prefix + j);
  REQUIRE(lines.size() == static_cast<size_t>(t.num_samples()) + 1);
  CHECK(split(lines[0], ',') == expected);
  CHECK(report::trajectory_csv_columns(t) == expected);
  // Every value parses back to the double that was written.
  long mismatches = 0;
  for (int i = 0; i < t.num_samples(); ++i) {
    const std::vector<std::string> f = split(lines[static_cast<size_t>(i) + 1], ',');
    REQUIRE(f.size() == expected.size());
    auto same = [&](const std::string& s, double v) { mismatches += std::strtod(s.c_str(), nullptr) != v; };
    same(f[0], t.time[i]);
    for (int c = 0; c < 10; ++c) same(f[1 + c], t.state(i, c)), same(f[11 + c], t.reference(i, c));
    for (int c = 0; c < 5; ++c) same(f[21 + c], t.torque(i, c));
  }
  CHECK(mismatches == 0);
}

TEST_CASE("trajectory CSV: bad paths and bad trajectories are refused, naming the path") {
  const SimulationResult& r = completed_run();
  const std::string missing = out_dir() + "/no/such/dir/run.csv";
  try {
    report::write_trajectory_csv(missing, r);
    FAIL("no IoError");
  } catch (const IoError& e) {
    CHECK(std::string(e.what()).find(missing) != std::string::npos);
  }
  CHECK_THROWS_AS(report::write_trajectory_csv("", r), InvalidArgument);
  CHECK_THROWS_AS(report::write_trajectory_csv(out_dir(), r), InvalidArgument);  // a directory
  SimulationResult bad = r;
  bad.trajectory.state.conservativeResize(Eigen::NoChange, 9);
  const std::string bad_path = out_dir() + "/bad_trajectory.csv";
  std::remove(bad_path.c_str());
  CHECK_THROWS_AS(report::write_trajectory_csv(bad_path, bad), InvalidArgument);
  CHECK_FALSE(fs::exists(bad_path));  // nothing written
  CHECK_FALSE(temporaries_left(out_dir()));
}

TEST_CASE("JSON summary of a completed run: every documented key, figures equal to compute_metrics") {
  const SimulationResult& r = completed_run();
  const report::RunScore s = report::score_run(leines(), "right_ssp", r);
  const json j = report::summary_json(r, s);
  CHECK(keys(j) == kSummaryKeys);
  CHECK(j["status"] == "completed");
  CHECK(j["failed_at_s"].is_null());
  CHECK(j["failure"].is_null());
  CHECK(s.scored_duration == 0.9);
  CHECK(s.scored_instants == 10);
  CHECK(j["scored_until_s"].get<double>() == 0.9);

  const metrics::TrajectoryMetrics m = metrics::compute_metrics(r.trajectory, metrics_options());
  CHECK(j["pi_position"].get<double>() == m.all.position);
  CHECK(j["pi_velocity"].get<double>() == m.all.velocity);
  // Fully actuated: the actuated PI is the whole PI.
  CHECK(s.actuated == kJoints);
  CHECK(j["pi_position_actuated"].get<double>() == doctest::Approx(m.all.position).epsilon(1e-13));
  CHECK(j["pi_velocity_actuated"].get<double>() == doctest::Approx(m.all.velocity).epsilon(1e-13));
  for (const char* key : {"peak_position_error_deg", "end_position_error_deg", "peak_velocity_error_deg_s",
                          "end_velocity_error_deg_s", "dense_peak_position_error_deg", "peak_torque_nm"}) {
    CAPTURE(key);
    REQUIRE(j[key].is_object());
    CHECK(keys(j[key]) == std::set<std::string>(kJoints.begin(), kJoints.end()));
  }
  for (int c = 0; c < 5; ++c) {
    CHECK(j["peak_position_error_deg"][kJoints[c]].get<double>() == m.peak_position_error_deg[c]);
    CHECK(j["end_velocity_error_deg_s"][kJoints[c]].get<double>() == m.end_velocity_error_deg_per_s[c]);
    CHECK(j["dense_peak_position_error_deg"][kJoints[c]].get<double>() == m.dense_peak_position_error_deg[c]);
    CHECK(j["peak_torque_nm"][kJoints[c]].get<double>() == m.peak_abs_torque[c]);
    // The dense peak covers the step instants too.
    CHECK(m.dense_peak_position_error_deg[c] >= m.peak_position_error_deg[c]);
  }
  CHECK(j["steps"].get<long>() == r.steps);
  CHECK(j["plant_variants"] == json::array({"right_ssp"}));
  CHECK(j["wall_time_s"].get<double>() > 0.0);

  // The swing foot error, recomputed independently from link_endpoints: the left shank's lower end.
  const Variant& v = find_variant(leines(), "right_ssp");
  auto left_foot = [&](const Eigen::VectorXd& q) {
    std::vector<double> E(4 * static_cast<size_t>(v.num_links));
    v.link_endpoints(q.data(), nullptr, E.data());
    const int l = 4;
    REQUIRE(std::string(v.link_names[l]) == "left_shank");
    return Eigen::Vector2d(E[4 * l + 2], E[4 * l + 3]);
  };
  const int last = r.trajectory.num_samples() - 1;
  const Eigen::VectorXd q = r.trajectory.state.row(last).head(5).transpose();
  const Eigen::VectorXd q_ideal = right_gait().position(0.9);  // the gait's order is the phase's here
  const double expected = (left_foot(q) - left_foot(q_ideal)).norm();
  REQUIRE(j["swing_foot_error_m"].is_number());
  CHECK(j["swing_foot_error_m"].get<double>() == doctest::Approx(expected).epsilon(1e-9));
  CHECK(expected > 0.0);
  CHECK(expected < 0.05);  // peak errors under 5°: the foot lands within centimetres
  MESSAGE("completed run: PI " << m.all.position << " deg^2, swing foot " << expected * 1e3 << " mm off");
  // The document round-trips through text.
  CHECK(json::parse(j.dump()) == j);
  std::ofstream(out_dir() + "/completed_summary.json") << j.dump(2) << "\n";
}

TEST_CASE("JSON summary of a failed run (zero gain): failed_at, scored over the step instants reached") {
  const SimulationResult& r = collapsed_run();
  REQUIRE_FALSE(r.completed);
  const report::RunScore s = report::score_run(leines(), "right_ssp", r);
  const json j = report::summary_json(r, s);
  CHECK(keys(j) == kSummaryKeys);
  CHECK(j["status"] == "failed");
  REQUIRE(j["failed_at_s"].is_number());
  CHECK(j["failed_at_s"].get<double>() == r.failed_at);
  CHECK(j["failure"].get<std::string>() == r.failure);
  CHECK_FALSE(r.failure.empty());
  // Scored over t_0 … t_K, K = floor(failed_at / Δ).
  const int K = static_cast<int>(std::floor(r.failed_at / 0.1 + 1e-9));
  REQUIRE(K >= 1);
  CHECK(s.scored_instants == K + 1);
  CHECK(s.scored_duration == doctest::Approx(K * 0.1).epsilon(1e-12));
  CHECK(j["scored_until_s"].get<double>() == s.scored_duration);
  metrics::MetricsOptions mo = metrics_options();
  mo.duration = K * 0.1;
  const metrics::TrajectoryMetrics m = metrics::compute_metrics(r.trajectory, mo);
  CHECK(j["pi_position"].get<double>() == m.all.position);
  CHECK(j["pi_velocity"].get<double>() == m.all.velocity);
  CHECK(j["peak_position_error_deg"].is_object());
  // The end of the SSP was never reached.
  CHECK(j["end_position_error_deg"].is_null());
  CHECK(j["end_velocity_error_deg_s"].is_null());
  CHECK(j["swing_foot_error_m"].is_null());
  CHECK(j["dense_peak_position_error_deg"].is_object());
  MESSAGE("zero gain: failed at " << r.failed_at << " s (" << r.failure << "), PI over " << K + 1 << " instants "
                                  << m.all.position << " deg^2");
  std::ofstream(out_dir() + "/failed_summary.json") << j.dump(2) << "\n";
}

TEST_CASE("a run that fails before the first step instant has no PI") {
  SimulationOptions o = thesis::simulation_options();
  o.min_hip_height = 10.0;  // "fallen" from the first step on
  const SimulationResult r = simulate(leines(), "right_ssp", right_gait(), {{0.0, thesis_controller(1e-7)}}, {}, o);
  REQUIRE_FALSE(r.completed);
  REQUIRE(r.failed_at < 0.1);
  const report::RunScore s = report::score_run(leines(), "right_ssp", r);
  CHECK_FALSE(s.metrics.has_value());
  CHECK(s.scored_duration == 0.0);
  const json j = report::summary_json(r, s);
  CHECK(keys(j) == kSummaryKeys);
  for (const char* key :
       {"pi_position", "pi_velocity", "pi_position_actuated", "pi_velocity_actuated", "peak_position_error_deg",
        "peak_velocity_error_deg_s", "end_position_error_deg", "swing_foot_error_m", "scored_until_s"}) {
    CAPTURE(key);
    CHECK(j[key].is_null());
  }
  CHECK(j["dense_peak_position_error_deg"].is_object());
  CHECK(j["peak_torque_nm"].is_object());
  // Its plots still render; the last stick frame is the state at the failure.
  const std::vector<int> rows = report::stick_frame_rows(r);
  REQUIRE_FALSE(rows.empty());
  CHECK(rows.back() == r.trajectory.num_samples() - 1);
  CHECK_NOTHROW(report::write_plots(out_dir() + "/early_failure", leines(), "right_ssp", r));
}

TEST_CASE("under-actuated run (free left knee, reduced controller): the actuated PI leaves the free joint out") {
  const Variant& free_knee = find_variant(leines(), "right_ssp_free_left_knee");
  LinearizationOptions th = thesis::linearization_options();
  ControllerDesign reduced =
      design(linearize_reduced_at(free_knee, find_variant(leines(), "right_ssp"), right_gait(), 0.0, th), 1e-7);
  const SimulationResult r = simulate(leines(), "right_ssp", right_gait(), {{0.0, reduced}},
                                      {{0.0, FaultKind::free, "left_knee", {}}}, thesis::simulation_options());
  const report::RunScore s = report::score_run(leines(), "right_ssp", r);
  CHECK(s.actuated == std::vector<std::string>{"right_knee", "right_hip", "left_hip", "right_ankle"});
  REQUIRE(s.metrics.has_value());
  // Recomputed by hand from the step-instant errors.
  const Eigen::MatrixXd ep = metrics::position_error_deg(r.trajectory);
  double pi_actuated = 0, pi_all = 0;
  for (int k = 0; k < s.scored_instants; ++k) {
    const int row = s.metrics->step_rows[k];
    for (int c = 0; c < 5; ++c) (c < 4 ? pi_actuated : pi_all) += ep(row, c) * ep(row, c);
  }
  pi_all += pi_actuated;
  const json j = report::summary_json(r, s);
  CHECK(j["pi_position_actuated"].get<double>() == doctest::Approx(pi_actuated).epsilon(1e-12));
  CHECK(j["pi_position"].get<double>() == doctest::Approx(pi_all).epsilon(1e-12));
  CHECK(j["pi_position_actuated"].get<double>() < j["pi_position"].get<double>());
  CHECK(j["plant_variants"] == json::array({"right_ssp_free_left_knee"}));
  CHECK(j["peak_torque_nm"]["left_knee"].get<double>() == 0.0);
  // An explicit subset overrides the default.
  report::ScoreOptions so;
  so.actuated = {"right_knee"};
  CHECK(report::score_run(leines(), "right_ssp", r, so).actuated == std::vector<std::string>{"right_knee"});
  so.actuated = {"nose"};
  CHECK_THROWS_AS(report::score_run(leines(), "right_ssp", r, so), InvalidArgument);
  MESSAGE("free left knee, reduced controller: " << j["status"] << ", PI actuated " << pi_actuated << " of " << pi_all);
}

TEST_CASE("score_run refuses a wrong phase, a passive variant and a result with bad timing") {
  const SimulationResult& r = completed_run();
  CHECK_THROWS_AS(report::score_run(leines(), "no_ssp", r), InvalidArgument);
  CHECK_THROWS_AS(report::score_run(leines(), "right_ssp_free_left_knee", r), InvalidArgument);
  CHECK_THROWS_AS(report::score_run(leines(), "left_ssp", r), InvalidArgument);  // other coordinates
  SimulationResult coarse = r;
  coarse.step = 0.2;  // does not divide 0.9
  CHECK_THROWS_WITH_AS(
      report::score_run(leines(), "right_ssp", coarse),
      doctest::Contains("score_run: the run's timing: step = 0.2 s does not divide duration t_f = 0.9 s"),
      InvalidArgument);
  SimulationResult longer = r;
  longer.duration = 1.8;  // longer than its trajectory: the run did not complete that
  CHECK_THROWS_WITH_AS(report::score_run(leines(), "right_ssp", longer), doctest::Contains("before t_f = 1.8"),
                       InvalidArgument);
  SimulationResult other = r;
  other.trajectory.torque_names.pop_back();
  other.trajectory.torque.conservativeResize(Eigen::NoChange, 4);
  CHECK_THROWS_AS(report::summary_json(other, report::score_run(leines(), "right_ssp", r)), InvalidArgument);
}

TEST_CASE("a result that simulate() did not time (step or t_f 0, negative, not finite) is refused by every report") {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  for (const std::pair<double, double>& timing : std::vector<std::pair<double, double>>{
           {0.9, 0.0}, {0.0, 0.1}, {0.0, 0.0}, {0.9, -0.1}, {-0.9, 0.1}, {0.9, nan}, {inf, 0.1}, {0.9, inf}}) {
    const double duration = timing.first, step = timing.second;  // C++17: CAPTURE's lambda cannot take a binding
    CAPTURE(duration);
    CAPTURE(step);
    SimulationResult r = completed_run();
    r.duration = duration, r.step = step;
    const std::string why = "the run's duration t_f = " + format_number(duration) +
                            " s and step Δ = " + format_number(step) + " s must be finite and > 0";
    CHECK_THROWS_WITH_AS(report::score_run(leines(), "right_ssp", r), doctest::Contains(("score_run: " + why).c_str()),
                         InvalidArgument);
    CHECK_THROWS_WITH_AS(report::stick_frame_rows(r), doctest::Contains(("stick_frame_rows: " + why).c_str()),
                         InvalidArgument);
    CHECK_THROWS_WITH_AS(report::render_joint_errors(r), doctest::Contains(("render_joint_errors: " + why).c_str()),
                         InvalidArgument);
    CHECK_THROWS_WITH_AS(report::render_stick_sequence(leines(), "right_ssp", r),
                         doctest::Contains(("render_stick_sequence: " + why).c_str()), InvalidArgument);
    const std::string dir = out_dir() + "/untimed_plots";
    fs::remove_all(dir);
    CHECK_THROWS_AS(report::write_plots(dir, leines(), "right_ssp", r), InvalidArgument);
    CHECK_FALSE(fs::exists(dir));  // nothing written
  }
}

TEST_CASE("the reports read the run's own t_f and Δ, not the thesis' or a caller's") {
  // simulate() copies them into the result.
  SimulationOptions o = thesis::simulation_options();
  o.step = 0.3;
  const SimulationResult coarse =
      simulate(leines(), "right_ssp", right_gait(), {{0.0, thesis_controller(1e-7)}}, {}, o);
  CHECK(coarse.duration == thesis::kSspDuration);
  CHECK(coarse.step == 0.3);
  // Scored, and drawn, at its own four instants 0, 0.3, 0.6, 0.9 s, where a caller passing the thesis'
  // Δ = 0.1 s would have taken ten.
  const report::RunScore s = report::score_run(leines(), "right_ssp", coarse);
  REQUIRE(s.metrics.has_value());
  CHECK(s.scored_instants == 4);
  CHECK(s.metrics->grid.step == doctest::Approx(0.3));
  metrics::MetricsOptions mo = metrics_options();
  mo.step = 0.3;
  mo.subset = s.actuated;
  CHECK(s.metrics->all.position == metrics::compute_metrics(coarse.trajectory, mo).all.position);
  CHECK(report::stick_frame_rows(coarse).size() == 4);
  const std::string sequence = report::render_stick_sequence(leines(), "right_ssp", coarse);
  CHECK(count(sequence, "the SSP every 0.3 s") == 1);
  CHECK(count(sequence, ">0.1 s</text>") == 0);

  // The same trajectory read with another Δ that divides t_f: the result's step is what counts.
  SimulationResult relabelled = completed_run();
  relabelled.step = 0.3;
  CHECK(report::score_run(leines(), "right_ssp", relabelled).scored_instants == 4);
  CHECK(report::score_run(leines(), "right_ssp", completed_run()).scored_instants == 10);
  CHECK(report::stick_frame_rows(relabelled).size() == 4);

  // A failed run's error plots span the result's t_f: the time axis of each of the 20 panels runs
  // on to 1.5 s when it says 1.8 s, and stops at 0.8 s for its own 0.9 s.
  SimulationResult longer = collapsed_run();
  longer.duration = 1.8;
  const std::string wide = report::render_joint_errors(longer), own = report::render_joint_errors(collapsed_run());
  CHECK(count(wide, ">1.5</text>") >= 20);
  CHECK(count(own, ">1.5</text>") < 20);
  CHECK(count(own, ">0.8</text>") >= 20);
}

TEST_CASE("stick frames: the link_endpoints segments, every step instant of the run") {
  const Variant& v = find_variant(leines(), "right_ssp");
  const Eigen::VectorXd q0 = right_gait().position(0.0);
  const plot::StickFrame f = report::stick_frame(v, q0.data(), leines().trunk_link);
  REQUIRE(f.size() == 5);
  // The stance shank (style 1) ends at the stance foot, the origin; the torso is style 0.
  CHECK(f[2].style == 1);
  CHECK(f[2].to.norm() < 1e-12);
  CHECK(f[0].style == 0);
  CHECK(f[1].style == 1);
  CHECK(f[3].style == 2);
  CHECK(f[4].style == 2);
  // Consecutive links meet: the right thigh's lower end is the right shank's upper end (the knee).
  CHECK((f[1].to - f[2].from).norm() < 1e-12);
  CHECK(report::stick_frame_rows(completed_run()).size() == 10);
  const SimulationResult& failed = collapsed_run();
  const int K = static_cast<int>(std::floor(failed.failed_at / 0.1 + 1e-9));
  CHECK(report::stick_frame_rows(failed).size() == static_cast<size_t>(K + 2));
}

TEST_CASE("SVG plots of a completed and a failed run are written atomically and render with rsvg-convert") {
  for (const SimulationResult* r : {&completed_run(), &collapsed_run()}) {
    const std::string name = r->completed ? "completed" : "failed";
    const std::string dir = out_dir() + "/plots_" + name;
    fs::remove_all(dir);
    const report::PlotFiles files = report::write_plots(dir, leines(), "right_ssp", *r);
    CHECK_FALSE(temporaries_left(dir));
    for (const std::string& path : {files.joint_errors, files.stick_sequence, files.final_pose}) {
      CAPTURE(path);
      REQUIRE(fs::exists(path));
      const std::string svg = slurp(path);
      CHECK(svg.rfind("<?xml", 0) == 0);
      plot::testing::check_renders(svg, name + "_" + fs::path(path).stem().string());
    }
  }
  // Plots into a path that is a file: an IoError naming it.
  const std::string file = out_dir() + "/completed_trajectory_file";
  std::ofstream(file) << "x";
  CHECK_THROWS_AS(report::write_plots(file, leines(), "right_ssp", completed_run()), IoError);
}

TEST_CASE("error plots: reference, state and torque beside the errors; faults marked in every panel") {
  constexpr std::size_t kPanels = 4 * 5;  // four panels per joint
  report::PlotOptions o;
  o.title = "right_ssp";
  o.faults = {{0.3, FaultKind::free, "left_knee", {}}};
  o.controller = report::controller_label(false, "right_ssp", 1e-7, {0.0});
  CHECK(o.controller == "full (right_ssp), γ = 1e-07");
  const SimulationResult& faulted = faulted_run();
  REQUIRE(faulted.completed);
  const std::string svg = report::render_joint_errors(faulted, o);
  CHECK(svg == report::render_joint_errors(faulted, o));
  for (const std::string& j : kJoints) {
    CAPTURE(j);
    CHECK(count(svg, ">" + j + ": reference r (dashed), state x</text>") == 1);
    CHECK(count(svg, ">" + j + ": position error r − x</text>") == 1);
    CHECK(count(svg, ">" + j + ": velocity error</text>") == 1);
    CHECK(count(svg, ">" + j + ": torque u</text>") == 1);
  }
  CHECK(count(svg, ">u (N·m)</text>") == kPanels / 4);
  // The fault: a label in every panel, and the subtitle names it with the controller.
  CHECK(count(svg, ">left_knee free at 0.30 s</text>") == kPanels);
  CHECK(count(svg, ">left_knee free at 0.30 s — controller: full (right_ssp), γ = 1e-07</text>") == 1);
  CHECK(count(svg, "fell at") == 0);
  plot::testing::check_renders(svg, "errors_faulted");

  // The same figure of a clean run has no fault marker and says so.
  o.faults.clear();
  const std::string clean = report::render_joint_errors(completed_run(), o);
  CHECK(count(clean, "free at") == 0);
  CHECK(count(clean, "stroke-dasharray=\"4 3\"") == 0);
  CHECK(count(clean, ">no fault — controller: full (right_ssp), γ = 1e-07</text>") == 1);
  // Without a controller or fault to name, no subtitle at all.
  CHECK(count(report::render_joint_errors(completed_run()), "no fault") == 0);

  // A reduced design on the free variant is named as such.
  CHECK(report::controller_label(true, "right_ssp_free_left_knee", 1e-7, {0.0, 0.1, 0.8}) ==
        "reduced (right_ssp_free_left_knee), γ = 1e-07, 3 gains scheduled from 0 to 0.8 s");
  report::PlotOptions locked;
  locked.faults = {{0.25, FaultKind::locked, "left_knee", 0.5}};
  CHECK(report::run_description(faulted, locked) == "left_knee locked at 0.25 s, at 28.6°");
}

TEST_CASE("error plots of a failed run mark the failure in every panel, over 0 … t_f") {
  const SimulationResult& failed = collapsed_run();
  REQUIRE_FALSE(failed.completed);
  char at[32];
  std::snprintf(at, sizeof at, "%.3f s", failed.failed_at);
  const std::string label =
      std::string(failed.failure_kind == FailureKind::fall ? "fell at " : "integration failed at ") + at;
  const std::string svg = report::render_joint_errors(failed);
  CHECK(count(svg, ">" + label + "</text>") == 4 * 5);
  CHECK(count(svg, "(" + label + ")</text>") == 1);                         // the title
  CHECK(count(svg, ">" + label + ": " + failed.failure + "</text>") == 1);  // the subtitle, with the cause
  CHECK(svg.find(">0.8</text>") != std::string::npos);                      // the time axis runs on to t_f = 0.9 s
  plot::testing::check_renders(svg, "errors_failed");
  // A fault the run did not live to see is named but not drawn.
  report::PlotOptions o;
  o.faults = {{0.85, FaultKind::free, "left_knee", {}}};
  REQUIRE(failed.failed_at < 0.85);
  const std::string late = report::render_joint_errors(failed, o);
  CHECK(count(late, ">left_knee free at 0.85 s</text>") == 0);
  CHECK(count(late, "left_knee free at 0.85 s (not reached)") == 1);
}

TEST_CASE("stick sequence of a run: legend of stick_frame's styles, a time per frame, the run's subtitle") {
  report::PlotOptions o;
  o.faults = {{0.3, FaultKind::free, "left_knee", {}}};
  o.controller = "full (right_ssp), γ = 1e-07";
  const std::string svg = report::render_stick_sequence(leines(), "right_ssp", faulted_run(), o);
  for (const char* entry : {">stance leg (right)</text>", ">swing leg</text>", ">torso</text>"})
    CHECK_MESSAGE(count(svg, entry) == 1, entry);
  // The key names the ten step instants; the first and last frames are labelled on the figure too.
  for (const char* t : {">0.1 s</text>", ">0.5 s</text>", ">0.8 s</text>"}) CHECK_MESSAGE(count(svg, t) == 1, t);
  CHECK(count(svg, ">0 s</text>") == 2);
  CHECK(count(svg, ">0.9 s</text>") == 2);
  CHECK(count(svg, ">left_knee free at 0.30 s — controller: full (right_ssp), γ = 1e-07</text>") == 1);
  plot::testing::check_renders(svg, "stick_sequence_faulted");
  // A failed run's last frame is the state at the failure, labelled with its time.
  const SimulationResult& failed = collapsed_run();
  const std::string at = format_number(failed.failed_at, 3) + " s";
  CHECK(count(report::render_stick_sequence(leines(), "right_ssp", failed), ">" + at + "</text>") == 2);
}

TEST_CASE("final pose of a run: the panels say which is the reference and which the simulated pose") {
  const std::string svg = report::render_final_pose(leines(), "right_ssp", completed_run());
  CHECK(count(svg, ">Reference pose r(t_f), t_f = 0.9 s</text>") == 1);
  CHECK(count(svg, ">Simulated pose x(t_f), with r(t_f) dashed</text>") == 1);
  CHECK(count(svg, ">the reference pose r(t_f)</text>") == 1);  // the dashed ghost's legend entry
  for (const char* entry : {">stance leg (right)</text>", ">swing leg</text>", ">torso</text>"})
    CHECK_MESSAGE(count(svg, entry) == 1, entry);
  plot::testing::check_renders(svg, "final_pose_completed");
  // A failed run shows both poses at the failure and says so.
  const SimulationResult& failed = collapsed_run();
  const std::string at = format_number(failed.trajectory.time[failed.trajectory.num_samples() - 1], 3);
  const std::string f = report::render_final_pose(leines(), "right_ssp", failed);
  CHECK(count(f, ">Reference pose r(t) at the failure, t = " + at + " s</text>") == 1);
  CHECK(count(f, ">Simulated pose x(t), with r(t) dashed</text>") == 1);
  CHECK(count(f, ">the reference pose r(t)</text>") == 1);
  CHECK(count(f, "t_f") == 0);
}
