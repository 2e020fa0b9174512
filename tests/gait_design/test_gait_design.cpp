// A designed gait on the default model, checked independently of the optimizer's report: the
// periodicity through the impact by the walk's impact map on the gait itself, the clearance, the
// torques and the stance foot's reaction along an open-loop re-simulation with the feed-forward
// torques; its cost against the thesis' gait's; and infeasible requests reported as such.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "runtime/gait/gait.h"
#include "runtime/gait_design/gait_design.h"
#include "runtime/gait_design/gait_verification.h"
#include "runtime/preset/thesis.h"
#include "runtime/walk/impact.h"

using namespace bipedlqr;
using namespace bipedlqr::gait_design;

namespace {

GaitDesignOptions default_options() {
  GaitDesignOptions o;
  o.model = "leines2010";
  o.torque_limit = 60.0;  // the thesis' table gives none; a limit the design must respect
  o.starts = 2;
  return o;
}

const GaitDesignResult& default_design() {
  static const GaitDesignResult r = design_gait(default_options());
  return r;
}

}  // namespace

TEST_CASE("gait_design: the default design is feasible and periodic through the impact to 1e-8") {
  const GaitDesignResult& r = default_design();
  REQUIRE(r.feasible);
  const GaitDesignOptions& o = r.options;
  const Model& m = find_model(o.model);
  const Variant& v = find_variant(m, o.phase);
  const Variant& other = find_variant(m, v.touchdown_phase);
  // The gait's own end, through the walk's impact map, against the mirrored gait's start.
  const gait::Gait right(r.conditions, o.duration);
  const gait::Gait left(gait::mirror(r.conditions), o.duration);
  const ImpactResult impact = impact_map(v, right.position(o.duration), right.velocity(o.duration));
  double error = 0;
  for (int i = 0; i < other.num_q; ++i) {
    const int j = left.joint_index(other.coordinate_names[i]);
    error = std::max(
        {error, std::abs(left.position(0)[j] - impact.q_plus[i]), std::abs(left.velocity(0)[j] - impact.qd_plus[i])});
  }
  CHECK(error < 1e-8);
  // The swing foot lands where asked, coming down.
  CHECK(impact.touchdown_point.x() == doctest::Approx(o.step_length).epsilon(1e-8));
  CHECK(std::abs(impact.touchdown_point.y()) < 1e-9);
  CHECK(impact.impulse.y() > 0);
}

TEST_CASE("gait_design: an open-loop re-simulation follows the gait and keeps every margin") {
  const GaitDesignResult& r = default_design();
  REQUIRE(r.feasible);
  const GaitDesignOptions& o = r.options;
  const OpenLoopCheck c = replay_open_loop(o, r.conditions, 400);
  REQUIRE(c.completed);
  // An open-loop run of an unstable system: integration error grows along the step, but stays small.
  CHECK(c.max_deviation < 1e-3);
  MESSAGE("open-loop deviation " << c.max_deviation << ", clearance margin " << c.margins.min_clearance_m
                                 << " m, normal force " << c.margins.min_normal_force_n << " N, friction ratio "
                                 << c.margins.max_friction_ratio << ", torque ratio " << c.margins.max_torque_ratio);
  // On 10× the design's grid: the foot stays above the profile (the design holds it at its 41
  // instants; between them it may dip, by less than a millimetre), the stance foot holds.
  CHECK(c.margins.min_clearance_m > -1e-3);
  const double weight = 9.81 * find_variant(find_model(o.model), o.phase).total_mass(nullptr);
  CHECK(c.margins.min_normal_force_n > 0.1 * weight * (1 - 1e-3));
  CHECK(c.margins.max_friction_ratio < o.friction * (1 + 1e-3));
  CHECK(c.margins.max_torque_ratio < 1 + 1e-3);
  CHECK(c.margins.landing_velocity_m_s < -o.landing_speed * (1 - 1e-3));
  CHECK(c.margins.touchdown_error_m < 1e-4);
  // Clear of the walk's fall criterion: the body above the ground, the trunk within its tilt.
  CHECK(c.margins.min_body_height_m > 0);
  CHECK(c.margins.max_trunk_tilt_rad < o.max_trunk_tilt);
  CHECK(check_failures(o, GaitProblem(o), c).empty());
  CHECK(r.verification_failures.empty());
}

TEST_CASE("gait_design: a grid too coarse for the gait: the constraints hold at its instants, the check refuses it") {
  GaitDesignOptions o = default_options();
  o.samples = 4;
  o.torque_limit = 20.0;
  o.starts = 1;
  const GaitDesignResult r = design_gait(o);
  REQUIRE(r.constraints_hold);
  CHECK_FALSE(r.feasible);
  CHECK(r.verification_failures.find("torque") != std::string::npos);
}

TEST_CASE("gait_design: the designed gait costs less than the thesis' gait under the same objective") {
  const GaitDesignResult& r = default_design();
  REQUIRE(r.feasible);
  const GaitProblem problem(r.options);
  const Model& m = find_model(r.options.model);
  const double thesis_cost =
      problem.cost_of(gait::Gait(thesis::gait_conditions(m, r.options.phase), thesis::kSspDuration));
  const double designed_cost = problem.cost_of(gait::Gait(r.conditions, r.options.duration));
  MESSAGE("∫uᵀu dt: designed " << designed_cost << ", thesis " << thesis_cost);
  CHECK(designed_cost == doctest::Approx(r.margins.cost).epsilon(1e-12));
  CHECK(designed_cost < thesis_cost);
  // measure() on the gait agrees with the design's own evaluation on the same grid.
  const GaitMargins d = problem.measure(gait::Gait(r.conditions, r.options.duration));
  CHECK(d.min_clearance_m == doctest::Approx(r.margins.min_clearance_m).epsilon(1e-9));
  CHECK(d.min_normal_force_n == doctest::Approx(r.margins.min_normal_force_n).epsilon(1e-9));
  CHECK(d.max_friction_ratio == doctest::Approx(r.margins.max_friction_ratio).epsilon(1e-9));
  CHECK(d.peak_torque_nm == doctest::Approx(r.margins.peak_torque_nm).epsilon(1e-9));
  // The thesis' gait drags its swing foot below the ground.
  const GaitMargins t = problem.measure(gait::Gait(thesis::gait_conditions(m, r.options.phase), thesis::kSspDuration));
  CHECK(t.min_swing_height_m < 0);
  MESSAGE("the thesis' gait by inverse dynamics: swing foot down to " << t.min_swing_height_m << " m, friction ratio "
                                                                      << t.max_friction_ratio << ", peak torque "
                                                                      << t.peak_torque_nm << " N·m");
}

TEST_CASE("gait_design: a design is reproducible bit for bit from its seed") {
  GaitDesignOptions o = default_options();
  o.starts = 1;
  o.max_evaluations = 40;
  const GaitDesignResult a = design_gait(o), b = design_gait(o);
  CHECK(a.conditions.bezier == b.conditions.bezier);
  CHECK(a.evaluations == b.evaluations);
}

TEST_CASE("gait_design: infeasible requests end infeasible with their violation, not as a gait") {
  SUBCASE("a step the legs cannot reach") {
    GaitDesignOptions o = default_options();
    o.step_length = 3.0;
    o.starts = 1;
    o.max_evaluations = 60;
    const GaitDesignResult r = design_gait(o);
    CHECK_FALSE(r.feasible);
    CHECK(r.max_violation > 1);  // tens of centimetres short, in centimetres
  }
  SUBCASE("a torque limit of 1 N·m") {
    GaitDesignOptions o = default_options();
    o.torque_limit = 1.0;
    o.starts = 1;
    o.max_evaluations = 60;
    const GaitDesignResult r = design_gait(o);
    CHECK_FALSE(r.feasible);
    CHECK(r.max_violation > o.constraint_tolerance);
  }
}
