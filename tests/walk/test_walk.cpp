// Walking many steps: a walk with the thesis' reset repeats one step mirrored; with the impact map
// every transition is the impact of the step's end state; the stance foot's checks end a walk; the
// Poincaré map's fixed point is one and its multipliers are the rate at which a walk settles.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "runtime/preset/thesis.h"
#include "runtime/walk/impact.h"
#include "runtime/walk/poincare.h"
#include "runtime/walk/walk.h"
#include "runtime/walk/walk_json.h"

using namespace bipedlqr;
using Eigen::VectorXd;

namespace {

WalkSpec thesis_walk(int steps, DoubleSupportMode dsp) {
  WalkSpec w;
  w.step = thesis::experiment();
  w.step.torque = OperatingTorque::inverse_dynamics;  // physics first
  w.steps = steps;
  w.dsp = dsp;
  return w;
}

VectorXd end_state(const WalkStep& s) {
  const metrics::Trajectory& tr = s.run.trajectory;
  return tr.state.row(tr.num_samples() - 1).transpose();
}

}  // namespace

TEST_CASE("with --dsp reset a fault-free walk repeats one step, mirrored") {
  const WalkResult w = Walker(thesis_walk(6, DoubleSupportMode::reset)).walk();
  INFO(w.failure);
  REQUIRE(w.completed);
  REQUIRE(w.steps.size() == 6);
  CHECK(w.designs == 2);  // one design per phase, cached for every later step
  const WalkStep& first = w.steps.front();
  for (std::size_t k = 1; k < w.steps.size(); ++k) {
    const WalkStep& s = w.steps[k];
    CHECK(s.phase == (k % 2 ? "left_ssp" : "right_ssp"));
    CHECK(std::abs(s.duration - first.duration) < 1e-9);
    CHECK(std::abs(s.step_length - first.step_length) < 1e-9);
    // The phases' coordinates mirror each other (left_knee for right_knee, …): the states are the
    // same numbers at every step instant kΔ (rows both runs have, whatever their error control's
    // steps in between) and at touchdown.
    auto row_at = [](const metrics::Trajectory& tr, double t) {
      for (int r = tr.num_samples() - 1; r >= 0; --r)
        if (std::abs(tr.time[r] - t) < 1e-12) return r;
      return -1;
    };
    double state_gap = 0, torque_gap = 0;
    for (int i = 0; i * thesis::kStep < s.duration; ++i) {
      const int a = row_at(first.run.trajectory, i * thesis::kStep), b = row_at(s.run.trajectory, i * thesis::kStep);
      REQUIRE((a >= 0 && b >= 0));
      state_gap = std::max(state_gap,
                           (first.run.trajectory.state.row(a) - s.run.trajectory.state.row(b)).cwiseAbs().maxCoeff());
      torque_gap = std::max(
          torque_gap, (first.run.trajectory.torque.row(a) - s.run.trajectory.torque.row(b)).cwiseAbs().maxCoeff());
    }
    state_gap = std::max(state_gap, (end_state(first) - end_state(s)).cwiseAbs().maxCoeff());
    MESSAGE("step " << k + 1 << ": mirror gap " << state_gap << " (state), " << torque_gap << " N·m");
    CHECK(state_gap < 1e-9);
    // u = K (r − x) with gains of about 1/√γ ≈ 3·10³: the torques agree to the state's gap times that.
    CHECK(torque_gap < 1e-9 * 1e4);
    // Each stance foot is the last one's landing point.
    CHECK(std::abs(s.stance_foot.x() - w.steps[k - 1].stance_foot.x() - w.steps[k - 1].step_length) < 1e-12);
    CHECK(std::abs(s.start_time - w.steps[k - 1].start_time - w.steps[k - 1].duration) < 1e-12);
  }
}

TEST_CASE("with --dsp impact each step starts from the impact of the last one's end") {
  const WalkSpec spec = thesis_walk(6, DoubleSupportMode::impact);
  const WalkResult w = Walker(spec).walk();
  MESSAGE("impact walk: " << (w.completed ? "completed" : w.failure) << ", " << w.steps_completed << " steps");
  // Reported honestly either way: a failure names its step and cause.
  if (!w.completed) {
    CHECK(w.failed_step == w.steps_completed);
    CHECK(w.failure.find("step " + std::to_string(w.failed_step + 1)) == 0);
    CHECK(w.failure_kind != WalkFailure::none);
  } else {
    CHECK(w.steps_completed == 6);
  }
  const Model& m = find_model(spec.step.model);
  for (int k = 0; k + 1 < static_cast<int>(w.steps.size()); ++k) {
    const WalkStep& s = w.steps[static_cast<std::size_t>(k)];
    const Variant& v = find_variant(m, s.phase);
    const VectorXd x = end_state(s);
    const ImpactResult ir = impact_map(v, x.head(v.num_q), x.tail(v.num_q));
    const VectorXd next = w.steps[static_cast<std::size_t>(k) + 1].run.trajectory.state.row(0).transpose();
    CHECK((next.head(v.num_q) - ir.q_plus).cwiseAbs().maxCoeff() < 1e-14);
    CHECK((next.tail(v.num_q) - ir.qd_plus).cwiseAbs().maxCoeff() < 1e-14);
    CHECK(s.kinetic_energy_after <= s.kinetic_energy_before);
    CHECK(s.kinetic_energy_before == doctest::Approx(ir.kinetic_energy_before).epsilon(1e-14));
    // Every step of the event walk ends with the swing foot on the ground.
    CHECK(std::abs(s.touchdown_point.y()) < 1e-9);
  }
}

TEST_CASE("a friction coefficient below the walk's friction ratio ends it with a slip") {
  WalkSpec spec = thesis_walk(3, DoubleSupportMode::impact);
  const WalkResult free_walk = Walker(spec).walk();
  REQUIRE(free_walk.steps.size() >= 2);
  const double ratio0 = free_walk.steps[0].max_friction_ratio;
  REQUIRE(ratio0 > 0);
  spec.friction = 0.5 * ratio0;
  const WalkResult w = Walker(spec).walk();
  CHECK_FALSE(w.completed);
  CHECK(w.failure_kind == WalkFailure::foot_slip);
  CHECK(w.failed_step == 0);
  CHECK(w.steps_completed == 0);
  REQUIRE(w.steps.front().foot_slip_time.has_value());
  CHECK(w.failure.find("slip") != std::string::npos);
  // The step ends where the foot lets go: its trajectory, its duration and its own failure.
  const WalkStep& slipped = w.steps.front();
  const metrics::Trajectory& tr = slipped.run.trajectory;
  CHECK(tr.time[tr.num_samples() - 1] == *slipped.foot_slip_time);
  CHECK(slipped.duration == *slipped.foot_slip_time);
  CHECK_FALSE(slipped.touched_down);
  CHECK(slipped.failure_kind == WalkFailure::foot_slip);
  CHECK(slipped.max_friction_ratio > *spec.friction);
  // Above every step's ratio nothing slips.
  double worst = 0;
  for (const WalkStep& s : free_walk.steps) worst = std::max(worst, s.max_friction_ratio);
  spec.friction = 1.01 * worst;
  const WalkResult held = Walker(spec).walk();
  CHECK(held.failure_kind != WalkFailure::foot_slip);
}

TEST_CASE("touchdown by time ends every step at t_f") {
  WalkSpec spec = thesis_walk(3, DoubleSupportMode::reset);
  spec.touchdown = TouchdownMode::time;
  const WalkResult w = Walker(spec).walk();
  INFO(w.failure);
  REQUIRE(w.completed);
  for (const WalkStep& s : w.steps) CHECK(s.duration == doctest::Approx(thesis::kSspDuration).epsilon(1e-12));
}

TEST_CASE("the Poincaré map's fixed point is one, and its multipliers are the rate a walk settles at") {
  const WalkSpec spec = thesis_walk(14, DoubleSupportMode::impact);
  const WalkResult w = Walker(spec).walk();
  REQUIRE(w.completed);
  const PoincareResult p = analyze_poincare(spec, end_state(w.steps.front()));
  MESSAGE("fixed point found: " << p.fixed_point_found << " in " << p.iterations << " iterations, spectral radius "
                                << p.spectral_radius);
  REQUIRE(p.fixed_point_found);
  CHECK(p.map_steps == 1);
  REQUIRE(p.multipliers.size() == 10);
  // P(x*) = x*: a step from the fixed point's impact ends at the fixed point again.
  PoincareOptions tight;
  WalkSpec check = spec;
  check.step.integrator.rtol = tight.rtol, check.step.integrator.atol = tight.atol;
  Walker walker(check);
  const VectorXd start = walker.transition(2, p.fixed_point);
  const WalkStep s = walker.run_step(3, start);
  REQUIRE(s.touched_down);
  CHECK((end_state(s) - p.fixed_point).cwiseAbs().maxCoeff() < 1e-7);
  // The walk settles onto the fixed point at the rate of the largest multiplier: the distance of
  // late step ends from x* shrinks by about ρ per step (an independent estimate: the walk's own
  // steps at the walk's tolerances, against the map's finite differences).
  std::vector<double> distance;
  for (const WalkStep& st : w.steps) distance.push_back((end_state(st) - p.fixed_point).norm());
  const std::size_t late = distance.size() - 4;
  const double rate = std::pow(distance[late + 3] / distance[late], 1.0 / 3);
  MESSAGE("observed contraction per step " << rate << ", spectral radius " << p.spectral_radius);
  CHECK(rate == doctest::Approx(p.spectral_radius).epsilon(0.1));
  CHECK(p.stable == (p.spectral_radius < 1));
  // One multiplier is zero by construction (the map's image lies on the touchdown surface).
  CHECK(std::abs(p.multipliers.back()) < 1e-6);
  const nlohmann::json j = poincare_json(p);
  CHECK(j["floquet_multipliers"].size() == 10);
  CHECK(j["floquet_multipliers"][0].size() == 2);
}

TEST_CASE("with --dsp reset the Poincaré map is constant") {
  const WalkSpec spec = thesis_walk(1, DoubleSupportMode::reset);
  const WalkResult w = Walker(spec).walk();
  REQUIRE(w.completed);
  const PoincareResult p = analyze_poincare(spec, end_state(w.steps.front()));
  CHECK(p.fixed_point_found);
  CHECK(p.spectral_radius < 1e-9);
  CHECK(p.message.find("constant") != std::string::npos);
}

TEST_CASE("a walk's JSON has the documented keys") {
  const WalkResult w = Walker(thesis_walk(2, DoubleSupportMode::impact)).walk();
  const nlohmann::json j = walk_json(w);
  for (const char* k : {"status", "steps_completed", "failure", "failure_kind", "steps", "designs", "touchdown", "dsp"})
    CHECK_MESSAGE(j.contains(k), k);
  REQUIRE(j["steps"].size() == w.steps.size());
  for (const char* k : {"phase", "duration_s", "step_length_m", "touchdown_error_m", "impact_energy_loss_j",
                        "pi_position", "pi_velocity", "min_normal_force_n", "max_friction_ratio", "hip_progress_m",
                        "peak_torque_nm", "deepest_penetration"})
    CHECK_MESSAGE(j["steps"][0].contains(k), k);
  CHECK(j["steps"][0]["impact_energy_loss_j"].get<double>() ==
        doctest::Approx(w.steps[0].kinetic_energy_before - w.steps[0].kinetic_energy_after));
}

TEST_CASE("a locked joint stays locked through the walk's impacts, at the relabelled angle") {
  WalkSpec spec = thesis_walk(4, DoubleSupportMode::impact);
  spec.step.faults.push_back({0.3, FaultKind::locked, "left_knee", {}});
  const WalkResult w = Walker(spec).walk();
  MESSAGE("locked left knee walk: " << (w.completed ? "completed" : w.failure));
  REQUIRE(w.steps.size() >= 2);
  const Model& m = find_model(spec.step.model);
  for (std::size_t k = 0; k + 1 < w.steps.size(); ++k) {
    const WalkStep& s = w.steps[k];
    const WalkStep& next = w.steps[k + 1];
    CHECK(s.run.plant_variants.back() == s.phase + "_locked_left_knee");
    CHECK(next.run.plant_variants.back() == next.phase + "_locked_left_knee");
    const Variant& a = find_variant(m, s.phase);
    const Variant& b = find_variant(m, next.phase);
    int ja = -1, jb = -1;
    for (int i = 0; i < a.num_q; ++i) {
      if (std::string(a.coordinate_names[i]) == "left_knee") ja = i;
      if (std::string(b.coordinate_names[i]) == "left_knee") jb = i;
    }
    // The knee lies between the feet: the relabelling flips its sign and it stays at rest.
    const VectorXd x_end = end_state(s), x_next = next.run.trajectory.state.row(0).transpose();
    CHECK(x_next[jb] == doctest::Approx(-x_end[ja]).epsilon(1e-14));
    CHECK(x_next[b.num_q + jb] == 0.0);
    CHECK(s.kinetic_energy_after <= s.kinetic_energy_before);
  }
}

TEST_CASE("a touchdown behind the stance foot ends the walk") {
  // From 5 % of the step on, the trailing swing foot touching the ground again counts: it lands
  // behind the stance foot, which is no step.
  WalkSpec spec = thesis_walk(3, DoubleSupportMode::impact);
  spec.min_step_fraction = 0.05;
  const WalkResult w = Walker(spec).walk();
  REQUIRE(w.steps.size() == 1);
  CHECK(w.failure_kind == WalkFailure::backward_step);
  CHECK(w.steps.front().step_length <= 0);
  CHECK(w.steps.front().duration < 0.5 * thesis::kSspDuration);
}

TEST_CASE("on a compliant ground the swing foot scuffs on it, and its force is not the stance foot's") {
  WalkSpec rigid = thesis_walk(2, DoubleSupportMode::impact), soft = rigid;
  soft.step.ground = CompliantGround{};
  const WalkResult r = Walker(rigid).walk(), c = Walker(soft).walk();
  REQUIRE(r.completed);
  INFO(c.failure);
  REQUIRE(c.completed);
  // The dragged foot: 12.8 mm below the permeable ground in step 1; the compliant one holds it to
  // less than the depth the whole weight would press a point, W / k = 7.5 mm.
  const Variant& v = find_variant(find_model("leines2010"), "right_ssp");
  const double weight = v.total_mass(nullptr) * 9.81;
  REQUIRE(r.steps[0].deepest_penetration.has_value());
  CHECK(r.steps[0].deepest_penetration->depth > 0.012);
  for (const WalkStep& st : c.steps)
    if (st.deepest_penetration) CHECK(st.deepest_penetration->depth < weight / soft.step.ground->stiffness);
  // The stance foot's normal force at every sample is the whole body's less the ground's force on
  // the other points (with q̈ from the plant's dynamics including the contact).
  const WalkStep& st = c.steps[0];
  const metrics::Trajectory& tr = st.run.trajectory;
  CompliantContact contact(v, *soft.step.ground);
  ContactDynamics dyn(contact, v);
  const double g = gravity_acceleration(v);
  double min_fn = HUGE_VAL, max_contact = 0, max_ratio = 0, max_ratio0 = 0;
  std::vector<double> u(5), qdd(5), ac(5);
  for (int k = 0; k < tr.num_samples(); ++k) {
    const VectorXd x = tr.state.row(k).transpose();
    for (int a = 0; a < 5; ++a) u[static_cast<std::size_t>(a)] = tr.torque(k, v.input_coordinates[a]);
    v.forward_dynamics(x.data(), x.data() + 5, u.data(), nullptr, qdd.data());
    const Eigen::Vector2d others = dyn.acceleration(x.data(), ac.data()).force;
    for (int i = 0; i < 5; ++i) qdd[static_cast<std::size_t>(i)] += ac[static_cast<std::size_t>(i)];
    const Eigen::Vector2d f0 = stance_reaction(v, x.data(), x.data() + 5, qdd.data(), nullptr, g).force;
    const Eigen::Vector2d f = f0 - others;
    min_fn = std::min(min_fn, f.y());
    max_ratio = std::max(max_ratio, std::abs(f.x()) / f.y());
    max_ratio0 = std::max(max_ratio0, std::abs(f0.x()) / f0.y());
    max_contact = std::max(max_contact, others.y());
  }
  CHECK(max_contact > 100);  // the swing foot carries a good part of the weight while it drags
  CHECK(st.min_normal_force == doctest::Approx(min_fn).epsilon(1e-12));
  CHECK(st.max_friction_ratio == doctest::Approx(max_ratio).epsilon(1e-12));
  // It matters: the dragging foot's friction is carried by the stance foot (a ratio of 1.2 against
  // 0.35 were the ground's force on it the stance foot's own).
  CHECK(std::abs(max_ratio - max_ratio0) > 0.5 * max_ratio0);
  const nlohmann::json j = walk_json(c);
  CHECK(j["ground"]["kind"] == "compliant");
  CHECK(j["ground"]["stiffness_n_m"].get<double>() == soft.step.ground->stiffness);
  CHECK(walk_json(r)["ground"]["kind"] == "rigid");
}

TEST_CASE("bad walk specs are refused") {
  auto refused = [](WalkSpec s) { CHECK_THROWS_AS(Walker{s}, InvalidArgument); };
  WalkSpec s = thesis_walk(2, DoubleSupportMode::impact);
  s.steps = 0, refused(s);
  s = thesis_walk(2, DoubleSupportMode::impact), s.fault_step = 2, refused(s);
  for (double f : {0.0, 1.0, -1.0, std::nan("")})
    s = thesis_walk(2, DoubleSupportMode::impact), s.min_step_fraction = f, refused(s);
  for (double mu : {0.0, -0.3, std::nan(""), HUGE_VAL})
    s = thesis_walk(2, DoubleSupportMode::impact), s.friction = mu, refused(s);
  s = thesis_walk(2, DoubleSupportMode::impact), s.max_overrun = -0.1, refused(s);
  s = thesis_walk(2, DoubleSupportMode::impact), s.max_overrun = kMaxTouchdownOverrun * 1.01, refused(s);
  s = thesis_walk(2, DoubleSupportMode::impact), s.step.ground = CompliantGround{0.0}, refused(s);
  s = thesis_walk(2, DoubleSupportMode::impact);
  s.step.faults.push_back({0.3, FaultKind::free, "no_such_joint", {}});
  refused(s);
  s = thesis_walk(2, DoubleSupportMode::impact);
  s.step.faults.push_back({0.3, FaultKind::free, "right_ankle", {}});  // a stance ankle: not a joint of left_ssp
  refused(s);
  s = thesis_walk(2, DoubleSupportMode::impact);
  s.step.phase = "right_ssp_free_left_knee";
  CHECK_THROWS(Walker{s});
}
