#include "runtime/walk/walk.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "runtime/common/enum_names.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/control/lqr_design.h"
#include "runtime/simulate/ground_model.h"
#include "runtime/walk/impact.h"

namespace bipedlqr {

namespace {
constexpr EnumName<TouchdownMode> kTouchdownNames[] = {{TouchdownMode::event, "event"}, {TouchdownMode::time, "time"}};
constexpr EnumName<DoubleSupportMode> kDspNames[] = {{DoubleSupportMode::impact, "impact"},
                                                     {DoubleSupportMode::reset, "reset"}};
constexpr EnumName<WalkFailure> kWalkFailureNames[] = {{WalkFailure::none, "none"},
                                                       {WalkFailure::fall, "fall"},
                                                       {WalkFailure::integrator, "integrator"},
                                                       {WalkFailure::no_touchdown, "no-touchdown"},
                                                       {WalkFailure::foot_lift, "foot-lift"},
                                                       {WalkFailure::foot_slip, "foot-slip"},
                                                       {WalkFailure::backward_step, "backward-step"}};
}  // namespace

const char* to_string(TouchdownMode mode) { return enum_to_string(kTouchdownNames, mode); }
TouchdownMode parse_touchdown_mode(std::string_view name, std::string_view what) {
  return parse_enum(kTouchdownNames, name, what);
}
const char* to_string(DoubleSupportMode mode) { return enum_to_string(kDspNames, mode); }
DoubleSupportMode parse_double_support_mode(std::string_view name, std::string_view what) {
  return parse_enum(kDspNames, name, what);
}
const char* to_string(WalkFailure failure) { return enum_to_string(kWalkFailureNames, failure); }

using Eigen::VectorXd;

namespace {

// The variant of `variant` (a phase, or <phase>_free_<joint>) in the phase `to`.
std::string variant_in_phase(const std::string& variant, const std::string& from, const std::string& to) {
  if (variant.rfind(from, 0) != 0) return variant;
  return to + variant.substr(from.size());
}

}  // namespace

Walker::Walker(WalkSpec spec) : spec_(std::move(spec)) {
  const ExperimentSpec& s = spec_.step;
  if (spec_.steps < 1)
    throw InvalidArgument("walk: the number of steps must be at least 1 (got " + std::to_string(spec_.steps) + ")");
  if (spec_.fault_step < 0 || spec_.fault_step >= spec_.steps)
    throw InvalidArgument("walk: the fault's step " + std::to_string(spec_.fault_step + 1) + " is not one of the " +
                          std::to_string(spec_.steps) + " steps");
  if (!(spec_.min_step_fraction > 0 && spec_.min_step_fraction < 1))
    throw InvalidArgument("walk: the minimum step fraction must lie in (0, 1) (got " +
                          format_number(spec_.min_step_fraction) + ")");
  if (!(spec_.max_overrun >= 0 && spec_.max_overrun <= kMaxTouchdownOverrun))
    throw InvalidArgument("walk: the step's overrun must lie in [0, " + format_number(kMaxTouchdownOverrun) +
                          "] (got " + format_number(spec_.max_overrun) + ")");
  if (spec_.friction && (!(*spec_.friction > 0) || !std::isfinite(*spec_.friction)))
    throw InvalidArgument("walk: the friction coefficient must be finite and > 0 (got " +
                          format_number(*spec_.friction) + ")");
  if (s.ground) check_compliant_ground(*s.ground, "walk");
  const Model& m = find_model(s.model);
  const Variant& first = find_variant(m, s.phase);
  if (first.kind != VariantKind::full) throw InvalidArgument("walk: '" + s.phase + "' is not a support phase");
  if (!first.touchdown_phase)
    throw InvalidArgument("walk: support phase " + s.phase + " of " + s.model + " has no touchdown phase");
  phases_ = {s.phase, first.touchdown_phase};
  const Variant& second = find_variant(m, phases_[1]);
  if (!second.touchdown_phase || phases_[0] != second.touchdown_phase)
    throw InvalidArgument("walk: the touchdown of " + phases_[1] + " does not lead back to " + phases_[0]);
  // A failed joint stays failed in every later step: it must be a joint of both phases (a point
  // foot's ankle is a coordinate only while that foot stands).
  for (const FaultEvent& f : s.faults)
    if (std::none_of(first.coordinate_names, first.coordinate_names + first.num_q,
                     [&](const char* c) { return f.joint == c; })) {
      std::string joints;
      for (int i = 0; i < first.num_q; ++i) joints += std::string(i ? ", " : "") + first.coordinate_names[i];
      throw InvalidArgument("walk: the fault's joint '" + f.joint + "' is not a joint of " + s.phase + " (" + joints +
                            ")");
    }
  for (const FaultEvent& f : s.faults)
    for (const std::string& ph : phases_) {
      const Variant& v = find_variant(m, ph);
      if (std::none_of(v.coordinate_names, v.coordinate_names + v.num_q, [&](const char* c) { return f.joint == c; }))
        throw InvalidArgument("walk: the failed joint " + f.joint + " is not a joint of " + ph +
                              " (a point foot's ankle is a coordinate only while that foot stands), so it cannot "
                              "stay failed through the walk");
    }
  gaits_.emplace_back(s.gait, s.ssp);
  gaits_.emplace_back(s.next_gait ? *s.next_gait : gait::mirror(s.gait), s.ssp);
  for (int p = 0; p < 2; ++p) {
    const Variant& v = find_variant(m, phases_[static_cast<std::size_t>(p)]);
    for (int i = 0; i < v.num_q; ++i)
      if (std::find(gaits_[static_cast<std::size_t>(p)].joint_names().begin(),
                    gaits_[static_cast<std::size_t>(p)].joint_names().end(),
                    v.coordinate_names[i]) == gaits_[static_cast<std::size_t>(p)].joint_names().end())
        throw InvalidArgument("walk: the " + std::string(p == 0 || s.next_gait ? "" : "mirrored ") + "gait of " +
                              v.name + " has no joint '" + v.coordinate_names[i] + "'");
    const std::string cv = s.controller_variant.empty() ? s.phase : s.controller_variant;
    controller_variant_.push_back(variant_in_phase(cv, phases_[0], phases_[static_cast<std::size_t>(p)]));
    find_variant(m, controller_variant_.back());  // throws naming the model's variants
  }
  controllers_.resize(2);
}

const tvlqr::TvlqrDesign& Walker::tvlqr_design(int k) {
  if (tvlqr_.empty()) {
    const ExperimentSpec& s = spec_.step;
    const Model& m = find_model(s.model);
    tvlqr::TvlqrOptions o;
    o.period = s.control_period;
    o.weights = design_options(s, 0);
    o.terminal = s.terminal;
    std::vector<tvlqr::TvlqrDesign> designs;
    for (int p = 0; p < 2; ++p) {
      const gait::Reference ref(gaits_[static_cast<std::size_t>(p)], s.step, s.reference);
      try {
        designs.push_back(tvlqr::design_tvlqr(m, controller_variant_[static_cast<std::size_t>(p)], ref, o));
      } catch (const NoSolution& e) {
        throw NoSolution("walk: designing the TV-LQR of " + controller_variant_[static_cast<std::size_t>(p)] + ": " +
                         e.what());
      }
      ++designs_;
    }
    // The transitions linearized about each reference's end, by central differences.
    std::vector<Eigen::MatrixXd> jumps;
    std::vector<VectorXd> offsets;
    for (int p = 0; p < 2; ++p) {
      const VectorXd& x_end = designs[static_cast<std::size_t>(p)].x_star.back();
      const VectorXd next0 = transition(p, x_end);
      Eigen::MatrixXd J(next0.size(), x_end.size());
      for (Eigen::Index i = 0; i < x_end.size(); ++i) {
        const double h = 1e-6 * std::max(1.0, std::abs(x_end(i)));
        VectorXd a = x_end, b = x_end;
        a(i) += h;
        b(i) -= h;
        J.col(i) = (transition(p, a) - transition(p, b)) / (2 * h);
      }
      jumps.push_back(J);
      offsets.push_back(next0 - designs[static_cast<std::size_t>((p + 1) % 2)].x_star.front());
    }
    std::vector<tvlqr::TvlqrDesign*> cycle{&designs[0], &designs[1]};
    cycle_sweeps_ = tvlqr::close_cycle(cycle, controller_variant_, jumps, offsets);
    tvlqr_ = std::move(designs);
  }
  return tvlqr_[static_cast<std::size_t>(k % 2)];
}

const std::vector<ScheduledController>& Walker::controllers(int k) {
  if (spec_.step.controller_kind != ControllerKind::lqr) return tvlqr_design(k).schedule;
  auto& cached = controllers_[static_cast<std::size_t>(k % 2)];
  if (!cached.empty()) return cached;
  const ExperimentSpec& s = spec_.step;
  const Model& m = find_model(s.model);
  const std::string& cv = controller_variant_[static_cast<std::size_t>(k % 2)];
  for (double t : s.schedule) {
    const LqrDesignOptions o = design_options(s, t);
    try {
      cached.push_back({t, design_lqr(m, cv, gaits_[static_cast<std::size_t>(k % 2)], o).controller});
    } catch (const NoSolution& e) {
      throw NoSolution("walk: designing the controller for " + cv + (s.reduced ? " (reduced)" : "") +
                       " at t = " + format_number(t) + " s, gamma = " + format_number(s.gamma) + ": " + e.what());
    }
    ++designs_;
  }
  return cached;
}

VectorXd Walker::reference_start(int k) const {
  const Variant& v = find_variant(find_model(spec_.step.model), phase(k));
  const gait::Gait& g = gaits_[static_cast<std::size_t>(k % 2)];
  const VectorXd q0 = g.position(0.0), qd0 = g.velocity(0.0);
  const bool moving = spec_.step.reference == gait::ReferenceMode::polynomial;
  VectorXd x = VectorXd::Zero(2 * v.num_q);
  for (int i = 0; i < v.num_q; ++i) {
    const int j = g.joint_index(v.coordinate_names[i]);
    x[i] = q0[j];
    if (moving) x[v.num_q + i] = qd0[j];
  }
  return x;
}

WalkStep Walker::run_step(int k, const std::optional<VectorXd>& x0, double start_time) {
  const ExperimentSpec& s = spec_.step;
  const Variant& full = find_variant(find_model(s.model), phase(k));
  std::vector<FaultEvent> faults;
  if (k >= spec_.fault_step)
    for (FaultEvent f : s.faults) {
      if (k > spec_.fault_step) {
        // The joint failed in an earlier step: failed from the start, a locked one at the angle the
        // transition left it at.
        f.time = 0;
        if (f.kind == FaultKind::locked && x0)
          for (int i = 0; i < full.num_q; ++i)
            if (f.joint == full.coordinate_names[i]) f.lock_angle = (*x0)[i];
      }
      faults.push_back(f);
    }
  if (s.controller_kind == ControllerKind::mpc) {
    tvlqr::MpcController mpc(tvlqr_design(k), mpc_options(s));
    const std::vector<ScheduledController> first = mpc.initial_schedule(x0 ? *x0 : reference_start(k));
    WalkStep st = run_step(k, x0, start_time, faults, &first, &mpc);
    (mpc_stats_ ? *mpc_stats_ : mpc_stats_.emplace()) += mpc.stats();
    return st;
  }
  return run_step(k, x0, start_time, faults, nullptr, nullptr);
}

WalkStep Walker::run_step(int k, const std::optional<VectorXd>& x0, double start_time,
                          const std::vector<FaultEvent>& faults, const std::vector<ScheduledController>* schedule,
                          Supervisor* supervisor) {
  const ExperimentSpec& s = spec_.step;
  const Model& m = find_model(s.model);
  const std::string& ph = phase(k);
  const Variant& full = find_variant(m, ph);
  const int n = full.num_q;
  const gait::Gait& g = gaits_[static_cast<std::size_t>(k % 2)];

  SimulationOptions so = simulation_options(s);
  so.on_failure = OnFailure::stop;  // a step that fails ends the walk
  so.x0 = x0;
  so.supervisor = supervisor;
  if (spec_.touchdown == TouchdownMode::event)
    so.touchdown = TouchdownEvent{spec_.min_step_fraction, spec_.max_overrun};

  WalkStep st;
  st.phase = ph;
  st.start_time = start_time;
  st.run = simulate(m, ph, g, schedule ? *schedule : controllers(k), faults, so);
  // The ground reaction and the swing side's depth at every sample; q̈ from the full model with
  // the torques the plant received (zero on a failed joint: a free variant's dynamics), or once a
  // joint is locked from the locked variant's (that joint's q̈ = 0: the lock's torque is internal).
  std::vector<double> u(static_cast<std::size_t>(full.num_u)), qdd(static_cast<std::size_t>(n));
  const double gravity = gravity_acceleration(full);
  // Each sample's plant (SimulationResult::plant_of_sample): a locked variant, its joint, and its
  // coordinates in the phase's.
  struct LockedPlant {
    const Variant* v = nullptr;
    int joint = -1;
    std::vector<int> coord;
  };
  std::vector<LockedPlant> plants;
  for (const std::string& name : st.run.plant_variants) {
    LockedPlant lp;
    const Variant& v = find_variant(m, name);
    if (v.kind == VariantKind::locked) {
      lp.v = &v;
      for (int i = 0; i < n; ++i)
        if (std::string(v.passive_names[0]) == full.coordinate_names[i]) lp.joint = i;
      for (int c = 0; c < v.num_q; ++c)
        for (int i = 0; i < n; ++i)
          if (std::string(v.coordinate_names[c]) == full.coordinate_names[i]) lp.coord.push_back(i);
    }
    plants.push_back(std::move(lp));
  }
  std::vector<double> ql, qdl, ul, qddl, xl, ac(static_cast<std::size_t>(n));
  // On a compliant ground q̈ includes its contact's accelerations, and the force it puts on the
  // other points is the stance foot's less: F = m (J_c q̈ + J̇_c q̇) + m g ŷ − Σ F_p.
  std::optional<CompliantContact> contact;
  std::optional<ContactDynamics> contact_full;
  if (s.ground) contact.emplace(full, *s.ground), contact_full.emplace(*contact, full);
  st.min_normal_force = std::numeric_limits<double>::infinity();
  st.max_friction_ratio = 0;
  metrics::Trajectory& trj = st.run.trajectory;
  int cut = -1;  // the sample where the stance foot lets go: the step ends there
  for (int r = 0; r < trj.num_samples() && cut < 0; ++r) {
    const metrics::Trajectory& tr = trj;
    const VectorXd x = tr.state.row(r).transpose();
    if (!x.allFinite()) break;
    Eigen::Vector2d others = Eigen::Vector2d::Zero();  // the ground's force on the other points
    const LockedPlant& lp = plants[static_cast<std::size_t>(st.run.plant_of_sample[static_cast<std::size_t>(r)])];
    if (lp.v) {
      const Variant* locked = lp.v;
      const std::vector<int>& locked_coord = lp.coord;
      const int locked_joint = lp.joint;
      ql.clear(), qdl.clear(), ul.clear();
      for (int i : locked_coord) ql.push_back(x[i]), qdl.push_back(x[n + i]);
      for (int a = 0; a < locked->num_u; ++a)
        ul.push_back(tr.torque(r, locked_coord[static_cast<std::size_t>(locked->input_coordinates[a])]));
      qddl.assign(static_cast<std::size_t>(locked->num_q), 0.0);
      const double lock = x[locked_joint];
      locked->forward_dynamics(ql.data(), qdl.data(), ul.data(), &lock, qddl.data());
      if (contact) {
        ContactDynamics locked_contact(*contact, *locked, lock);
        xl = ql, xl.insert(xl.end(), qdl.begin(), qdl.end());
        std::vector<double> acl(qddl.size());
        others = locked_contact.acceleration(xl.data(), acl.data()).force;
        for (std::size_t c = 0; c < qddl.size(); ++c) qddl[c] += acl[c];
      }
      std::fill(qdd.begin(), qdd.end(), 0.0);
      for (std::size_t c = 0; c < locked_coord.size(); ++c) qdd[static_cast<std::size_t>(locked_coord[c])] = qddl[c];
    } else {
      for (int a = 0; a < full.num_u; ++a) u[static_cast<std::size_t>(a)] = tr.torque(r, full.input_coordinates[a]);
      full.forward_dynamics(x.data(), x.data() + n, u.data(), nullptr, qdd.data());
      if (contact_full) {
        others = contact_full->acceleration(x.data(), ac.data()).force;
        for (int i = 0; i < n; ++i) qdd[static_cast<std::size_t>(i)] += ac[static_cast<std::size_t>(i)];
      }
    }
    StanceReaction f = stance_reaction(full, x.data(), x.data() + n, qdd.data(), nullptr, gravity);
    if (contact) {
      f.force -= others;
      f.lifts = !(f.force.y() > 0);
      f.friction_ratio = f.lifts ? std::numeric_limits<double>::infinity() : std::abs(f.force.x()) / f.force.y();
    }
    st.min_normal_force = std::min(st.min_normal_force, f.force.y());
    st.max_friction_ratio = std::max(st.max_friction_ratio, f.friction_ratio);
    if (f.force.y() < 0) st.foot_lift_time = tr.time[r], cut = r;
    if (spec_.friction && f.friction_ratio > *spec_.friction) st.foot_slip_time = tr.time[r], cut = r;
    const GroundPenetration pen = ground_penetration(full, x.data(), nullptr);
    if (pen.depth > 0 && (!st.deepest_penetration || pen.depth > st.deepest_penetration->depth))
      st.deepest_penetration = pen, st.deepest_penetration_time = tr.time[r];
  }

  // A foot that lifts or slips ends the step there, before whatever the pinned model did next.
  if (cut >= 0 && cut < trj.num_samples() - 1) {
    trj.time.conservativeResize(cut + 1);
    trj.state.conservativeResize(cut + 1, Eigen::NoChange);
    trj.reference.conservativeResize(cut + 1, Eigen::NoChange);
    trj.torque.conservativeResize(cut + 1, Eigen::NoChange);
    // The plant's history ends there too: what the pinned model went through later did not happen.
    {
      const double end = trj.time[cut];
      std::vector<int>& of = st.run.plant_of_sample;
      of.resize(static_cast<std::size_t>(cut) + 1);
      st.run.plant_variants.resize(static_cast<std::size_t>(of.back()) + 1);
      std::vector<PlantEvent>& ev = st.run.plant_events;
      ev.erase(std::remove_if(ev.begin(), ev.end(), [&](const PlantEvent& e) { return e.time > end + 1e-12; }),
               ev.end());
    }
  }
  if (cut >= 0) {
    const double t = trj.time[cut];
    st.run.completed = false, st.run.touchdown.reset();
    st.run.failed_at = t;
    if (st.foot_lift_time) {
      st.failure_kind = WalkFailure::foot_lift;
      st.failure = "the stance foot's normal force is " + format_number(st.min_normal_force, 4) + " N at " +
                   format_number(t, 6) + " s: the foot would lift";
    } else {
      st.failure_kind = WalkFailure::foot_slip;
      st.failure = "the stance foot's friction ratio is " + format_number(st.max_friction_ratio, 4) + " at " +
                   format_number(t, 6) + " s, above the friction coefficient " + format_number(*spec_.friction) +
                   ": the foot would slip";
    }
    st.run.failure = st.failure;
  }

  const metrics::Trajectory& tr = st.run.trajectory;
  const int last = tr.num_samples() - 1;
  st.duration = tr.time[last];
  st.touched_down = st.run.completed;
  if (!st.run.completed && st.failure_kind == WalkFailure::none) {
    const FailureKind fk = st.run.failure_kind;
    st.failure_kind = fk == FailureKind::fall           ? WalkFailure::fall
                      : fk == FailureKind::no_touchdown ? WalkFailure::no_touchdown
                                                        : WalkFailure::integrator;
    st.failure = st.run.failure + " at " + format_number(st.run.failed_at, 6) + " s";
  }

  // The swing foot at the end against the gait's landing point.
  std::vector<double> P(2 * static_cast<std::size_t>(full.num_points)), P_ideal(P.size());
  const VectorXd q_end = tr.state.row(last).head(n).transpose();
  VectorXd q_land(n);
  const VectorXd qf = g.position(s.ssp);
  for (int i = 0; i < n; ++i) q_land[i] = qf[g.joint_index(full.coordinate_names[i])];
  full.joint_positions(q_end.data(), nullptr, P.data());
  full.joint_positions(q_land.data(), nullptr, P_ideal.data());
  const std::size_t foot = 2 * static_cast<std::size_t>(full.num_points - 1);
  st.touchdown_point = {P[foot], P[foot + 1]};
  st.step_length = P[foot];
  st.touchdown_error = std::hypot(P[foot] - P_ideal[foot], P[foot + 1] - P_ideal[foot + 1]);
  if (st.touched_down && !(st.step_length > 0)) {
    st.failure_kind = WalkFailure::backward_step;
    st.failure = "the swing foot touched down " + format_number(-st.step_length, 4) + " m behind the stance foot at " +
                 format_number(st.duration, 6) + " s";
  }

  // Eq. (35) over the step instants the step reached, up to t_f.
  const int K = std::min(static_cast<int>(std::floor(std::min(st.duration, s.ssp) / s.step + 1e-9)),
                         static_cast<int>(std::lround(s.ssp / s.step)));
  if (K >= 1) {
    metrics::MetricsOptions mo;
    mo.duration = K * s.step;
    mo.step = s.step;
    st.pi = metrics::compute_metrics(tr, mo).all;
  }
  st.joint_names.assign(full.coordinate_names, full.coordinate_names + n);
  st.peak_torque = tr.torque.cwiseAbs().colwise().maxCoeff().transpose();

  // The hip's (or the centre of mass's) forward travel.
  const std::string trunk = m.trunk_link ? m.trunk_link : "";
  int trunk_index = -1;
  for (int l = 0; l < full.num_links; ++l)
    if (trunk == full.link_names[l]) trunk_index = l;
  auto hip_x = [&](int r) {
    const VectorXd x = tr.state.row(r).transpose();
    if (trunk_index < 0) {
      double c[2];
      full.center_of_mass(x.data(), nullptr, c);
      return c[0];
    }
    std::vector<double> E(4 * static_cast<std::size_t>(full.num_links));
    full.link_endpoints(x.data(), nullptr, E.data());
    return E[4 * static_cast<std::size_t>(trunk_index) + 2];
  };
  st.hip_progress = hip_x(last) - hip_x(0);
  return st;
}

VectorXd Walker::transition(int k, const VectorXd& x, WalkStep* figures) const {
  const Model& m = find_model(spec_.step.model);
  const Variant& full = find_variant(m, phase(k));
  const int n = full.num_q;
  if (x.size() != 2 * n || !x.allFinite())
    throw InvalidArgument("walk: the end state of step " + std::to_string(k + 1) + " needs " + std::to_string(2 * n) +
                          " finite values");
  WalkStep unused;
  WalkStep& st = figures ? *figures : unused;
  if (spec_.dsp == DoubleSupportMode::reset) {
    const VectorXd next = reference_start(k + 1);
    const Variant& nv = find_variant(m, phase(k + 1));
    st.kinetic_energy_before = full.kinetic_energy(x.data(), x.data() + n, nullptr);
    st.kinetic_energy_after = nv.kinetic_energy(next.data(), next.data() + nv.num_q, nullptr);
    st.impulse.setZero();
    return next;
  }
  // The plant at the step's end: a free joint takes part in the impact as in the full model (the
  // free variant has the full model's coordinates and mass matrix); a locked one stays locked.
  std::string plant = phase(k);
  if (figures && !figures->run.plant_variants.empty())
    plant = figures->run.plant_variants.back();
  else if (!spec_.step.faults.empty() && k > spec_.fault_step)
    plant = phase(k) + (spec_.step.faults[0].kind == FaultKind::locked ? "_locked_" : "_free_") +
            spec_.step.faults[0].joint;
  const Variant& pv = find_variant(m, plant);
  if (pv.kind != VariantKind::locked) {
    const ImpactResult ir = impact_map(full, x.head(n), x.tail(n));
    st.kinetic_energy_before = ir.kinetic_energy_before;
    st.kinetic_energy_after = ir.kinetic_energy_after;
    st.impulse = ir.impulse;
    VectorXd next(2 * n);
    next << ir.q_plus, ir.qd_plus;
    return next;
  }
  // Locked: the locked model's impact, in its coordinates (the phase's without the joint).
  const std::string joint = pv.passive_names[0];
  VectorXd ql(pv.num_q), qdl(pv.num_q);
  double lock = 0;
  for (int i = 0, c = 0; i < n; ++i) {
    if (joint == full.coordinate_names[i]) {
      lock = x[i];
      continue;
    }
    ql[c] = x[i], qdl[c] = x[n + i], ++c;
  }
  const ImpactResult ir = impact_map(m, pv, ql, qdl, &lock);
  st.kinetic_energy_before = ir.kinetic_energy_before;
  st.kinetic_energy_after = ir.kinetic_energy_after;
  st.impulse = ir.impulse;
  const Variant& nf = find_variant(m, ir.phase);
  const Variant& nl = find_variant(m, ir.variant);
  VectorXd next = VectorXd::Zero(2 * nf.num_q);
  for (int i = 0; i < nf.num_q; ++i) {
    if (joint == nf.coordinate_names[i]) {
      next[i] = *ir.lock_angle;
      continue;
    }
    for (int c = 0; c < nl.num_q; ++c)
      if (std::string(nl.coordinate_names[c]) == nf.coordinate_names[i])
        next[i] = ir.q_plus[c], next[nf.num_q + i] = ir.qd_plus[c];
  }
  return next;
}

WalkResult Walker::walk() {
  const auto wall0 = std::chrono::steady_clock::now();
  WalkResult res;
  res.spec = spec_;
  std::optional<VectorXd> x0;
  double t = 0;
  Eigen::Vector2d foot = Eigen::Vector2d::Zero();
  for (int k = 0; k < spec_.steps; ++k) {
    WalkStep st = run_step(k, x0, t);
    st.stance_foot = foot;
    if (st.failure_kind != WalkFailure::none) {
      res.failure_kind = st.failure_kind;
      res.failure = "step " + std::to_string(k + 1) + " (" + st.phase + "): " + st.failure;
      res.failed_step = k;
    }
    if (res.failure_kind != WalkFailure::none) {
      res.steps.push_back(std::move(st));
      break;
    }
    // The next step starts from the transition; its stance foot is this step's landing point.
    x0 = transition(k, st.run.trajectory.state.row(st.run.trajectory.num_samples() - 1).transpose(), &st);
    t += st.duration;
    foot += st.touchdown_point;
    foot.y() = 0;  // the ground stays flat: a foot landing off it (touchdown by time) is put on it
    res.steps.push_back(std::move(st));
    ++res.steps_completed;
  }
  res.completed = res.failure_kind == WalkFailure::none;
  res.designs = designs_;
  res.cycle_sweeps = cycle_sweeps_;
  res.mpc = mpc_stats_;
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace bipedlqr
