#include "runtime/simulate/simulate.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/Dense>

#include "runtime/common/enum_names.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/gait/gait_samples.h"

namespace bipedlqr {

namespace {
constexpr EnumName<FaultKind> kFaultKindNames[] = {
    {FaultKind::free, "free"}, {FaultKind::locked, "locked"}, {FaultKind::repair, "repair"}};

constexpr EnumName<OnFailure> kOnFailureNames[] = {{OnFailure::stop, "stop"}, {OnFailure::continue_to_end, "continue"}};
constexpr EnumName<FailureKind> kFailureKindNames[] = {{FailureKind::none, "none"},
                                                       {FailureKind::fall, "fall"},
                                                       {FailureKind::integrator, "integrator"},
                                                       {FailureKind::no_touchdown, "no-touchdown"}};
}  // namespace

const char* to_string(FaultKind kind) { return enum_to_string(kFaultKindNames, kind); }
FaultKind parse_fault_kind(std::string_view name, std::string_view what) {
  return parse_enum(kFaultKindNames, name, what);
}
const char* to_string(OnFailure action) { return enum_to_string(kOnFailureNames, action); }
OnFailure parse_on_failure(std::string_view name, std::string_view what) {
  return parse_enum(kOnFailureNames, name, what);
}
const char* to_string(FailureKind kind) { return enum_to_string(kFailureKindNames, kind); }

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

// The plant of one stretch: a generated variant and how its coordinates sit in the phase's.
struct Plant {
  const Variant* v = nullptr;
  std::vector<int> coord;  // plant coordinate → phase coordinate
  std::vector<int> input;  // plant input → phase coordinate
  int locked = -1;         // phase coordinate held, or −1
  double lock_angle = 0;
};

Plant make_plant(const Model& model, const Variant& full, const std::string& name, int locked, double angle) {
  Plant p;
  p.v = &find_variant(model, name);
  auto index = [&](const char* joint) {
    for (int i = 0; i < full.num_q; ++i)
      if (std::string(joint) == full.coordinate_names[i]) return i;
    throw InvalidArgument("simulate: variant " + name + " has a coordinate '" + joint + "' unknown to " + full.name);
  };
  for (int k = 0; k < p.v->num_q; ++k) p.coord.push_back(index(p.v->coordinate_names[k]));
  for (int k = 0; k < p.v->num_u; ++k) p.input.push_back(index(p.v->input_names[k]));
  p.locked = locked;
  p.lock_angle = angle;
  return p;
}

struct Gain {
  const ControllerDesign* d = nullptr;
  int rows = 0, cols = 0;
  std::vector<double> K;   // d->K, row-major
  std::vector<int> state;  // K column → index into the phase state [q; q̇]
  std::vector<int> input;  // K row → phase coordinate
};

}  // namespace

gait::StepGrid run_step_grid(const SimulationResult& r, std::string_view caller) {
  const std::string who(caller);
  if (!(std::isfinite(r.duration) && r.duration > 0) || !(std::isfinite(r.step) && r.step > 0))
    throw InvalidArgument(who + ": the run's duration t_f = " + format_number(r.duration) + " s and step Δ = " +
                          format_number(r.step) + " s must be finite and > 0 (simulate() sets them)");
  return gait::make_step_grid(r.duration, r.step, who + ": the run's timing");
}

SimulationResult simulate(const Model& model, const std::string& phase, const gait::Gait& gait,
                          const std::vector<ScheduledController>& schedule, const std::vector<FaultEvent>& faults,
                          const SimulationOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  const Variant& full = find_variant(model, phase);
  if (full.kind != VariantKind::full) throw InvalidArgument("simulate: '" + phase + "' is not a support phase");
  const int n = full.num_q, nx = 2 * n;
  const gait::StepGrid grid = gait::make_step_grid(o.duration, o.step, "simulate");
  if (o.max_run_steps < 1)
    throw InvalidArgument("simulate: max_run_steps must be at least 1 (got " + std::to_string(o.max_run_steps) + ")");
  if (std::abs(gait.duration() - o.duration) > 1e-12 * o.duration)
    throw InvalidArgument("simulate: the gait lasts " + format_number(gait.duration()) + " s but the run " +
                          format_number(o.duration) + " s");
  std::vector<int> gait_of(n);
  for (int i = 0; i < n; ++i) gait_of[i] = gait.joint_index(full.coordinate_names[i]);
  const gait::Reference ref(gait, o.step, o.reference);

  auto coord_index = [&](const std::string& joint) {
    for (int i = 0; i < n; ++i)
      if (joint == full.coordinate_names[i]) return i;
    return -1;
  };

  // Controllers: the schedule's, and those a supervisor switches to (built on first use).
  if (schedule.empty()) throw InvalidArgument("simulate: the controller schedule is empty");
  if (schedule.front().start != 0.0) throw InvalidArgument("simulate: the first controller must start at t = 0");
  auto build_gains = [&](const std::vector<ScheduledController>& sch, const std::string& whose) {
    std::vector<Gain> out;
    if (sch.size() != schedule.size())
      throw InvalidArgument("simulate: " + whose + " has " + std::to_string(sch.size()) +
                            " entries, the run's schedule " + std::to_string(schedule.size()));
    for (size_t s = 0; s < sch.size(); ++s) {
      const ControllerDesign& d = sch[s].design;
      const std::string where = "simulate: " + whose + " entry " + std::to_string(s) + " (" + d.label + ")";
      if (s > 0 && !(sch[s].start > sch[s - 1].start))
        throw InvalidArgument("simulate: the schedule's start times must increase (entry " + std::to_string(s) + ")");
      if (sch[s].start < 0 || sch[s].start > o.duration)
        throw InvalidArgument(where + ": start " + std::to_string(sch[s].start) + " s outside the SSP");
      if (&sch != &schedule && sch[s].start != schedule[s].start)
        throw InvalidArgument(where + ": starts at " + format_number(sch[s].start) + " s, the run's entry at " +
                              format_number(schedule[s].start) + " s");
      if (d.K.rows() != static_cast<long>(d.input_names.size()) ||
          d.K.cols() != static_cast<long>(d.state_names.size()))
        throw InvalidArgument(where + ": K is " + std::to_string(d.K.rows()) + "×" + std::to_string(d.K.cols()) +
                              " but it names " + std::to_string(d.input_names.size()) + " inputs and " +
                              std::to_string(d.state_names.size()) + " states");
      if (d.u_star.size() != 0 && d.u_star.size() != d.K.rows())
        throw InvalidArgument(where + ": u_star has the wrong size");
      if (!d.K.allFinite()) throw InvalidArgument(where + ": K is not finite");
      Gain g;
      g.d = &d;
      g.rows = static_cast<int>(d.K.rows()), g.cols = static_cast<int>(d.K.cols());
      for (int i = 0; i < g.rows; ++i)
        for (int c = 0; c < g.cols; ++c) g.K.push_back(d.K(i, c));
      for (const std::string& sname : d.state_names) {
        bool vel = sname.rfind("qd:", 0) == 0;
        int c = coord_index(sname.substr(vel ? 3 : 2));
        if (c < 0 || !(vel || sname.rfind("q:", 0) == 0))
          throw InvalidArgument(where + ": unknown state '" + sname + "'");
        g.state.push_back(vel ? n + c : c);
      }
      for (const std::string& j : d.input_names) {
        int c = coord_index(j);
        if (c < 0) throw InvalidArgument(where + ": unknown input joint '" + j + "'");
        g.input.push_back(c);
      }
      out.push_back(g);
    }
    return out;
  };
  std::vector<std::pair<const std::vector<ScheduledController>*, std::vector<Gain>>> gain_sets;
  gain_sets.emplace_back(&schedule, build_gains(schedule, "the schedule"));
  std::size_t active_set = 0;

  // Faults: in time order, one failed joint at a time, a repair only of the failed joint.
  {
    int failed = -1;
    double last = 0;
    for (const FaultEvent& f : faults) {
      if (coord_index(f.joint) < 0)
        throw InvalidArgument("simulate: fault joint '" + f.joint + "' is not a joint of " + phase);
      // A run that ends at touchdown may outlast t_f: up to t_f · (1 + max_overrun).
      const double last_time = o.duration * (1 + (o.touchdown ? o.touchdown->max_overrun : 0.0));
      if (!(f.time >= 0 && f.time <= last_time))
        throw InvalidArgument("simulate: the fault time " + format_number(f.time) + " s lies outside the run (0 … " +
                              format_number(last_time) + " s)");
      if (f.time < last) throw InvalidArgument("simulate: the faults must be in time order");
      last = f.time;
      const int j = coord_index(f.joint);
      if (f.kind == FaultKind::repair) {
        if (failed != j)
          throw InvalidArgument("simulate: the repair of " + f.joint + " at " + format_number(f.time) +
                                " s finds no failed " + f.joint);
        failed = -1;
      } else {
        if (failed >= 0)
          throw InvalidArgument("simulate: " + f.joint + " fails at " + format_number(f.time) + " s while " +
                                std::string(full.coordinate_names[failed]) +
                                " has failed: the model's variants have one passive joint");
        failed = j;
      }
    }
  }
  if (o.supervisor && !(o.supervisor->period() > 0 && std::isfinite(o.supervisor->period())))
    throw InvalidArgument("simulate: the supervisor's period must be finite and > 0 (got " +
                          format_number(o.supervisor->period()) + ")");

  // A run that ends at touchdown watches the swing foot from t_min on, and may go on past t_f.
  const bool watch_touchdown = o.touchdown.has_value();
  double t_min = 0, t_end = o.duration;
  if (watch_touchdown) {
    const TouchdownEvent& ev = *o.touchdown;
    if (!(ev.min_fraction > 0 && ev.min_fraction < 1))
      throw InvalidArgument("simulate: the touchdown's minimum step fraction must lie in (0, 1) (got " +
                            format_number(ev.min_fraction) + ")");
    if (!(ev.max_overrun >= 0 && ev.max_overrun <= kMaxTouchdownOverrun))
      throw InvalidArgument("simulate: the touchdown's max_overrun must lie in [0, " +
                            format_number(kMaxTouchdownOverrun) + "] (got " + format_number(ev.max_overrun) + ")");
    t_min = ev.min_fraction * o.duration;
    t_end = o.duration * (1 + ev.max_overrun);
  }
  // The compliant ground's contact, on the phase's points; each plant adds its accelerations.
  if (o.ground) check_compliant_ground(*o.ground, "simulate");
  std::optional<CompliantContact> contact;
  if (o.ground) contact.emplace(full, *o.ground);

  // Stretch boundaries: every step instant, every switch, the fault, and for a touchdown run the
  // start of its watch and the instants on past t_f.
  std::vector<double> cuts;
  for (int k = 0; k <= grid.count; ++k) cuts.push_back(grid.time(k));
  if (watch_touchdown) {
    cuts.push_back(t_min);
    for (int k = grid.count + 1; k * o.step < t_end; ++k) cuts.push_back(k * o.step);
    cuts.push_back(t_end);
  }
  for (const auto& s : schedule) cuts.push_back(s.start);
  for (const auto& f : faults) cuts.push_back(f.time);
  // The supervisor's samples. They do not cut the run: a sample inside an accepted step sees the
  // step's cubic Hermite interpolant, and only a sample that acts (a switch, a brake) ends the
  // stretch there — the step is integrated afresh up to it — so that the integrator keeps its steps.
  std::vector<double> ticks;
  if (o.supervisor) {
    const double period = o.supervisor->period();
    if (t_end / period > 1e7)
      throw InvalidArgument("simulate: the supervisor's period " + format_number(period) +
                            " s gives more than 10⁷ samples over the run");
    for (long k = 0; static_cast<double>(k) * period < t_end - 1e-12; ++k)
      ticks.push_back(static_cast<double>(k) * period);
  }
  std::sort(cuts.begin(), cuts.end());
  std::vector<double> b;
  for (double c : cuts)
    if (b.empty() || c - b.back() > 1e-12)
      b.push_back(c);
    else
      b.back() = std::max(b.back(), c);

  // Initial state.
  VectorXd xf(nx);
  if (o.x0) {
    if (o.x0->size() != nx || !o.x0->allFinite())
      throw InvalidArgument("simulate: x0 needs " + std::to_string(nx) + " finite values");
    xf = *o.x0;
  } else {
    VectorXd r0 = ref.evaluate(0.0);
    for (int i = 0; i < n; ++i) xf[i] = r0[gait_of[i]], xf[n + i] = r0[n + gait_of[i]];
  }

  // Fall detection watches the model's trunk: its tilt from vertical and the height of its lower
  // end, the hip of a walker whose legs meet there.
  int trunk = -1;
  std::vector<double> E(4 * full.num_links);
  double min_hip_height = 0;
  if (o.detect_falls) {
    const std::string trunk_link = model.trunk_link ? model.trunk_link : "";
    for (int l = 0; l < full.num_links; ++l)
      if (trunk_link == full.link_names[l]) trunk = l;
    if (trunk < 0)
      throw InvalidArgument("simulate: model '" + std::string(model.name) + "' has no trunk for fall detection: " +
                            (trunk_link.empty() ? std::string("its link table's root link is not where the legs meet")
                                                : "its trunk '" + trunk_link + "' is not a link of " + full.name) +
                            "; name the trunk with trunk = \"<link>\" in the table's [model], or turn fall detection "
                            "off (SimulationOptions::detect_falls; on the command line --fall-detection off, in a "
                            "tune scenario fall-detection=off)");
    if (!(o.max_trunk_tilt > 0) || !std::isfinite(o.max_trunk_tilt))
      throw InvalidArgument("simulate: max_trunk_tilt must be a finite positive angle (got " +
                            format_number(o.max_trunk_tilt) + ")");
    if (o.min_hip_height) {
      if (!std::isfinite(*o.min_hip_height))
        throw InvalidArgument("simulate: min_hip_height must be finite (got " + format_number(*o.min_hip_height) + ")");
      min_hip_height = *o.min_hip_height;
    } else {
      const std::vector<double> home(static_cast<std::size_t>(nx), 0.0);
      full.link_endpoints(home.data(), nullptr, E.data());
      min_hip_height = 0.5 * E[4 * trunk + 3];
    }
  }

  SimulationResult res;
  res.duration = o.duration, res.step = o.step;
  // The samples' rows — time, x (2n), r (2n), τ (n) — in a buffer each thread keeps from one run to
  // the next: a fresh one per run, grown sample by sample, spent a fifth of a 10⁴-step run on page
  // faults and copies. A nested run (none today) gets its own; a buffer above 64 MB is let go.
  thread_local std::vector<double> kept_rows;
  thread_local bool kept_rows_in_use = false;
  std::vector<double> own_rows;
  struct RowsLease {
    std::vector<double>& rows;
    bool kept;
    ~RowsLease() {
      if (!kept) return;
      rows.clear();
      if (rows.capacity() > (std::size_t{64} << 20) / sizeof(double)) std::vector<double>().swap(rows);
      kept_rows_in_use = false;
    }
  };
  const RowsLease lease{kept_rows_in_use ? own_rows : kept_rows, !kept_rows_in_use};
  kept_rows_in_use = true;
  std::vector<double>& rows = lease.rows;
  rows.clear();
  const int row_len = 1 + 2 * nx + n;
  VectorXd r_phase(nx), r_gait(2 * gait.num_joints()), tau(n);

  Plant plant = make_plant(model, full, phase, -1, 0);
  const Gain* gain = &gain_sets.front().second.front();
  // Bumpless transfer: the command's step at the last switch, decaying from bump_start.
  VectorXd bump = VectorXd::Zero(n);
  double bump_start = 0, bump_tau = 0;
  double stretch_start = 0;

  // The interpolated reference, evaluated in place in the phase's order: the arithmetic of
  // gait::Reference::evaluate (same interval, same weights, so the same doubles) without its
  // copies, as it runs in every right-hand side.
  const gait::GaitSamples& samples = ref.samples();
  std::vector<const double*> sample_col(nx);
  for (int i = 0; i < n; ++i)
    sample_col[i] = samples.position.col(gait_of[i]).data(),
    sample_col[n + i] = samples.backward_velocity.col(gait_of[i]).data();
  auto reference_at = [&](double t) {
    if (o.reference == gait::ReferenceMode::interpolated && std::isfinite(t)) {
      const double tc = std::clamp(t, 0.0, gait.duration());
      const int k = std::min(static_cast<int>(std::floor(tc / samples.grid.step)), grid.count - 1);
      const double ta = samples.times[k];
      const double s = std::clamp((tc - ta) / (samples.times[k + 1] - ta), 0.0, 1.0);
      for (int p = 0; p < nx; ++p) r_phase[p] = (1.0 - s) * sample_col[p][k] + s * sample_col[p][k + 1];
      return;
    }
    const double te = o.reference == gait::ReferenceMode::held ? stretch_start : t;
    ref.evaluate(std::clamp(te, 0.0, o.duration), r_gait);
    for (int i = 0; i < n; ++i)
      r_phase[i] = r_gait[gait_of[i]], r_phase[n + i] = r_gait[gait.num_joints() + gait_of[i]];
  };
  // ṙ(t) in the phase's order (for ∂f/∂t): the slope of the interpolated samples over the interval
  // ahead of t, the polynomial's derivatives, zero for the held reference and outside [0, t_f].
  std::vector<double> rdot(nx);
  auto reference_rate = [&](double t) {
    std::fill(rdot.begin(), rdot.end(), 0.0);
    if (o.reference == gait::ReferenceMode::held || t < 0.0 || t >= o.duration) return;
    if (o.reference == gait::ReferenceMode::polynomial) {
      for (int i = 0; i < n; ++i)
        rdot[i] = gait.path(gait_of[i]).velocity(t), rdot[n + i] = gait.path(gait_of[i]).acceleration(t);
      return;
    }
    const int k = std::min(static_cast<int>(std::floor(t / grid.step + gait::kInstantTolerance)), grid.count - 1);
    const double dt = samples.times[k + 1] - samples.times[k];
    for (int p = 0; p < nx; ++p) rdot[p] = (sample_col[p][k + 1] - sample_col[p][k]) / dt;
  };
  std::vector<char> saturated;  // per K row, set by control()
  auto control = [&](double t, const double* x) {
    reference_at(t);
    tau.setZero();
    const ControllerDesign& d = *gain->d;
    const bool ff = o.feedforward && d.u_star.size();
    if (static_cast<int>(saturated.size()) != gain->rows || o.torque_limit) saturated.assign(gain->rows, 0);
    const double* K = gain->K.data();
    const int* st = gain->state.data();
    const double fade = bump_tau > 0 ? std::exp(-(t - bump_start) / bump_tau) : 0.0;
    for (int i = 0; i < gain->rows; ++i, K += gain->cols) {
      double u = ff ? d.u_star[i] : 0.0;
      for (int c = 0; c < gain->cols; ++c) u += K[c] * (r_phase[st[c]] - x[st[c]]);
      if (fade > 0) u += fade * bump[gain->input[i]];
      if (o.torque_limit && std::abs(u) >= *o.torque_limit)
        u = std::clamp(u, -*o.torque_limit, *o.torque_limit), saturated[i] = 1;
      tau[gain->input[i]] += u;
    }
  };
  // Plant state ↔ phase state.
  std::vector<double> xfull(nx), up, qdd;
  auto expand = [&](const double* xp) {
    const int np = plant.v->num_q;
    if (plant.locked >= 0) xfull[plant.locked] = plant.lock_angle, xfull[n + plant.locked] = 0.0;
    for (int k = 0; k < np; ++k) xfull[plant.coord[k]] = xp[k], xfull[n + plant.coord[k]] = xp[np + k];
  };
  auto record = [&](double t, const double* x) {
    rows.push_back(t);
    rows.insert(rows.end(), x, x + nx);
    rows.insert(rows.end(), r_phase.data(), r_phase.data() + nx);
    // The torque the plant receives: a failed (free or locked) joint's motor applies none, whatever
    // the controller commands for it.
    const std::size_t at = rows.size();
    rows.insert(rows.end(), n, 0.0);
    for (int k : plant.input) rows[at + k] = tau[k];
    res.plant_of_sample.push_back(static_cast<int>(res.plant_variants.size()) - 1);
  };
  // The first failure is the one reported; a later one only ends a continued run.
  auto fail = [&](double t, FailureKind kind, const std::string& why) {
    if (res.failure_kind != FailureKind::none) return;
    res.failure_kind = kind, res.failure = why, res.failed_at = t;
  };
  // Whether the run must end at (t, x): a numerical failure always ends it, a fall unless the run
  // continues to t_f.
  auto must_stop = [&](double t, const double* x) -> bool {
    for (int i = 0; i < nx; ++i)
      if (!std::isfinite(x[i])) return fail(t, FailureKind::integrator, "the state became non-finite"), true;
    for (int i = 0; i < n; ++i)
      if (std::abs(x[i]) > kExplodingAngle || std::abs(x[n + i]) > kExplodingRate)
        return fail(t, FailureKind::integrator,
                    "the state is exploding (" + std::string(full.coordinate_names[i]) +
                        ": q = " + format_number(x[i], 3) + " rad, q̇ = " + format_number(x[n + i], 3) +
                        " rad/s): a numerical instability of the integrator, not a fall"),
               true;
    if (res.failure_kind == FailureKind::fall) return false;  // continuing after the fall
    if (trunk >= 0) {
      full.link_endpoints(x, nullptr, E.data());
      const double tilt = std::atan2(E[4 * trunk] - E[4 * trunk + 2], E[4 * trunk + 1] - E[4 * trunk + 3]);
      if (std::abs(tilt) > o.max_trunk_tilt)
        return fail(t, FailureKind::fall,
                    std::string(full.link_names[trunk]) + " tilt " + format_number(tilt, 6) + " rad beyond the limit " +
                        format_number(o.max_trunk_tilt, 6)),
               o.on_failure == OnFailure::stop;
      if (E[4 * trunk + 3] < min_hip_height)
        return fail(t, FailureKind::fall,
                    "hip height " + format_number(E[4 * trunk + 3], 6) + " m below the limit " +
                        format_number(min_hip_height, 6) + " m"),
               o.on_failure == OnFailure::stop;
    }
    return false;
  };

  // The swing foot's height (m) in the phase state held in xfull, and its rate.
  std::vector<double> points(2 * static_cast<std::size_t>(full.num_points)), Js(2 * static_cast<std::size_t>(n));
  const std::size_t foot_y = 2 * static_cast<std::size_t>(full.num_points - 1) + 1;
  auto swing_height = [&] {
    full.joint_positions(xfull.data(), nullptr, points.data());
    return points[foot_y];
  };
  auto swing_height_rate = [&] {
    full.swing_foot_jacobian(xfull.data(), nullptr, Js.data());
    double r = 0;
    for (int i = 0; i < n; ++i) r += Js[static_cast<std::size_t>(n + i)] * xfull[static_cast<std::size_t>(n + i)];
    return r;
  };
  if (watch_touchdown && !full.swing_foot_jacobian)
    throw InvalidArgument("simulate: variant " + phase + " has no swing-foot Jacobian for the touchdown event");
  // The last accepted step while watching for touchdown: the bracket's left end.
  double prev_t = 0, prev_h = 0;
  std::vector<double> prev_x;

  // The plant's truth: the failed joint (its motor dead or seized) and the braked joint. A joint is
  // held by a locked variant when it is seized or braked, else a dead motor's joint swings free.
  int failed = -1, braked = -1;
  FaultKind failed_kind = FaultKind::free;
  std::optional<double> lock_at;  // a locked fault's given angle
  const std::vector<std::string> coordinate_names(full.coordinate_names, full.coordinate_names + n);
  auto update_plant = [&](double t) {
    (void)t;
    const int held = failed >= 0 && failed_kind == FaultKind::locked ? failed : braked;
    if (held >= 0) {
      if (plant.locked == held) return;
      // Impulsive lock: keep (D q̇)_r of the other coordinates, q̇_j → 0.
      const int j = held;
      MatrixXd D(n, n);
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Dr(n, n);
      full.mass_matrix(xf.data(), nullptr, Dr.data());
      D = Dr;
      VectorXd p = D * xf.tail(n);
      std::vector<int> keep;
      for (int i = 0; i < n; ++i)
        if (i != j) keep.push_back(i);
      MatrixXd Drr(n - 1, n - 1);
      VectorXd pr(n - 1);
      for (int a = 0; a < n - 1; ++a) {
        pr[a] = p[keep[a]];
        for (int c = 0; c < n - 1; ++c) Drr(a, c) = D(keep[a], keep[c]);
      }
      VectorXd v = Drr.ldlt().solve(pr);
      for (int a = 0; a < n - 1; ++a) xf[n + keep[a]] = v[a];
      xf[n + j] = 0.0;
      if (held == failed && lock_at) xf[j] = *lock_at, lock_at.reset();
      plant = make_plant(model, full, phase + "_locked_" + coordinate_names[static_cast<std::size_t>(j)], j, xf[j]);
    } else if (failed >= 0) {
      plant = make_plant(model, full, phase + "_free_" + coordinate_names[static_cast<std::size_t>(failed)], -1, 0);
    } else {
      plant = make_plant(model, full, phase, -1, 0);
    }
  };

  control(0.0, xf.data());
  record(0.0, xf.data());
  std::vector<double> xp;
  bool stop = false, halted = false, touched = false;
  std::size_t next_tick = 0;
  VectorXd sample_command(n), sample_state(nx);
  // The supervisor's sample at (t, x) (the phase state); an action that asks for nothing is none.
  auto sample_supervisor = [&](double t, const double* x) -> std::optional<SupervisorAction> {
    control(t, x);
    sample_command = tau, sample_state = Eigen::Map<const VectorXd>(x, nx);
    SupervisorView view;
    view.time = t, view.x = &sample_state, view.command = &sample_command, view.coordinates = &coordinate_names;
    SupervisorAction act = o.supervisor->sample(view);
    if (act.brake.empty() && act.release.empty() && !act.schedule) return std::nullopt;
    return act;
  };
  auto apply_action = [&](const SupervisorAction& act, double t0) {
    if (!act.brake.empty()) {
      const int j = coord_index(act.brake);
      const bool can = j >= 0 && plant.locked < 0 && (failed < 0 || failed == j);
      if (can) braked = j, update_plant(t0);
      res.plant_events.push_back({t0, std::string(can ? "" : "ignored ") + "brake:" + act.brake});
    }
    if (!act.release.empty()) {
      const int j = coord_index(act.release);
      const bool can = j >= 0 && braked == j;
      if (can) braked = -1, update_plant(t0);
      res.plant_events.push_back({t0, std::string(can ? "" : "ignored ") + "release:" + act.release});
    }
    if (act.schedule) {
      std::size_t k = 0;
      while (k < gain_sets.size() && gain_sets[k].first != act.schedule) ++k;
      if (k == gain_sets.size())
        gain_sets.emplace_back(act.schedule,
                               build_gains(*act.schedule, "the supervisor's schedule " + std::to_string(k)));
      if (k != active_set) {
        active_set = k, ++res.controller_switches;
        control(t0, xf.data());
        const VectorXd before = tau;
        for (size_t g = 0; g < schedule.size(); ++g)
          if (schedule[g].start <= t0 + 1e-12) gain = &gain_sets[k].second[g];
        bump_tau = 0;
        control(t0, xf.data());
        bump_start = t0, bump_tau = act.bumpless_time, bump = before - tau;
      }
    }
  };
  // The stretch [t0, t1] runs from the last boundary (or a sample that acted) to the next boundary.
  double t_from = 0;
  std::optional<SupervisorAction> acted;  // a sample's action inside the last stretch, applied at t_from
  for (size_t s = 0; s + 1 < b.size() && !stop;) {
    const double t0 = t_from, t1 = b[s + 1];
    stretch_start = t0;
    // Switches at t0: the active schedule's entry, the faults, the supervisor's sample.
    const std::vector<Gain>& active = gain_sets[active_set].second;
    for (size_t g = 0; g < schedule.size(); ++g)
      if (schedule[g].start <= t0 + 1e-12) gain = &active[g];
    for (const FaultEvent& f : faults) {
      if (std::abs(f.time - t0) > 1e-12) continue;
      const int j = coord_index(f.joint);
      if (f.kind == FaultKind::repair) {
        failed = -1, braked = -1;
      } else {
        failed = j, failed_kind = f.kind;
        if (f.kind == FaultKind::locked && f.lock_angle) lock_at = *f.lock_angle;
      }
      update_plant(t0);
      res.plant_events.push_back({t0, std::string(to_string(f.kind)) + ":" + f.joint});
    }
    while (!acted && next_tick < ticks.size() && ticks[next_tick] < t0 - 1e-12) ++next_tick;
    if (!acted && next_tick < ticks.size() && std::abs(ticks[next_tick] - t0) <= 1e-12) {
      ++next_tick;
      acted = sample_supervisor(t0, xf.data());
    }
    if (acted) apply_action(*acted, t0), acted.reset();
    if (res.plant_variants.empty() || res.plant_variants.back() != plant.v->name)
      res.plant_variants.push_back(plant.v->name);
    const int np = plant.v->num_q, mp = plant.v->num_u;
    xp.assign(2 * np, 0.0);
    for (int k = 0; k < np; ++k) xp[k] = xf[plant.coord[k]], xp[np + k] = xf[n + plant.coord[k]];
    up.assign(mp, 0.0);
    qdd.assign(np, 0.0);
    const double* params = plant.locked >= 0 ? &plant.lock_angle : nullptr;
    std::optional<ContactDynamics> ground;
    std::vector<double> ac;
    if (contact) ground.emplace(*contact, *plant.v, plant.lock_angle), ac.assign(np, 0.0);

    OdeSystem sys;
    sys.n = 2 * np;
    sys.rhs = [&](double t, const double* x, double* dx) {
      expand(x);
      control(t, xfull.data());
      for (int k = 0; k < mp; ++k) up[k] = tau[plant.input[k]];
      plant.v->forward_dynamics(x, x + np, up.data(), params, qdd.data());
      if (ground && ground->acceleration(x, ac.data()).points_in_contact > 0)
        for (int k = 0; k < np; ++k) qdd[k] += ac[k];
      for (int k = 0; k < np; ++k) dx[k] = x[np + k], dx[np + k] = qdd[k];
    };
    // The gain on the plant's own states: row i of K → Kp row i over [q_p; q̇_p], driving plant input
    // k_of[i] (−1: a joint without a motor in this plant). ∂u_i/∂x_p = −Kp_i unless u_i saturates.
    const int nxp = 2 * np;
    std::vector<int> k_of(gain->rows, -1);
    std::vector<double> Kp(static_cast<size_t>(gain->rows) * nxp, 0.0);
    for (int i = 0; i < gain->rows; ++i) {
      for (int a = 0; a < mp; ++a)
        if (plant.input[a] == gain->input[i]) k_of[i] = a;
      for (int c = 0; c < gain->cols; ++c) {
        const int fs = gain->state[c], fc = fs % n;  // phase state and coordinate
        if (fc == plant.locked) continue;
        const int pc = static_cast<int>(std::find(plant.coord.begin(), plant.coord.end(), fc) - plant.coord.begin());
        Kp[static_cast<size_t>(i) * nxp + (fs >= n ? np : 0) + pc] += gain->K[static_cast<size_t>(i) * gain->cols + c];
      }
    }
    std::vector<double> A(static_cast<size_t>(nxp) * nxp), B(static_cast<size_t>(nxp) * mp);
    sys.jacobian = [&](double t, const double* x, double* J, double* dfdt) {
      expand(x);
      control(t, xfull.data());
      for (int k = 0; k < mp; ++k) up[k] = tau[plant.input[k]];
      plant.v->dynamics_jacobian(x, x + np, up.data(), params, A.data(), B.data());
      std::copy(A.begin(), A.end(), J);
      // J = A + B ∂u/∂x = A − Σ_i B[:, k_i] Kp_i; ∂f/∂t = Σ_i B[:, k_i] (K ṙ)_i (unsaturated rows only).
      if (dfdt) {
        reference_rate(t);
        std::fill(dfdt, dfdt + nxp, 0.0);
      }
      for (int i = 0; i < gain->rows; ++i) {
        const int k = k_of[i];
        if (k < 0 || saturated[i]) continue;
        const double* Ki = Kp.data() + static_cast<size_t>(i) * nxp;
        double du_dt = 0.0;
        if (dfdt) {
          const double* Kr = gain->K.data() + static_cast<size_t>(i) * gain->cols;
          for (int c = 0; c < gain->cols; ++c) du_dt += Kr[c] * rdot[gain->state[c]];
          if (bump_tau > 0) du_dt -= std::exp(-(t - bump_start) / bump_tau) / bump_tau * bump[gain->input[i]];
        }
        for (int row = np; row < nxp; ++row) {  // rows 0…np−1 of B are ∂q̇/∂u = 0
          const double b = B[static_cast<size_t>(row) * mp + k];
          double* Jr = J + static_cast<size_t>(row) * nxp;
          for (int c = 0; c < nxp; ++c) Jr[c] -= b * Ki[c];
          if (dfdt) dfdt[row] += b * du_dt;
        }
      }
      // The contact's ∂(D⁻¹ τ_c)/∂x (it does not depend on t).
      if (ground) ground->add_jacobian(x, J);
    };
    // The whole run's budget: this stretch may take what the earlier ones left.
    IntegratorOptions stretch = o.integrator;
    const long left = o.max_run_steps - res.steps;
    const bool budget_binds = left < stretch.max_steps;
    if (budget_binds) stretch.max_steps = left;
    if (watch_touchdown) {
      expand(xp.data());
      prev_t = t0, prev_h = swing_height(), prev_x = xp;
    }
    // The last accepted step's end, for the samples inside the next one.
    double last_t = t0;
    std::vector<double> last_x = xp, fa(2 * np), fb(2 * np), xs(2 * np), xk;
    double acted_at = 0;
    IntegrateResult ir = integrate(sys, t0, t1, xp.data(), stretch, [&](double t, const double* x) {
      expand(x);
      if (watch_touchdown) {
        const double h = swing_height();
        if (prev_t >= t_min - 1e-12 && prev_h > 0 && h <= 0) return touched = true, false;
        prev_t = t, prev_h = h, prev_x.assign(x, x + 2 * np);
      }
      // The supervisor's samples in (last_t, t], short of the stretch's end (sampled at the next
      // stretch's start, after its events), each recorded on the step's cubic Hermite interpolant.
      bool rhs_done = false;
      while (next_tick < ticks.size() && ticks[next_tick] <= t + 1e-12 && ticks[next_tick] < t1 - 1e-12) {
        const double tk = ticks[next_tick++];
        if (tk <= last_t + 1e-12) continue;
        if (!rhs_done) sys.rhs(last_t, last_x.data(), fa.data()), sys.rhs(t, x, fb.data()), rhs_done = true;
        const double hs = t - last_t, th = (tk - last_t) / hs, t2 = th * th, t3 = t2 * th;
        const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + th, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
        for (int k = 0; k < 2 * np; ++k)
          xs[static_cast<std::size_t>(k)] = h00 * last_x[static_cast<std::size_t>(k)] +
                                            h10 * hs * fa[static_cast<std::size_t>(k)] + h01 * x[k] +
                                            h11 * hs * fb[static_cast<std::size_t>(k)];
        expand(xs.data());
        xk = xfull;
        acted = sample_supervisor(tk, xk.data());
        if (acted) return acted_at = tk, false;  // integrated afresh to tk below
        if (o.supervisor->record_samples()) control(tk, xk.data()), record(tk, xk.data());
        expand(x);
      }
      last_t = t, last_x.assign(x, x + 2 * np);
      control(t, xfull.data());
      record(t, xfull.data());
      halted = must_stop(t, xfull.data());
      return !halted;
    });
    res.steps += ir.steps;
    res.rhs_calls += ir.rhs_calls;
    if (acted) {
      // A sample acted inside the last step: the run goes on from there, integrated afresh.
      xp = last_x;
      if (acted_at > last_t) {
        const IntegrateResult pr =
            integrate(sys, last_t, acted_at, xp.data(), stretch, [](double, const double*) { return true; });
        res.steps += pr.steps;
        res.rhs_calls += pr.rhs_calls;
        if (!pr.ok) fail(pr.t, FailureKind::integrator, pr.message), stop = true;
      }
      expand(xp.data());
      control(acted_at, xfull.data());
      record(acted_at, xfull.data());
      halted = must_stop(acted_at, xfull.data());
    }
    if (touched) {
      // The crossing lies in (prev_t, ir.t]: its root on the step's cubic Hermite interpolant, then
      // Newton on the event time with the integrator's own state at each trial time.
      const double ta = prev_t, tb = ir.t, hstep = tb - ta;
      std::vector<double> fa(2 * np), fb(2 * np), xi(2 * np);
      sys.rhs(ta, prev_x.data(), fa.data());
      sys.rhs(tb, xp.data(), fb.data());
      res.rhs_calls += 2;
      auto height_at = [&](double theta) {
        const double t2 = theta * theta, t3 = t2 * theta;
        const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + theta, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
        for (int k = 0; k < 2 * np; ++k)
          xi[k] = h00 * prev_x[k] + h10 * hstep * fa[k] + h01 * xp[k] + h11 * hstep * fb[k];
        expand(xi.data());
        return swing_height();
      };
      // Illinois regula falsi on θ ∈ [0, 1]: h(0) > 0 ≥ h(1).
      double a = 0, b = 1, ha = prev_h, hb = height_at(1.0);
      int side = 0;
      for (int it = 0; it < 100 && b - a > 1e-15; ++it) {
        const double c = (a * hb - b * ha) / (hb - ha), hc = height_at(c);
        if (hc == 0) {
          a = b = c;
          break;
        }
        if (hc > 0) {
          a = c, ha = hc;
          if (side == 1) hb *= 0.5;
          side = 1;
        } else {
          b = c, hb = hc;
          if (side == -1) ha *= 0.5;
          side = -1;
        }
      }
      double t_star = ta + 0.5 * (a + b) * hstep, h_star = 0;
      std::vector<double> xs;
      for (int it = 0; it < 8; ++it) {
        xs = prev_x;
        if (t_star > ta) {
          IntegrateResult pr =
              integrate(sys, ta, t_star, xs.data(), stretch, [](double, const double*) { return true; });
          res.steps += pr.steps;
          res.rhs_calls += pr.rhs_calls;
          if (!pr.ok) break;
        }
        expand(xs.data());
        h_star = swing_height();
        const double rate = swing_height_rate();
        if (std::abs(h_star) <= 1e-13 || !(rate < 0)) break;
        t_star = std::clamp(t_star - h_star / rate, ta, tb);
      }
      xp = xs;
      expand(xp.data());
      control(t_star, xfull.data());
      record(t_star, xfull.data());
      TouchdownState tdown;
      tdown.time = t_star, tdown.height = h_star;
      tdown.x = Eigen::Map<const VectorXd>(xfull.data(), nx);
      res.touchdown = std::move(tdown);
      halted = must_stop(t_star, xfull.data());
      stop = true;
    }
    if (!ir.ok && budget_binds && ir.out_of_steps)
      fail(ir.t, FailureKind::integrator,
           "the run's budget of " + std::to_string(o.max_run_steps) + " integrator steps is spent at t = " +
               format_number(ir.t, 6) + " s of t_f = " + format_number(o.duration) + " s (" + ir.message + ")");
    else if (!ir.ok)
      fail(ir.t, FailureKind::integrator, ir.message);
    if (!ir.ok || halted) stop = true;
    expand(xp.data());
    for (int i = 0; i < nx; ++i) xf[i] = xfull[i];
    if (acted)
      t_from = acted_at;
    else
      t_from = t1, ++s;
  }
  if (watch_touchdown && !res.touchdown && res.failure_kind == FailureKind::none)
    fail(t_end, FailureKind::no_touchdown,
         "the swing foot did not touch down between " + format_number(t_min, 6) + " s and " + format_number(t_end, 6) +
             " s (t_f = " + format_number(o.duration) + " s)");
  res.completed = res.failure_kind == FailureKind::none;
  for (int& p : res.plant_of_sample) p = std::max(p, 0);  // t = 0 is recorded before the first stretch

  // The trajectory.
  const int T = static_cast<int>(rows.size() / row_len);
  std::vector<std::string> names(full.coordinate_names, full.coordinate_names + n);
  res.trajectory = metrics::Trajectory::zeros(names, names, T);
  for (int r = 0; r < T; ++r) {
    const double* row = rows.data() + static_cast<size_t>(r) * row_len;
    res.trajectory.time[r] = row[0];
    for (int c = 0; c < nx; ++c)
      res.trajectory.state(r, c) = row[1 + c], res.trajectory.reference(r, c) = row[1 + nx + c];
    for (int c = 0; c < n; ++c) res.trajectory.torque(r, c) = row[1 + 2 * nx + c];
  }
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace bipedlqr
