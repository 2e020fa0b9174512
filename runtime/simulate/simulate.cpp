#include "runtime/simulate/simulate.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/Dense>

#include "runtime/common/error.h"
#include "runtime/gait/gait_samples.h"

namespace bipedlqr {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

// The plant of one stretch: a generated variant and how its coordinates sit in the phase's.
struct Plant {
  const Variant* v = nullptr;
  std::vector<int> coord;   // plant coordinate → phase coordinate
  std::vector<int> input;   // plant input → phase coordinate
  int locked = -1;          // phase coordinate held, or −1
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
  std::vector<int> state;  // K column → index into the phase state [q; q̇]
  std::vector<int> input;  // K row → phase coordinate
};

}  // namespace

SimulationResult simulate(const Model& model, const std::string& phase, const gait::Gait& gait,
                          const std::vector<ScheduledController>& schedule, const std::vector<FaultEvent>& faults,
                          const SimulationOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  const Variant& full = find_variant(model, phase);
  if (full.kind != VariantKind::full) throw InvalidArgument("simulate: '" + phase + "' is not a support phase");
  const int n = full.num_q, nx = 2 * n;
  const gait::StepGrid grid = gait::MakeStepGrid(o.duration, o.step, "simulate");
  if (std::abs(gait.duration() - o.duration) > 1e-12 * o.duration)
    throw InvalidArgument("simulate: the gait lasts " + std::to_string(gait.duration()) + " s but the run " +
                          std::to_string(o.duration) + " s");
  std::vector<int> gait_of(n);
  for (int i = 0; i < n; ++i) gait_of[i] = gait.JointIndex(full.coordinate_names[i]);
  const gait::Reference ref(gait, o.step, o.reference);

  auto coord_index = [&](const std::string& joint) {
    for (int i = 0; i < n; ++i)
      if (joint == full.coordinate_names[i]) return i;
    return -1;
  };

  // Controllers.
  if (schedule.empty()) throw InvalidArgument("simulate: the controller schedule is empty");
  if (schedule.front().start != 0.0) throw InvalidArgument("simulate: the first controller must start at t = 0");
  std::vector<Gain> gains;
  for (size_t s = 0; s < schedule.size(); ++s) {
    const ControllerDesign& d = schedule[s].design;
    const std::string where = "simulate: controller " + std::to_string(s) + " (" + d.label + ")";
    if (s > 0 && !(schedule[s].start > schedule[s - 1].start))
      throw InvalidArgument("simulate: the schedule's start times must increase (entry " + std::to_string(s) + ")");
    if (schedule[s].start < 0 || schedule[s].start > o.duration)
      throw InvalidArgument(where + ": start " + std::to_string(schedule[s].start) + " s outside the SSP");
    if (d.K.rows() != static_cast<long>(d.input_names.size()) || d.K.cols() != static_cast<long>(d.state_names.size()))
      throw InvalidArgument(where + ": K is " + std::to_string(d.K.rows()) + "×" + std::to_string(d.K.cols()) + " but it names " +
                            std::to_string(d.input_names.size()) + " inputs and " + std::to_string(d.state_names.size()) + " states");
    if (d.u_star.size() != 0 && d.u_star.size() != d.K.rows()) throw InvalidArgument(where + ": u_star has the wrong size");
    if (!d.K.allFinite()) throw InvalidArgument(where + ": K is not finite");
    Gain g;
    g.d = &d;
    for (const std::string& sname : d.state_names) {
      bool vel = sname.rfind("qd:", 0) == 0;
      int c = coord_index(sname.substr(vel ? 3 : 2));
      if (c < 0 || !(vel || sname.rfind("q:", 0) == 0)) throw InvalidArgument(where + ": unknown state '" + sname + "'");
      g.state.push_back(vel ? n + c : c);
    }
    for (const std::string& j : d.input_names) {
      int c = coord_index(j);
      if (c < 0) throw InvalidArgument(where + ": unknown input joint '" + j + "'");
      g.input.push_back(c);
    }
    gains.push_back(g);
  }
  if (faults.size() > 1) throw InvalidArgument("simulate: at most one fault event per run");
  for (const FaultEvent& f : faults) {
    if (coord_index(f.joint) < 0)
      throw InvalidArgument("simulate: fault joint '" + f.joint + "' is not a joint of " + phase);
    if (!(f.time >= 0 && f.time <= o.duration)) throw InvalidArgument("simulate: fault time outside the SSP");
  }

  // Stretch boundaries: every step instant, every switch, the fault.
  std::vector<double> cuts;
  for (int k = 0; k <= grid.count; ++k) cuts.push_back(grid.Time(k));
  for (const auto& s : schedule) cuts.push_back(s.start);
  for (const auto& f : faults) cuts.push_back(f.time);
  std::sort(cuts.begin(), cuts.end());
  std::vector<double> b;
  for (double c : cuts)
    if (b.empty() || c - b.back() > 1e-12) b.push_back(c);
    else b.back() = std::max(b.back(), c);
  // The integrator restarts only where the right-hand side jumps: at a switch, at the fault and, with
  // the held reference, at every step instant. Elsewhere a step instant is only a stop it lands on
  // (the interpolated reference has a kink there, the polynomial one nothing).
  auto near = [](double a, double c) { return std::abs(a - c) <= 1e-12; };
  std::vector<char> restart(b.size(), o.reference == gait::ReferenceMode::kHeld);
  restart.front() = restart.back() = 1;
  for (size_t i = 0; i < b.size(); ++i) {
    for (const auto& s : schedule) restart[i] |= near(b[i], s.start);
    for (const auto& f : faults) restart[i] |= near(b[i], f.time);
  }

  // Initial state.
  VectorXd xf(nx);
  if (o.x0) {
    if (o.x0->size() != nx || !o.x0->allFinite()) throw InvalidArgument("simulate: x0 needs " + std::to_string(nx) + " finite values");
    xf = *o.x0;
  } else {
    VectorXd r0 = ref.Evaluate(0.0);
    for (int i = 0; i < n; ++i) xf[i] = r0[gait_of[i]], xf[n + i] = 0.0;
  }

  const int torso = [&] {
    for (int l = 0; l < full.num_links; ++l)
      if (std::string(full.link_names[l]) == "torso") return l;
    return -1;
  }();
  const int hip = [&] {
    for (int p = 0; p < full.num_points; ++p)
      if (std::string(full.point_names[p]).find("hip") != std::string::npos) return p;
    return -1;
  }();

  SimulationResult res;
  std::vector<double> rows;  // time, x (2n), r (2n), τ (n)
  const int row_len = 1 + 2 * nx + n;
  VectorXd r_phase(nx), r_gait(2 * gait.num_joints()), tau(n);
  std::vector<double> E(4 * full.num_links), P(2 * full.num_points);

  Plant plant = make_plant(model, full, phase, -1, 0);
  const Gain* gain = &gains.front();
  double stretch_start = 0;

  auto reference_at = [&](double t) {
    const double te = o.reference == gait::ReferenceMode::kHeld ? stretch_start : t;
    ref.Evaluate(std::clamp(te, 0.0, o.duration), r_gait);
    for (int i = 0; i < n; ++i) r_phase[i] = r_gait[gait_of[i]], r_phase[n + i] = r_gait[gait.num_joints() + gait_of[i]];
  };
  auto control = [&](double t, const double* x) {
    reference_at(t);
    tau.setZero();
    const ControllerDesign& d = *gain->d;
    for (long i = 0; i < d.K.rows(); ++i) {
      double u = o.feedforward && d.u_star.size() ? d.u_star[i] : 0.0;
      for (long c = 0; c < d.K.cols(); ++c) u += d.K(i, c) * (r_phase[gain->state[c]] - x[gain->state[c]]);
      if (o.torque_limit) u = std::clamp(u, -*o.torque_limit, *o.torque_limit);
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
    rows.insert(rows.end(), tau.data(), tau.data() + n);
  };
  auto fallen = [&](double t, const double* x) -> bool {
    for (int i = 0; i < nx; ++i)
      if (!std::isfinite(x[i])) return res.failure = "the state became non-finite", res.failed_at = t, true;
    if (torso >= 0) {
      full.link_endpoints(x, nullptr, E.data());
      double tilt = std::atan2(E[4 * torso] - E[4 * torso + 2], E[4 * torso + 1] - E[4 * torso + 3]);
      if (std::abs(tilt) > o.max_torso_tilt)
        return res.failure = "torso tilt " + std::to_string(tilt) + " rad beyond the limit", res.failed_at = t, true;
    }
    if (hip >= 0) {
      full.joint_positions(x, nullptr, P.data());
      if (P[2 * hip + 1] < o.min_hip_height)
        return res.failure = "hip height " + std::to_string(P[2 * hip + 1]) + " m below the limit", res.failed_at = t, true;
    }
    return false;
  };

  control(0.0, xf.data());
  record(0.0, xf.data());
  std::vector<double> xp;
  bool stop = false;
  for (size_t s = 0; s + 1 < b.size() && !stop;) {
    size_t e = s + 1;
    while (!restart[e]) ++e;
    const double t0 = b[s], t1 = b[e];
    const std::vector<double> stops(b.begin() + static_cast<long>(s) + 1, b.begin() + static_cast<long>(e));
    s = e;
    stretch_start = t0;
    // Switches at t0.
    for (size_t g = 0; g < schedule.size(); ++g)
      if (schedule[g].start <= t0 + 1e-12) gain = &gains[g];
    for (const FaultEvent& f : faults) {
      if (std::abs(f.time - t0) > 1e-12 || plant.v != &full) continue;
      const int j = coord_index(f.joint);
      if (f.kind == FaultKind::free) {
        plant = make_plant(model, full, phase + "_free_" + f.joint, -1, 0);
      } else {
        // Impulsive lock: keep (D q̇)_r of the other coordinates, q̇_j → 0.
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
        if (f.lock_angle) xf[j] = *f.lock_angle;
        plant = make_plant(model, full, phase + "_locked_" + f.joint, j, xf[j]);
      }
    }
    if (res.plant_variants.empty() || res.plant_variants.back() != plant.v->name) res.plant_variants.push_back(plant.v->name);
    const int np = plant.v->num_q, mp = plant.v->num_u;
    xp.assign(2 * np, 0.0);
    for (int k = 0; k < np; ++k) xp[k] = xf[plant.coord[k]], xp[np + k] = xf[n + plant.coord[k]];
    up.assign(mp, 0.0);
    qdd.assign(np, 0.0);
    const double* params = plant.locked >= 0 ? &plant.lock_angle : nullptr;

    OdeSystem sys;
    sys.n = 2 * np;
    sys.rhs = [&](double t, const double* x, double* dx) {
      expand(x);
      control(t, xfull.data());
      for (int k = 0; k < mp; ++k) up[k] = tau[plant.input[k]];
      plant.v->forward_dynamics(x, x + np, up.data(), params, qdd.data());
      for (int k = 0; k < np; ++k) dx[k] = x[np + k], dx[np + k] = qdd[k];
    };
    std::vector<double> A(4 * np * np), B(2 * np * mp);
    sys.jacobian = [&](double t, const double* x, double* J) {
      expand(x);
      control(t, xfull.data());
      for (int k = 0; k < mp; ++k) up[k] = tau[plant.input[k]];
      plant.v->dynamics_jacobian(x, x + np, up.data(), params, A.data(), B.data());
      std::copy(A.begin(), A.end(), J);
      // J += B ∂u_p/∂x_p with ∂u/∂x = −K on the plant's states (zero where saturated).
      const ControllerDesign& d = *gain->d;
      for (long i = 0; i < d.K.rows(); ++i) {
        const int coord = gain->input[i];
        int k = -1;
        for (int a = 0; a < mp; ++a)
          if (plant.input[a] == coord) k = a;
        if (k < 0) continue;
        if (o.torque_limit && std::abs(tau[coord]) >= *o.torque_limit) continue;
        for (long c = 0; c < d.K.cols(); ++c) {
          const int fs = gain->state[c];  // phase state index
          const int fc = fs % n;
          if (fc == plant.locked) continue;
          const int pc = static_cast<int>(std::find(plant.coord.begin(), plant.coord.end(), fc) - plant.coord.begin());
          const int ps = (fs >= n ? np : 0) + pc;
          for (int row = 0; row < 2 * np; ++row) J[row * 2 * np + ps] -= B[row * mp + k] * d.K(i, c);
        }
      }
    };
    IntegrateResult ir = integrate(sys, t0, t1, xp.data(), o.integrator, [&](double t, const double* x) {
      expand(x);
      control(t, xfull.data());
      record(t, xfull.data());
      if (fallen(t, xfull.data())) return false;
      return true;
    }, stops);
    res.steps += ir.steps;
    res.rhs_calls += ir.rhs_calls;
    if (!ir.ok && res.failure.empty()) res.failure = ir.message, res.failed_at = ir.t;
    if (!res.failure.empty()) stop = true;
    expand(xp.data());
    for (int i = 0; i < nx; ++i) xf[i] = xfull[i];
  }
  res.completed = res.failure.empty();

  // The trajectory.
  const int T = static_cast<int>(rows.size() / row_len);
  std::vector<std::string> names(full.coordinate_names, full.coordinate_names + n);
  res.trajectory = metrics::Trajectory::Zeros(names, names, T);
  for (int r = 0; r < T; ++r) {
    const double* row = rows.data() + static_cast<size_t>(r) * row_len;
    res.trajectory.time[r] = row[0];
    for (int c = 0; c < nx; ++c) res.trajectory.state(r, c) = row[1 + c], res.trajectory.reference(r, c) = row[1 + nx + c];
    for (int c = 0; c < n; ++c) res.trajectory.torque(r, c) = row[1 + 2 * nx + c];
  }
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace bipedlqr
