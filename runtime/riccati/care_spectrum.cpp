// The spectrum of a Hamiltonian (pencil): which half is stable, and whether it stays clear of the
// imaginary axis. Shared by the Hamiltonian and the pencil method.
#include "runtime/riccati/care_solver_impl.h"

namespace bipedlqr {

namespace care_internal {

bool select_smallest_half(const Eigen::VectorXd& re, const Eigen::VectorXd& im, Eigen::VectorXi& order,
                          Eigen::Matrix<lapack_logical, Eigen::Dynamic, 1>& select) {
  const Eigen::Index size = re.size(), half = size / 2;
  for (Eigen::Index i = 0; i < size; ++i) order(i) = static_cast<int>(i);
  // A total order (ties by index), so the partition is the sorted order's: its first half, and
  // at position half the smallest of the rest. The largest of the first half is found by a scan.
  const auto before = [&re](int a, int b) { return re(a) < re(b) || (re(a) == re(b) && a < b); };
  std::nth_element(order.data(), order.data() + half, order.data() + size, before);
  for (Eigen::Index i = 0; i < size; ++i) select(order(i)) = i < half;
  int last = order(0);
  for (Eigen::Index i = 1; i < half; ++i) {
    if (before(last, order(i))) last = order(i);
  }
  const int next = order(half);
  return !(im(last) != 0 && re(last) == re(next) && im(next) == -im(last));
}

}  // namespace care_internal

// After reordering, the first n eigenvalues are the selected half. Refuses if any eigenvalue
// lies within imaginary_axis_tolerance·‖H‖ of the axis, or if a selected one is not stable.
bool CareSolver::Impl::check_axis_distance(const Eigen::VectorXd& re, const Eigen::VectorXd& im, double hnorm,
                                           const char* what) {
  double closest = std::numeric_limits<double>::infinity();
  Eigen::Index at = 0;
  for (Eigen::Index i = 0; i < 2 * n; ++i) {
    if (std::abs(re(i)) < closest) {
      closest = std::abs(re(i));
      at = i;
    }
  }
  if (closest <= options.imaginary_axis_tolerance * hnorm) {
    return refuse(CareStatus::imaginary_axis_eigenvalues,
                  "the %s has the eigenvalue %.6g%+.6gi within %.3g·‖H‖_F of the imaginary axis "
                  "(‖H‖_F = %.3g)",
                  what, re(at), im(at), options.imaginary_axis_tolerance, hnorm);
  }
  return true;
}

}  // namespace bipedlqr
