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

void fill_schedule(TvlqrDesign& d, const std::string& variant) {
  d.schedule.clear();
  for (size_t k = 0; k < d.policy.K.size(); ++k)
    d.schedule.push_back(ScheduledController{
        d.times[k], ControllerDesign{d.policy.K[k], d.state_names, d.input_names, d.u_star[k] - d.policy.feedforward[k],
                                     variant + " TV-LQR @ t=" + format_number(d.times[k])}});
}

int close_cycle(std::vector<TvlqrDesign*>& designs, const std::vector<std::string>& variants,
                const std::vector<Eigen::MatrixXd>& jumps, const std::vector<Eigen::VectorXd>& offsets,
                double tolerance, int max_sweeps) {
  const size_t count = designs.size();
  if (count == 0 || variants.size() != count || jumps.size() != count || offsets.size() != count)
    throw InvalidArgument("close_cycle: one variant, jump and offset per design needed");
  for (size_t i = 0; i < count; ++i) {
    const Eigen::Index from = designs[i]->problem.num_states(), to = designs[(i + 1) % count]->problem.num_states();
    if (jumps[i].rows() != to || jumps[i].cols() != from || offsets[i].size() != to)
      throw InvalidArgument("close_cycle: the transition after design " + std::to_string(i) + " must be " +
                            std::to_string(to) + "×" + std::to_string(from));
  }
  double change = 0;
  for (int sweep = 1; sweep <= max_sweeps; ++sweep) {
    change = 0;
    // Backwards around the cycle: each design's terminal cost from the next one's cost to go.
    for (size_t r = 0; r < count; ++r) {
      const size_t i = count - 1 - r;
      TvlqrDesign& d = *designs[i];
      const TvlqrDesign& next = *designs[(i + 1) % count];
      const Eigen::MatrixXd& J = jumps[i];
      Eigen::MatrixXd P = J.transpose() * next.policy.P.front() * J;
      d.problem.P_final = 0.5 * (P + P.transpose());
      d.problem.p_final = J.transpose() * (next.policy.P.front() * offsets[i] + next.policy.p.front());
      const Eigen::MatrixXd before = d.policy.P.front();
      d.policy = solve_riccati_recursion(d.problem);
      change = std::max(change, (d.policy.P.front() - before).norm() / std::max(before.norm(), 1e-300));
    }
    if (change <= tolerance) {
      for (size_t i = 0; i < count; ++i) fill_schedule(*designs[i], variants[i]);
      return sweep;
    }
  }
  throw NoSolution("close_cycle: the periodic cost to go did not converge in " + std::to_string(max_sweeps) +
                   " sweeps (last relative change " + format_number(change, 3) + ")");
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
