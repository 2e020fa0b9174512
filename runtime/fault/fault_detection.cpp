#include "runtime/fault/fault_detection.h"

#include <cmath>

#include "runtime/common/enum_names.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"

namespace bipedlqr {

namespace {
constexpr EnumName<DetectionKind> kDetectionNames[] = {{DetectionKind::observer, "observer"},
                                                       {DetectionKind::delay, "delay"}};
}  // namespace

const char* to_string(DetectionKind kind) { return enum_to_string(kDetectionNames, kind); }

void check_detection_options(const DetectionOptions& o, std::string_view who) {
  const std::string w(who);
  auto positive = [&](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v))
      throw InvalidArgument(w + ": the detection's " + name + " must be finite and > 0 (got " + format_number(v) + ")");
  };
  auto non_negative = [&](double v, const char* name) {
    if (!(v >= 0) || !std::isfinite(v))
      throw InvalidArgument(w + ": the " + std::string(name) + " must be finite and ≥ 0 (got " + format_number(v) +
                            ")");
  };
  positive(o.period, "period");
  positive(o.observer_gain, "observer gain");
  positive(o.threshold, "threshold");
  positive(o.lock_rate, "lock rate");
  non_negative(o.delay, "detection delay");
  non_negative(o.blank, "detection's blanking time");
  non_negative(o.noise_margin, "detection's noise margin");
  non_negative(o.noise_q, "noise on q");
  non_negative(o.noise_qd, "noise on q̇");
  if (o.period > 0.1 || o.period < 1e-5)
    throw InvalidArgument(w + ": the sampling period must lie in [1e-5, 0.1] s (got " + format_number(o.period) + ")");
  if (o.dwell > 10 || o.delay > 10 || o.blank > 10)
    throw InvalidArgument(w + ": the dwell, the delay and the blanking time must be at most 10 s");
  if (o.observer_gain * o.period >= 1)
    throw InvalidArgument(w + ": the observer gain " + format_number(o.observer_gain) + " /s times the period " +
                          format_number(o.period) + " s must be below 1 (the sampled observer is unstable otherwise)");
  if (!(o.dwell >= o.period - 1e-12) || !std::isfinite(o.dwell))
    throw InvalidArgument(w + ": the dwell " + format_number(o.dwell) + " s must be at least the period " +
                          format_number(o.period) + " s");
}

void parse_detection(std::string_view text, DetectionOptions& o, std::string_view what) {
  const std::string where = std::string(what) + " '" + std::string(text) + "'";
  if (text == "observer") {
    o.kind = DetectionKind::observer;
    return;
  }
  if (text.rfind("delay:", 0) == 0) {
    const std::string d(text.substr(6));
    std::size_t used = 0;
    double v = -1;
    try {
      v = std::stod(d, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (d.empty() || used != d.size() || !std::isfinite(v) || v < 0 || v > 10)
      throw InvalidArgument(where + ": the delay must be a number of seconds in [0, 10]");
    o.kind = DetectionKind::delay, o.delay = v;
    return;
  }
  throw InvalidArgument(where + ": expected observer or delay:<s>");
}

MomentumObserver::MomentumObserver(const Variant& phase, double gain)
    : v_(phase), gain_(gain), n_(phase.num_q), p0_(n_), integral_(n_), r_(n_), p_(n_), w_(n_), w_prev_(n_) {
  const auto nn = static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_);
  D_.resize(nn), C_.resize(nn), g_.resize(static_cast<std::size_t>(n_));
  r_.setZero();
}

void MomentumObserver::momentum_and_rate(const double* x, const double* command) {
  v_.mass_matrix(x, nullptr, D_.data());
  v_.coriolis_matrix(x, x + n_, nullptr, C_.data());
  v_.gravity(x, nullptr, g_.data());
  for (int i = 0; i < n_; ++i) {
    double p = 0, ctqd = 0;
    for (int j = 0; j < n_; ++j) {
      p += D_[static_cast<std::size_t>(i * n_ + j)] * x[n_ + j];
      ctqd += C_[static_cast<std::size_t>(j * n_ + i)] * x[n_ + j];  // (Cᵀ q̇)_i
    }
    p_[i] = p;
    w_[i] = command[i] + ctqd - g_[static_cast<std::size_t>(i)];
  }
}

void MomentumObserver::reset(const double* x) {
  const std::vector<double> zero(static_cast<std::size_t>(n_), 0.0);
  momentum_and_rate(x, zero.data());
  p0_ = p_;
  integral_.setZero();
  r_.setZero();
  w_prev_.setZero();
  primed_ = false;
}

const Eigen::VectorXd& MomentumObserver::update(double h, const double* x, const double* command) {
  momentum_and_rate(x, command);
  if (!primed_) {
    // The first sample after a reset: its command starts the trapezoid.
    w_prev_ = w_, primed_ = true;
    p0_ = p_;
    return r_;
  }
  integral_ += h * (0.5 * (w_prev_ + w_) + r_);
  w_prev_ = w_;
  r_ = gain_ * (p_ - p0_ - integral_);
  return r_;
}

double MomentumObserver::mass_row_norm(int j) const {
  double s = 0;
  for (int c = 0; c < n_; ++c) s += D_[static_cast<std::size_t>(j * n_ + c)] * D_[static_cast<std::size_t>(j * n_ + c)];
  return std::sqrt(s);
}

void NoisySensor::measure(const Eigen::VectorXd& x, Eigen::VectorXd& y) {
  y = x;
  const Eigen::Index n = x.size() / 2;
  if (sq_ > 0)
    for (Eigen::Index i = 0; i < n; ++i) y[i] += sq_ * normal_(rng_);
  if (sqd_ > 0)
    for (Eigen::Index i = n; i < 2 * n; ++i) y[i] += sqd_ * normal_(rng_);
}

void ResidualDecision::reset() {
  std::fill(count_.begin(), count_.end(), 0);
  std::fill(rate_max_.begin(), rate_max_.end(), 0.0);
}

std::optional<FaultDeclaration> ResidualDecision::update(double time, const Eigen::VectorXd& r,
                                                         const Eigen::VectorXd& x, const std::vector<char>& watched,
                                                         const std::vector<double>& thresholds) {
  const auto n = static_cast<std::size_t>(r.size());
  if (count_.size() != n) count_.assign(n, 0), rate_max_.assign(n, 0.0);
  const long needed = std::max(1L, std::lround(o_.dwell / o_.period));  // ≤ 10⁶: the options' bounds
  std::optional<FaultDeclaration> out;
  double largest = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    if (!watched[j] || !(std::abs(r[jj]) > thresholds[j])) {
      count_[j] = 0, rate_max_[j] = 0;
      continue;
    }
    ++count_[j];
    rate_max_[j] = std::max(rate_max_[j], std::abs(x[static_cast<Eigen::Index>(n) + jj]));
    if (count_[j] >= needed && std::abs(r[jj]) > largest) {
      largest = std::abs(r[jj]);
      FaultDeclaration d;
      d.coordinate = static_cast<int>(j);
      d.time = time;
      d.kind = rate_max_[j] < o_.lock_rate ? FaultKind::locked : FaultKind::free;
      out = d;
    }
  }
  return out;
}

}  // namespace bipedlqr
