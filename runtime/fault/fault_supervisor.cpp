#include "runtime/fault/fault_supervisor.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "runtime/common/enum_names.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"

namespace bipedlqr {

namespace {
constexpr EnumName<FaultStrategy> kStrategyNames[] = {{FaultStrategy::none, "none"},
                                                      {FaultStrategy::switching, "switch"},
                                                      {FaultStrategy::mjls, "mjls"},
                                                      {FaultStrategy::switching_brakes, "switch+brakes"},
                                                      {FaultStrategy::mjls_brakes, "mjls+brakes"}};

// Per coordinate of `v`: whether it belongs to the swing leg, i.e. moving it leaves the trunk's
// lower end (the hip) where it is. Without a trunk no joint counts as a swing joint.
std::vector<char> swing_joints(const Model& m, const Variant& v, const Eigen::VectorXd& q) {
  std::vector<char> swing(static_cast<std::size_t>(v.num_q), 0);
  const std::string trunk = m.trunk_link ? m.trunk_link : "";
  int t = -1;
  for (int l = 0; l < v.num_links; ++l)
    if (trunk == v.link_names[l]) t = l;
  if (t < 0) return swing;
  std::vector<double> E(4 * static_cast<std::size_t>(v.num_links)), E2(E.size());
  std::vector<double> x(q.data(), q.data() + q.size());
  v.link_endpoints(x.data(), nullptr, E.data());
  for (int i = 0; i < v.num_q; ++i) {
    std::vector<double> xp = x;
    xp[static_cast<std::size_t>(i)] += 1e-4;
    v.link_endpoints(xp.data(), nullptr, E2.data());
    const std::size_t h = 4 * static_cast<std::size_t>(t) + 2;
    swing[static_cast<std::size_t>(i)] = std::hypot(E2[h] - E[h], E2[h + 1] - E[h + 1]) < 1e-12;
  }
  return swing;
}

}  // namespace

const char* to_string(FaultStrategy s) { return enum_to_string(kStrategyNames, s); }
std::string file_stem(FaultStrategy s) {
  std::string name = to_string(s);
  std::replace(name.begin(), name.end(), '+', '-');
  return name;
}
FaultStrategy parse_fault_strategy(std::string_view name, std::string_view what) {
  return parse_enum(kStrategyNames, name, what);
}

void check_brake_options(const BrakeOptions& o, std::string_view who) {
  const std::string w(who);
  if (!(o.lock_window > 0) || !std::isfinite(o.lock_window))
    throw InvalidArgument(w + ": the brake's lock window must be finite and > 0 rad (got " +
                          format_number(o.lock_window) + ")");
  if (!(o.release_error > 0) || !std::isfinite(o.release_error))
    throw InvalidArgument(w + ": the brake's release error must be finite and > 0 rad (got " +
                          format_number(o.release_error) + ")");
  if (!(o.touchdown_guard >= 0 && o.touchdown_guard < 1))
    throw InvalidArgument(w + ": the brake's touchdown guard must lie in [0, 1) (got " +
                          format_number(o.touchdown_guard) + ")");
}

FaultSupervisor::FaultSupervisor(FaultStrategy strategy, const DetectionOptions& detection, const BrakeOptions& brakes,
                                 double bumpless_time, ModeControllers& controllers, Walker& walker,
                                 std::vector<std::string> watched)
    : strategy_(strategy),
      detection_(detection),
      brakes_(brakes),
      bumpless_(bumpless_time),
      controllers_(controllers),
      walker_(walker),
      sensor_(detection.noise_q, detection.noise_qd, detection.seed),
      decision_(detection),
      watchable_(std::move(watched)) {
  check_detection_options(detection_, "fault supervisor");
  check_brake_options(brakes_, "fault supervisor");
  if (!(bumpless_ >= 0) || !std::isfinite(bumpless_))
    throw InvalidArgument("fault supervisor: the bumpless transfer's time must be finite and ≥ 0 (got " +
                          format_number(bumpless_) + ")");
}

bool FaultSupervisor::nominal_acts(const FaultMode& m) const {
  if (strategy_ == FaultStrategy::none) return true;
  if (m.kind != ModeKind::full) return false;
  // An LQR walk's MJLS strategy runs the full mode's MJLS gain; a TV-LQR or an MPC stays itself.
  return walker_.spec().step.controller_kind != ControllerKind::lqr || !uses_mjls(strategy_);
}

std::string FaultSupervisor::controller_name(const FaultMode& m) const {
  if (nominal_acts(m)) return std::string("nominal ") + to_string(walker_.spec().step.controller_kind);
  return to_string(m) + (uses_mjls(strategy_) ? " MJLS" : " LQR");
}

const std::vector<ScheduledController>* FaultSupervisor::schedule_for(const FaultMode& m) {
  if (nominal_acts(m))
    return walker_.spec().step.controller_kind == ControllerKind::mpc ? nullptr : &controllers_.lqr(step_, FaultMode{});
  if (uses_mjls(strategy_)) return &controllers_.mjls(step_, m, uses_brakes(strategy_));
  return &controllers_.lqr(step_, m);
}

void FaultSupervisor::set_mode(const FaultMode& m, double walk_time, const std::string& cause, SupervisorAction& act) {
  mode_ = m;
  modes_.push_back({walk_time, to_string(m), cause, controller_name(m)});
  if (strategy_ == FaultStrategy::none) return;
  // A null schedule (back to the MPC) asks for nothing here: the composed supervisor hands over.
  const std::vector<ScheduledController>* s = schedule_for(m);
  if (s != schedule_) act.schedule = s, act.bumpless_time = bumpless_;
  schedule_ = s;
}

void FaultSupervisor::begin_step(int k, double start, const std::vector<TrueFault>& truth) {
  step_ = k, start_ = start, truth_ = truth;
  const Model& m = find_model(walker_.spec().step.model);
  phase_ = &find_variant(m, walker_.phase(k));
  observer_.emplace(*phase_, detection_.observer_gain);
  decision_.reset();
  swing_ = swing_joints(m, *phase_, walker_.reference_start(k).head(phase_->num_q));
  watch_mask_.assign(static_cast<std::size_t>(phase_->num_q), 0);
  for (int i = 0; i < phase_->num_q; ++i)
    watch_mask_[static_cast<std::size_t>(i)] =
        std::find(watchable_.begin(), watchable_.end(), phase_->coordinate_names[i]) != watchable_.end();
  rebrake_ = false, observing_ = false, blank_until_ = detection_.blank;
  if (braked_) {
    int j = -1;
    for (int i = 0; i < phase_->num_q; ++i)
      if (mode_.joint == phase_->coordinate_names[i]) j = i;
    if (j < 0 || swing_[static_cast<std::size_t>(j)]) {
      // Its leg lifts off: the brake lets go.
      braked_ = false;
      mode_ = {ModeKind::free, mode_.joint, 0};
      modes_.push_back({start, to_string(mode_), "lift-off", controller_name(mode_)});
    } else {
      rebrake_ = true;  // the plant starts each step with its motor state; the brake is re-applied at t = 0
    }
  }
  schedule_ = schedule_for(mode_);
}

void FaultSupervisor::discard_after(double t) {
  auto later = [t](const auto& e) { return e.time > t + 1e-12; };
  modes_.erase(std::remove_if(modes_.begin(), modes_.end(), later), modes_.end());
  detections_.erase(std::remove_if(detections_.begin(), detections_.end(), later), detections_.end());
}

SupervisorAction FaultSupervisor::sample(const SupervisorView& v) {
  const auto t0 = std::chrono::steady_clock::now();
  SupervisorAction act;
  const double t = v.time, tw = start_ + t;
  const int n = phase_->num_q;
  sensor_.measure(*v.x, y_);
  const Eigen::VectorXd& y = y_;
  if (rebrake_) act.brake = mode_.joint, rebrake_ = false;
  // The observer restarts after a blanking time from an impact or a brake's impulse.
  if (!observing_ && t >= blank_until_ - 1e-12) {
    observer_->reset(y.data());
    observer_->update(detection_.period, y.data(), v.command->data());
    decision_.reset();
    observing_ = true;
  } else if (observing_) {
    observer_->update(detection_.period, y.data(), v.command->data());
  }
  std::optional<DetectedFault> found;
  if (detection_.kind == DetectionKind::observer) {
    std::vector<char>& watched = watched_;
    watched = watch_mask_;
    for (int i = 0; i < n; ++i)
      if (declared_joint_ == phase_->coordinate_names[i]) watched[static_cast<std::size_t>(i)] = 0;
    if (!declared_joint_.empty()) std::fill(watched.begin(), watched.end(), 0);  // one fault at a time
    if (!observing_) std::fill(watched.begin(), watched.end(), 0);
    std::vector<double>& thresholds = thresholds_;
    thresholds.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
      thresholds[static_cast<std::size_t>(i)] =
          detection_.threshold +
          detection_.noise_margin * detection_.observer_gain * detection_.noise_qd * observer_->mass_row_norm(i);
    if (const auto d = decision_.update(t, observer_->residual(), y, watched, thresholds))
      found = DetectedFault{tw, phase_->coordinate_names[d->coordinate], d->kind};
  } else {
    while (truth_seen_ < truth_.size() && truth_[truth_seen_].time + detection_.delay <= tw + 1e-12) {
      const TrueFault& f = truth_[truth_seen_++];
      if (f.kind == FaultKind::repair) {
        declared_joint_.clear();
        braked_ = false;
        if (mode_.kind != ModeKind::full) set_mode(FaultMode{}, tw, "repair of " + f.joint, act);
      } else {
        found = DetectedFault{tw, f.joint, f.kind};
      }
    }
  }
  if (found) {
    detections_.push_back(*found);
    declared_joint_ = found->joint;
    int j = -1;
    for (int i = 0; i < n; ++i)
      if (found->joint == phase_->coordinate_names[i]) j = i;
    FaultMode m{found->kind == FaultKind::locked ? ModeKind::locked : ModeKind::free, found->joint, 0};
    if (m.kind == ModeKind::locked) m.lock_angle = controllers_.bucket(y[j]);
    set_mode(m, tw, "detected " + std::string(to_string(found->kind)) + ":" + found->joint, act);
  }
  // Brakes on a joint declared free.
  if (uses_brakes(strategy_) && !declared_joint_.empty() && (mode_.kind == ModeKind::free || braked_)) {
    int j = -1;
    for (int i = 0; i < n; ++i)
      if (mode_.joint == phase_->coordinate_names[i]) j = i;
    if (j >= 0) {
      const gait::Gait& g = walker_.gait(step_);
      const double tf = g.duration();
      const double ref = g.path(g.joint_index(mode_.joint)).position(std::clamp(t, 0.0, tf));
      if (!braked_ && mode_.kind == ModeKind::free && std::abs(y[j] - ref) < brakes_.lock_window &&
          (!swing_[static_cast<std::size_t>(j)] || t < (1 - brakes_.touchdown_guard) * tf)) {
        act.brake = mode_.joint;
        braked_ = true, observing_ = false, blank_until_ = t + detection_.blank;
        set_mode(FaultMode{ModeKind::locked, mode_.joint, controllers_.bucket(y[j])}, tw, "brake", act);
      } else if (braked_ && std::abs(y[j] - ref) > brakes_.release_error) {
        act.release = mode_.joint;
        braked_ = false, observing_ = false, blank_until_ = t + detection_.blank;
        set_mode(FaultMode{ModeKind::free, mode_.joint, 0}, tw, "release", act);
      }
    }
  }
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return act;
}

}  // namespace bipedlqr
