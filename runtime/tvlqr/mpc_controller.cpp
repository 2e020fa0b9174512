#include "runtime/tvlqr/mpc_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "runtime/common/error.h"
#include "runtime/common/format.h"

namespace bipedlqr::tvlqr {

double MpcStats::iterations_per_constrained_solve() const {
  const long ipm = solves - unconstrained_solves;
  return ipm > 0 ? static_cast<double>(iterations) / static_cast<double>(ipm) : 0.0;
}

MpcStats& MpcStats::operator+=(const MpcStats& o) {
  solves += o.solves;
  unconstrained_solves += o.unconstrained_solves;
  active_set_solves += o.active_set_solves;
  iterations += o.iterations;
  max_iterations = std::max(max_iterations, o.max_iterations);
  unconverged += o.unconverged;
  max_stationarity = std::max(max_stationarity, o.max_stationarity);
  max_complementarity = std::max(max_complementarity, o.max_complementarity);
  max_abs_command = std::max(max_abs_command, o.max_abs_command);
  solve_time_s += o.solve_time_s;
  max_solve_time_s = std::max(max_solve_time_s, o.max_solve_time_s);
  control_steps += o.control_steps;
  return *this;
}

MpcController::MpcController(const TvlqrDesign& d, const MpcOptions& o) : design_(d), options_(o) {
  if (d.times.size() < 2) throw InvalidArgument("MpcController: the design has no knots");
  period_ = d.times[1] - d.times[0];
  auto knots = [&](double seconds, const char* what) {
    const double ratio = seconds / period_;
    const double count = std::round(ratio);
    if (!(seconds > 0) || !std::isfinite(seconds) || count < 1 || std::abs(ratio - count) > 1e-9 * count)
      throw InvalidArgument(std::string("MpcController: the ") + what + " " + format_number(seconds) +
                            " s is not a positive whole number of control periods (" + format_number(period_) + " s)");
    // More periods than a design has knots would overflow nothing the MPC can use: the horizon shrinks
    // to the design's end anyway, and a longer one only costs.
    if (count > static_cast<double>(kMaxKnots))
      throw InvalidArgument(std::string("MpcController: the ") + what + " " + format_number(seconds) +
                            " s is more than " + std::to_string(kMaxKnots) + " control periods (" +
                            format_number(period_) + " s)");
    return static_cast<long>(count);
  };
  horizon_knots_ = knots(o.horizon, "horizon");
  if (o.resolve_period) resolve_every_ = knots(*o.resolve_period, "re-solve period");
  if (o.resolve_period && resolve_every_ > horizon_knots_)
    throw InvalidArgument("MpcController: the re-solve period " + format_number(*o.resolve_period) +
                          " s is longer than the horizon " + format_number(o.horizon) + " s");
  if (o.torque_limit && !(*o.torque_limit > 0 && std::isfinite(*o.torque_limit)))
    throw InvalidArgument("MpcController: the torque limit must be finite and > 0 (got " +
                          format_number(*o.torque_limit) + " N·m): |u| ≤ it is an empty box otherwise");
}

// The design's policy over the window is the window problem's unconstrained solution (its terminal
// cost is the design's cost to go, so the recursion over the window repeats the design's); rolled
// out from δx_0 it costs O(H(n² + nm)), against the interior point's several factorizations.
bool MpcController::unconstrained_fits(long knot, long H, const Eigen::VectorXd& dx0) {
  const Eigen::Index m = design_.problem.num_inputs();
  const double limit = *options_.torque_limit;
  plan_.resize(H * m);
  Eigen::VectorXd dx = dx0;
  for (long k = 0; k < H; ++k) {
    const auto kk = static_cast<size_t>(knot + k);
    auto du = plan_.segment(k * m, m);
    du.noalias() = -design_.policy.K[kk] * dx;
    du -= design_.policy.feedforward[kk];
    if (((design_.u_star[kk] + du).cwiseAbs().array() > limit).any()) return false;
    const DiscreteStage& st = design_.problem.stages[kk];
    Eigen::VectorXd next = st.c;
    next.noalias() += st.A * dx;
    next.noalias() += st.B * du;
    dx.swap(next);
  }
  return true;
}

void MpcController::solve_at(long knot, const Eigen::VectorXd& x) {
  const auto start = std::chrono::steady_clock::now();
  auto finish = [&] {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    stats_.solve_time_s += t;
    stats_.max_solve_time_s = std::max(stats_.max_solve_time_s, t);
  };
  const auto N = static_cast<long>(design_.problem.stages.size());
  const long H = std::min(horizon_knots_, N - knot);
  const Eigen::Index n = design_.problem.num_states(), m = design_.problem.num_inputs();
  const Eigen::VectorXd dx0 = x - design_.x_star[static_cast<size_t>(knot)];
  if (options_.torque_limit) {
    const Eigen::VectorXd last_plan = plan_;
    if (unconstrained_fits(knot, H, dx0)) {
      ++stats_.solves;
      ++stats_.unconstrained_solves;
      solved_at_ = knot;
      finish();
      return;
    }
    plan_ = last_plan;  // the warm start below shifts it
  }
  TrackingProblem window;
  window.Q = design_.problem.Q;
  window.R = design_.problem.R;
  window.stages.assign(design_.problem.stages.begin() + knot, design_.problem.stages.begin() + knot + H);
  window.P_final = design_.policy.P[static_cast<size_t>(knot + H)];
  const Eigen::VectorXd& p_final = design_.policy.p[static_cast<size_t>(knot + H)];
  Eigen::VectorXd lower(H * m), upper(H * m);
  const double limit = options_.torque_limit.value_or(0);
  for (long k = 0; k < H; ++k) {
    const Eigen::VectorXd& us = design_.u_star[static_cast<size_t>(knot + k)];
    lower.segment(k * m, m) = (-limit - us.array()).matrix();
    upper.segment(k * m, m) = (limit - us.array()).matrix();
  }
  // Warm start: the last plan shifted to this knot, its last input repeated.
  Eigen::VectorXd warm;
  const Eigen::VectorXd* warm_ptr = nullptr;
  if (solved_at_ >= 0) {
    warm = Eigen::VectorXd::Zero(H * m);
    const long shift = knot - solved_at_, old = plan_.size() / m;
    for (long k = 0; k < H; ++k) warm.segment(k * m, m) = plan_.segment(std::min(k + shift, old - 1) * m, m);
    warm_ptr = &warm;
  }
  ++stats_.solves;
  solved_at_ = knot;
  if (!options_.torque_limit) {
    // No box: the plain tracking problem, one KKT solve.
    auto& kkt = unconstrained_[H];
    if (!kkt) kkt = std::make_unique<KktSolver>(H, n, m);
    kkt->factorize(window);
    Eigen::VectorXd dx;
    kkt->solve(dx0, nullptr, &p_final, plan_, dx, nullptr);
    ++stats_.iterations;
    stats_.max_iterations = std::max(stats_.max_iterations, 1);
    stats_.max_stationarity = std::max(stats_.max_stationarity, kkt->relative_residual());
    finish();
    return;
  }
  auto& solver = solvers_[H];
  if (!solver) solver = std::make_unique<BoxQpSolver>(H, n, m, options_.qp);
  const BoxQpResult& r = solver->solve(window, dx0, lower, upper, &p_final, warm_ptr);
  plan_ = r.du;
  stats_.iterations += r.iterations + r.active_set_iterations;
  stats_.max_iterations = std::max(stats_.max_iterations, r.iterations + r.active_set_iterations);
  if (r.active_set) ++stats_.active_set_solves;
  if (!r.converged) ++stats_.unconverged;
  stats_.max_stationarity = std::max(stats_.max_stationarity, r.stationarity);
  stats_.max_complementarity = std::max(stats_.max_complementarity, r.complementarity);
  finish();
}

const std::vector<ScheduledController>& MpcController::hold(long knot) {
  const Eigen::Index n = design_.problem.num_states(), m = design_.problem.num_inputs();
  const Eigen::VectorXd u = design_.u_star[static_cast<size_t>(knot)] + plan_.segment((knot - solved_at_) * m, m);
  stats_.max_abs_command = std::max(stats_.max_abs_command, u.cwiseAbs().maxCoeff());
  ++stats_.control_steps;
  schedules_.push_back({ScheduledController{
      0.0, ControllerDesign{Eigen::MatrixXd::Zero(m, n), design_.state_names, design_.input_names, u,
                            "MPC @ t=" + format_number(design_.times[static_cast<size_t>(knot)])}}});
  return schedules_.back();
}

const std::vector<ScheduledController>& MpcController::initial_schedule(const Eigen::VectorXd& x0) {
  solve_at(0, x0);
  return hold(0);
}

SupervisorAction MpcController::sample(const SupervisorView& view) {
  SupervisorAction act;
  const auto N = static_cast<long>(design_.problem.stages.size());
  const long knot = std::lround(view.time / period_);
  if (knot == 0 || knot >= N || std::abs(view.time - static_cast<double>(knot) * period_) > 1e-9 * period_)
    return act;  // t = 0 is the initial schedule's; past the last knot the last input is held
  // No plan yet (a step that began with another controller in charge: a fault walk hands the run
  // back after a repair), a plan run out, or its re-solve time: solve.
  const long planned = solved_at_ < 0 ? 0 : static_cast<long>(plan_.size() / design_.problem.num_inputs());
  if (solved_at_ < 0 || knot - solved_at_ >= std::min(resolve_every_, planned)) solve_at(knot, *view.x);
  act.schedule = &hold(knot);
  return act;
}

}  // namespace bipedlqr::tvlqr
