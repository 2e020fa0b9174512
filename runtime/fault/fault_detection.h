// Model-based fault detection from the generated kernels: a generalized-momentum observer (De Luca
// & Mattone, "Actuator failure detection and isolation using generalized momenta", ICRA 2003) on
// the sampled, noisy state, and the decision rule that declares and classifies a fault.
//
// The observer needs no acceleration: with p = D(q)q̇ and Ḋ = C + Cᵀ (C the Christoffel matrix),
// ṗ = τ + Cᵀq̇ − g, so the residual r = K_O (p − p(0) − ∫(τ_cmd + Cᵀq̇ − g + r) dt) obeys
// ṙ = K_O (τ − τ_cmd − r): a first-order filter, time constant 1/K_O, of the torque the plant did not
// get. In generalized coordinates a failed joint shows only in its own component: a free joint's
// r_j → −u_j (its command is lost), a locked one's r_j → λ − u_j (the lock's torque less the
// command). The integral is the trapezoidal rule over the samples (r from the previous sample).
#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "runtime/model/model_registry.h"
#include "runtime/simulate/simulate.h"

namespace bipedlqr {

enum class DetectionKind {
  observer,  ///< the momentum observer's residual against a threshold for a dwell time
  delay,     ///< told the true fault a fixed delay after it happens (studies that skip detection)
};
/// "observer", "delay".
const char* to_string(DetectionKind kind);

struct DetectionOptions {
  DetectionKind kind = DetectionKind::observer;
  double delay = 0.02;        ///< s, DetectionKind::delay: from the fault to its declaration, in [0, 10]
  double period = 1e-3;       ///< s, the sensors' and the supervisor's sampling period, in [1e-5, 0.1]
  double observer_gain = 20;  ///< K_O, 1/s, > 0 (K_O·period < 1)
  /// N·m: |r_j| above threshold + noise_margin·σ_r,j counts towards a fault on joint j, > 0. σ_r,j =
  /// K_O·noise_qd·‖D_j‖₂ is the residual's noise that the velocity noise makes through the momentum
  /// p = D q̇ (the position noise's, through D, C and g, is two orders smaller here: measured).
  double threshold = 2;
  double noise_margin = 5;  ///< ≥ 0
  double dwell = 0.02;      ///< s: for this long without a break, in [period, 10]
  double lock_rate = 0.05;  ///< rad/s: measured |q̇_j| below it all through the dwell classifies "locked", > 0
  /// s: after an impact (a step's start) and after a brake's lock or release the observer restarts
  /// this long later (the post-impact transient's torques change faster than the samples resolve), ≥ 0
  double blank = 0.05;
  double noise_q = 0;      ///< rad, the standard deviation of the Gaussian noise on every q, ≥ 0
  double noise_qd = 0;     ///< rad/s, on every q̇, ≥ 0
  std::uint64_t seed = 1;  ///< the noise's seed
};
/// Throws InvalidArgument (starting with `who`) for values outside the ranges above.
void check_detection_options(const DetectionOptions& options, std::string_view who);
/// Parses "delay:<s>" into kind delay with that delay, "observer" into kind observer; throws
/// InvalidArgument naming `what`.
void parse_detection(std::string_view text, DetectionOptions& options, std::string_view what = "--detect");

/// The generalized-momentum observer of one support phase (its full variant's coordinates).
class MomentumObserver {
 public:
  MomentumObserver(const Variant& phase, double gain);
  /// Starts afresh at state x = [q; q̇] (after an impact, a brake's impulse): r = 0.
  void reset(const double* x);
  /// One sample `h` s after the previous one: the state and the torque commanded on every
  /// coordinate (N·m; zero where no motor drives it). Returns r (N·m, per coordinate).
  const Eigen::VectorXd& update(double h, const double* x, const double* command);
  const Eigen::VectorXd& residual() const { return r_; }
  /// ‖D_j‖₂ of row j of the mass matrix at the last sample, kg·m².
  double mass_row_norm(int j) const;

 private:
  void momentum_and_rate(const double* x, const double* command);  // p_, w_ = τ + Cᵀq̇ − g
  const Variant& v_;
  double gain_;
  int n_;
  Eigen::VectorXd p0_, integral_, r_, p_, w_, w_prev_;
  bool primed_ = false;
  std::vector<double> D_, C_, g_;
};

/// The sensors: the plant's state plus seeded Gaussian noise.
class NoisySensor {
 public:
  NoisySensor(double noise_q, double noise_qd, std::uint64_t seed) : sq_(noise_q), sqd_(noise_qd), rng_(seed) {}
  /// x (2n) as measured, into y (resized).
  void measure(const Eigen::VectorXd& x, Eigen::VectorXd& y);

 private:
  double sq_, sqd_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

/// A declared fault: the coordinate (in the phase's order), its kind and the time.
struct FaultDeclaration {
  int coordinate = -1;
  FaultKind kind = FaultKind::free;
  double time = 0;
};

/// The decision rule on the observer's residual: a coordinate whose |r_j| stays above the
/// threshold for the dwell is declared, "locked" when its measured |q̇_j| stayed below lock_rate
/// all through the dwell, else "free". Coordinates can be masked (a braked joint's lock torque is the
/// supervisor's own doing).
class ResidualDecision {
 public:
  explicit ResidualDecision(const DetectionOptions& options) : o_(options) {}
  void reset();
  /// One sample at `time`; `watched[j]` false skips coordinate j. The first coordinate to complete
  /// its dwell is declared (the largest residual among those completing together).
  std::optional<FaultDeclaration> update(double time, const Eigen::VectorXd& residual,
                                         const Eigen::VectorXd& x_measured, const std::vector<char>& watched,
                                         const std::vector<double>& thresholds);

 private:
  DetectionOptions o_;
  std::vector<long> count_;
  std::vector<double> rate_max_;
};

}  // namespace bipedlqr
