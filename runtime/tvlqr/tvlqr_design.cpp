#include "runtime/tvlqr/tvlqr_design.h"

#include <chrono>
#include <cmath>
#include <string>
#include <utility>

#include "runtime/common/enum_names.h"
#include "runtime/common/error.h"
#include "runtime/common/format.h"
#include "runtime/linearize/linearize.h"
#include "runtime/tvlqr/discretize.h"

namespace bipedlqr::tvlqr {
namespace {

constexpr EnumName<TerminalWeight> kTerminalNames[] = {{TerminalWeight::dare, "dare"}, {TerminalWeight::zero, "zero"}};

}  // namespace

const char* to_string(TerminalWeight terminal) { return enum_to_string(kTerminalNames, terminal); }
TerminalWeight parse_terminal_weight(const std::string& name, const std::string& what) {
  return parse_enum(kTerminalNames, name, what);
}

long periods_in(double duration, double h, const std::string& caller) {
  if (!(h > 0) || !std::isfinite(h))
    throw InvalidArgument(caller + ": the control period must be finite and positive (got " + format_number(h) + " s)");
  if (!(duration > 0) || !std::isfinite(duration))
    throw InvalidArgument(caller + ": the horizon must be finite and positive (got " + format_number(duration) + " s)");
  const double ratio = duration / h;
  const double count = std::round(ratio);
  if (ratio > static_cast<double>(kMaxKnots) + 0.5)
    throw InvalidArgument(caller + ": the control period " + format_number(h) + " s gives " + format_number(ratio, 3) +
                          " knots over " + format_number(duration) + " s, more than " + std::to_string(kMaxKnots) +
                          " (each holds its discrete model, gain and cost to go: about 20 kB)");
  if (!(count >= 1) || std::abs(ratio - count) > 1e-9 * count)
    throw InvalidArgument(caller + ": the control period " + format_number(h) + " s does not divide the horizon " +
                          format_number(duration) + " s");
  return static_cast<long>(count);
}

TvlqrDesign design_tvlqr(const Model& model, const std::string& variant, const gait::Reference& reference,
                         const TvlqrOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const std::string fn = "design_tvlqr";
  const Variant& v = find_variant(model, variant);
  if (o.weights.linearization.torque == OperatingTorque::thesis)
    throw InvalidArgument(fn +
                          ": the thesis operating torque exists only at the step instants kΔ; a control period"
                          " needs the torque at every knot (use inverse-dynamics, gravity or zero)");
  if (o.weights.reduced)
    throw InvalidArgument(fn + ": the reduced model is not supported (design on the full variant)");
  const gait::Gait& g = reference.gait();
  const double horizon = o.horizon.value_or(g.duration());
  if (!(horizon > 0) || !std::isfinite(horizon) || horizon > g.duration() * (1 + 1e-12))
    throw InvalidArgument(fn + ": the horizon must lie in (0, " + format_number(g.duration()) +
                          "] s, the gait's duration (got " + format_number(horizon) + " s)");
  const long N = periods_in(horizon, o.period, fn);
  const double h = horizon / static_cast<double>(N);

  // The variant's coordinates in the reference's joint order.
  std::vector<int> joint(static_cast<size_t>(v.num_q));
  for (int i = 0; i < v.num_q; ++i) {
    joint[static_cast<size_t>(i)] = g.joint_index(v.coordinate_names[i]);
  }
  const int nq = v.num_q, nx = 2 * nq;
  Eigen::VectorXd r(2 * reference.num_joints());
  auto state_at = [&](double t) {
    reference.evaluate(t, r);
    Eigen::VectorXd x(nx);
    for (int i = 0; i < nq; ++i) {
      x(i) = r(joint[static_cast<size_t>(i)]);
      x(nq + i) = r(reference.num_joints() + joint[static_cast<size_t>(i)]);
    }
    return x;
  };

  TvlqrDesign d;
  d.times.resize(static_cast<size_t>(N + 1));
  for (long k = 0; k <= N; ++k) d.times[static_cast<size_t>(k)] = static_cast<double>(k) * h;
  d.times.back() = horizon;
  for (long k = 0; k <= N; ++k) d.x_star.push_back(state_at(d.times[static_cast<size_t>(k)]));
  Eigen::VectorXd qdd(nq);
  LinearModel last;
  for (long k = 0; k < N; ++k) {
    const auto ku = static_cast<size_t>(k);
    const OperatingPoint op = operating_point(v, g, d.times[ku], o.weights.linearization);
    Eigen::VectorXd u(v.num_u);
    for (int j = 0; j < v.num_u; ++j) u(j) = op.tau(v.input_coordinates[j]);
    const Eigen::VectorXd& x = d.x_star[ku];
    LinearModel lm = linearize(v, x, u, op.params);
    v.forward_dynamics(x.data(), x.data() + nq, u.data(), op.params.empty() ? nullptr : op.params.data(), qdd.data());
    Eigen::VectorXd f0(nx);
    f0 << x.tail(nq), qdd;
    const DiscreteAffine da = discretize(lm.A, lm.B, f0, h);
    DiscreteStage st{da.Ad, da.Bd, x + da.d - d.x_star[ku + 1]};
    d.defect.push_back(st.c.lpNorm<Eigen::Infinity>());
    d.problem.stages.push_back(std::move(st));
    d.u_star.push_back(u);
    if (k == 0) {
      d.state_names = lm.state_names;
      d.input_names = lm.input_names;
      auto w = lqr_weights(lm, o.weights);
      d.problem.Q = w.Q * h;
      d.problem.R = w.R * h;
    }
  }
  const DiscreteStage& final_stage = d.problem.stages.back();
  if (o.terminal == TerminalWeight::dare) {
    try {
      d.terminal = solve_dare(final_stage.A, final_stage.B, d.problem.Q, d.problem.R, o.dare);
    } catch (const NoSolution& e) {
      throw NoSolution(fn + ": the terminal weight, the DARE of the last knot's model: " + e.what() +
                       " (--terminal zero designs without it)");
    }
    d.problem.P_final = d.terminal->P;
  } else {
    d.problem.P_final = Eigen::MatrixXd::Zero(nx, nx);
  }
  d.policy = solve_riccati_recursion(d.problem);
  for (long k = 0; k < N; ++k) {
    const auto ku = static_cast<size_t>(k);
    d.schedule.push_back(ScheduledController{
        d.times[ku],
        ControllerDesign{d.policy.K[ku], d.state_names, d.input_names, d.u_star[ku] - d.policy.feedforward[ku],
                         variant + " TV-LQR @ t=" + format_number(d.times[ku])}});
  }
  d.design_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return d;
}

}  // namespace bipedlqr::tvlqr
