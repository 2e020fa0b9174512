// bench_gait_design: how long designing a gait takes on the default model (leines2010), one core:
//   - the default design from scratch (4 starts, degree 5, 40 samples) and a single start;
//   - one evaluation of the objective with every constraint (41 samples of inverse dynamics, the
//     stance reaction and the swing foot, and the impact map), and its evaluations per second;
//   - the central-difference gradients (2 × variables evaluations) beside one evaluation: the ratio
//     an analytic gradient would have to beat (the problem has no analytic one, see gait_problem.h);
//   - a limping gait (the left knee free, 20 samples, one start) and one of its evaluations, beside
//     the fully actuated one's.
// Median wall time of repeated runs; prints figures and ratios, asserts nothing.
//
//   bench_gait_design [--quick]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <vector>

#include "bench/bench_timing.h"
#include "runtime/gait_design/gait_design.h"
#include "runtime/gait_design/limping_gait.h"

namespace {

using namespace bipedlqr;
using namespace bipedlqr::gait_design;

using bench::median_time;

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const int repeats = quick ? 3 : 7;
  GaitDesignOptions o;
  o.model = "leines2010";
  GaitDesignResult r;
  const double design = median_time([&] { r = design_gait(o); }, repeats);
  std::printf("default design (%d starts): %.3f s, %d evaluations, %s, cost %.6g (target ≤ 10 s)\n", o.starts, design,
              r.evaluations, r.feasible ? "feasible" : "INFEASIBLE", r.margins.cost);
  GaitDesignOptions one = o;
  one.starts = 1;
  GaitDesignResult r1;
  const double single = median_time([&] { r1 = design_gait(one); }, repeats);
  std::printf("one start: %.3f s, %d evaluations, %s\n", single, r1.evaluations,
              r1.feasible ? "feasible" : "INFEASIBLE");

  const GaitProblem problem(o);
  const Eigen::VectorXd x = problem.initial_guess();
  const int evals = quick ? 200 : 2000;
  const double eval = median_time(
                          [&] {
                            for (int i = 0; i < evals; ++i) (void)problem.evaluate(x);
                          },
                          repeats) /
                      evals;
  Eigen::VectorXd g;
  Eigen::MatrixXd Ji, Je;
  const double grad = median_time([&] { problem.gradients(x, g, Ji, Je); }, repeats);
  std::printf("one evaluation (objective + %d inequalities + %d equalities, %d variables): %.1f µs, %.0f /s\n",
              problem.num_inequalities(), problem.num_equalities(), problem.num_variables(), 1e6 * eval, 1.0 / eval);
  std::printf("finite-difference gradients: %.3f ms, %.1f× one evaluation (2 × %d evaluations)\n", 1e3 * grad,
              grad / eval, problem.num_variables());
  std::printf("design time per evaluation with gradients: %.3f ms (%d evaluations)\n", 1e3 * design / r.evaluations,
              r.evaluations);

  GaitDesignOptions limp = o;
  limp.free_joint = "left_knee";
  limp.torque_limit = 60.0;
  limp.samples = 20;
  limp.starts = 1;
  GaitDesignResult rl;
  const double limping = median_time([&] { rl = design_gait(limp); }, quick ? 1 : 3);
  const LimpingGaitProblem lp(limp);
  const Eigen::VectorXd xl = lp.initial_guess();
  const double leval = median_time(
                           [&] {
                             for (int i = 0; i < evals / 10; ++i) (void)lp.evaluate(xl);
                           },
                           repeats) /
                       (evals / 10);
  std::printf(
      "limping gait, left knee free (one start, 20 samples): %.3f s, %d evaluations, %s; one evaluation "
      "(%d variables, two steps of RK4 zero dynamics) %.1f µs, %.1f× the fully actuated one's\n",
      limping, rl.evaluations, rl.feasible ? "feasible" : "INFEASIBLE", lp.num_variables(), 1e6 * leval, leval / eval);
  return 0;
}
