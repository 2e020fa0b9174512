#include "runtime/fault/mode_controllers.h"

#include <chrono>
#include <cmath>

#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/control/lqr_design.h"
#include "runtime/experiment/experiment.h"

namespace bipedlqr {

using Eigen::MatrixXd;
using Eigen::VectorXd;

std::string to_string(const FaultMode& m) {
  switch (m.kind) {
    case ModeKind::full:
      return "full";
    case ModeKind::free:
      return "free:" + m.joint;
    case ModeKind::locked:
      return "locked:" + m.joint;
  }
  return "";
}

void check_mjls_options(const MjlsOptions& o, std::string_view who) {
  const std::string w(who);
  for (const auto& [v, name] : {std::pair{o.fault_rate, "fault rate"}, std::pair{o.brake_rate, "brake rate"},
                                std::pair{o.release_rate, "release rate"}})
    if (!(v >= 0) || !std::isfinite(v))
      throw InvalidArgument(w + ": the MJLS " + name + " must be finite and ≥ 0 (got " + format_number(v) + ")");
  if (!(o.fictitious_decay > 0) || !std::isfinite(o.fictitious_decay))
    throw InvalidArgument(w + ": the MJLS fictitious decay must be finite and > 0 (got " +
                          format_number(o.fictitious_decay) + ")");
}

ModeControllers::ModeControllers(Walker& walker, std::vector<std::string> joints, double lock_bucket, MjlsOptions mjls)
    : walker_(walker), joints_(std::move(joints)), bucket_(lock_bucket), mjls_(std::move(mjls)) {
  if (!(bucket_ > 0) || !std::isfinite(bucket_))
    throw InvalidArgument("fault controllers: the lock-angle bucket must be finite and > 0 (got " +
                          format_number(bucket_) + ")");
  check_mjls_options(mjls_, "fault controllers");
}

double ModeControllers::bucket(double angle) const { return bucket_ * std::round(angle / bucket_); }

namespace {

// The design of `variant` at gait time t with the step spec's weights, its own full-order model.
LqrDesign design_mode(const ExperimentSpec& s, const Model& m, const std::string& variant, const gait::Gait& g,
                      double t, bool reduced, std::optional<double> lock) {
  LqrDesignOptions o = design_options(s, t);
  o.reduced = reduced;
  o.linearization.lock_angle = lock;
  try {
    return design_lqr(m, variant, g, o);
  } catch (const NoSolution& e) {
    throw NoSolution("fault controllers: the design for " + variant + (reduced ? " (reduced)" : "") +
                     " at t = " + format_number(t) + " s: " + e.what());
  }
}

}  // namespace

const std::vector<ScheduledController>& ModeControllers::lqr(int k, const FaultMode& mode) {
  if (mode.kind == ModeKind::full) return walker_.controllers(k);
  const std::string& phase = walker_.phase(k);
  const double lock = bucket(mode.lock_angle);
  const std::string key = "lqr " + phase + " " + to_string(mode) +
                          (mode.kind == ModeKind::locked ? " " + format_number(lock, 17) : std::string());
  auto it = cache_.find(key);
  if (it != cache_.end()) return on_run_times(k, key, it->second);
  const auto t0 = std::chrono::steady_clock::now();
  const ExperimentSpec& s = walker_.spec().step;
  const Model& m = find_model(s.model);
  std::vector<ScheduledController> sch;
  for (double t : s.schedule) {
    const bool locked = mode.kind == ModeKind::locked;
    const std::string variant = phase + (locked ? "_locked_" : "_free_") + mode.joint;
    LqrDesign d = design_mode(s, m, variant, walker_.gait(k), t, !locked, locked ? std::optional(lock) : std::nullopt);
    d.controller.label = to_string(mode) + " LQR";
    sch.push_back({t, std::move(d.controller)});
    ++designs_;
  }
  drop_unasked_feedforward(sch);
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return on_run_times(k, key, cache_.emplace(key, std::move(sch)).first->second);
}

void ModeControllers::drop_unasked_feedforward(std::vector<ScheduledController>& sch) const {
  const ExperimentSpec& s = walker_.spec().step;
  if (s.controller_kind != ControllerKind::mpc || s.feedforward) return;
  for (ScheduledController& c : sch) c.design.u_star.resize(0);
}

const std::vector<ScheduledController>& ModeControllers::on_run_times(int k, const std::string& key,
                                                                      const std::vector<ScheduledController>& sch) {
  if (walker_.spec().step.controller_kind != ControllerKind::tvlqr) return sch;
  auto it = on_knots_.find(key);
  if (it != on_knots_.end()) return it->second;
  std::vector<ScheduledController> out;
  std::size_t e = 0;
  for (const ScheduledController& knot : walker_.controllers(k)) {
    while (e + 1 < sch.size() && sch[e + 1].start <= knot.start + 1e-12) ++e;
    out.push_back({knot.start, sch[e].design});
  }
  return on_knots_.emplace(key, std::move(out)).first->second;
}

const std::vector<ScheduledController>& ModeControllers::mjls(int k, const FaultMode& mode, bool brakes) {
  const std::string& phase = walker_.phase(k);
  const std::string prefix = std::string("mjls") + (brakes ? "+brakes " : " ") + phase + " ";
  auto it = cache_.find(prefix + to_string(mode));
  if (it != cache_.end()) return on_run_times(k, it->first, it->second);
  const auto t0 = std::chrono::steady_clock::now();
  const ExperimentSpec& s = walker_.spec().step;
  const Model& m = find_model(s.model);
  const Variant& full = find_variant(m, phase);
  const int n = full.num_q;
  const std::size_t J = joints_.size();
  // Modes: 0 full, 1 + 2i free_i, 2 + 2i locked_i.
  std::vector<FaultMode> modes{FaultMode{}};
  for (const std::string& j : joints_) {
    modes.push_back({ModeKind::free, j, 0});
    modes.push_back({ModeKind::locked, j, 0});
  }
  const auto M = static_cast<Eigen::Index>(modes.size());
  MatrixXd L = MatrixXd::Zero(M, M);
  for (std::size_t i = 0; i < J; ++i) {
    const auto f = static_cast<Eigen::Index>(1 + 2 * i), l = f + 1;
    L(0, f) = L(0, l) = mjls_.fault_rate / (2.0 * static_cast<double>(J));
    if (brakes) L(f, l) = mjls_.brake_rate, L(l, f) = mjls_.release_rate;
  }
  for (Eigen::Index i = 0; i < M; ++i) L(i, i) = -(L.row(i).sum() - L(i, i));
  std::vector<std::vector<ScheduledController>> per_mode(modes.size());
  for (double t : s.schedule) {
    std::vector<JumpMode> jm;
    std::vector<LqrDesign> designs;
    std::vector<std::vector<int>> coords;  // per mode: its model's coordinates in the phase's
    for (const FaultMode& fm : modes) {
      const std::string variant = fm.kind == ModeKind::full   ? phase
                                  : fm.kind == ModeKind::free ? phase + "_free_" + fm.joint
                                                              : phase + "_locked_" + fm.joint;
      designs.push_back(design_mode(s, m, variant, walker_.gait(k), t, false, std::nullopt));
      ++designs_;
      const LqrDesign& d = designs.back();
      const Variant& v = find_variant(m, variant);
      std::vector<int> c;
      for (int a = 0; a < v.num_q; ++a)
        for (int i = 0; i < n; ++i)
          if (std::string(v.coordinate_names[a]) == full.coordinate_names[i]) c.push_back(i);
      JumpMode mode;
      mode.name = variant;
      mode.R = d.R;
      // The mode's model in the phase's state order; states it does not have (a locked joint's)
      // decay at σ, without input, weighed as in the full design.
      mode.A = -mjls_.fictitious_decay * MatrixXd::Identity(2 * n, 2 * n);
      mode.B = MatrixXd::Zero(2 * n, d.linear.B.cols());
      mode.Q = designs.front().Q;
      const int nv = v.num_q;
      auto phase_state = [&](int a) {
        return a < nv ? c[static_cast<std::size_t>(a)] : n + c[static_cast<std::size_t>(a - nv)];
      };
      for (int a = 0; a < 2 * nv; ++a) {
        for (int b = 0; b < 2 * nv; ++b) {
          mode.A(phase_state(a), phase_state(b)) = d.linear.A(a, b);
          mode.Q(phase_state(a), phase_state(b)) = d.Q(a, b);
        }
        mode.B.row(phase_state(a)) = d.linear.B.row(a);
      }
      coords.push_back(std::move(c));
      jm.push_back(std::move(mode));
    }
    CoupledCareResult cr;
    try {
      cr = solve_coupled_care(jm, L, mjls_.coupled);
    } catch (const NoSolution& e) {
      throw NoSolution("fault controllers: the MJLS gains of " + phase + " at t = " + format_number(t) +
                       " s: " + e.what());
    }
    MjlsReport rep;
    rep.phase = phase, rep.at = t, rep.brakes = brakes, rep.iterations = cr.iterations;
    for (std::size_t i = 0; i < modes.size(); ++i) {
      rep.modes.push_back(to_string(modes[i]));
      rep.max_residual = std::max(rep.max_residual, cr.residual[i]);
      const LqrDesign& d = designs[i];
      ControllerDesign c;
      c.K = cr.K[i];
      c.state_names = state_names(full);  // the phase's order, as every mode's model above
      c.input_names = d.linear.input_names;
      c.u_star = d.linear.u_star;
      c.label = to_string(modes[i]) + " MJLS";
      if (modes[i].kind == ModeKind::locked) {
        // Its gain acts on its plant's states only.
        std::vector<char> own(static_cast<std::size_t>(2 * n), 0);
        for (int a : coords[i]) own[static_cast<std::size_t>(a)] = own[static_cast<std::size_t>(n + a)] = 1;
        for (int col = 0; col < 2 * n; ++col)
          if (!own[static_cast<std::size_t>(col)]) c.K.col(col).setZero();
      }
      per_mode[i].push_back({t, std::move(c)});
    }
    reports_.push_back(std::move(rep));
  }
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (std::size_t i = 0; i < modes.size(); ++i) {
    drop_unasked_feedforward(per_mode[i]);
    cache_[prefix + to_string(modes[i])] = std::move(per_mode[i]);
  }
  it = cache_.find(prefix + to_string(FaultMode{mode.kind, mode.joint, 0}));
  if (it == cache_.end())
    throw InvalidArgument("fault controllers: " + to_string(mode) + " is not a mode of this walk's joints");
  return on_run_times(k, it->first, it->second);
}

}  // namespace bipedlqr
