// care() (SciPy's argument order), lqr() and the result they share. python/bipedlqr/__init__.py adds
// solve_continuous_are, the drop-in for scipy.linalg.solve_continuous_are that returns P.
#include <optional>
#include <string>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "cli/cli_common.h"
#include "python/bindings/bindings.h"
#include "runtime/common/error.h"
#include "runtime/riccati/care.h"
#include "runtime/riccati/lqr.h"

namespace py = pybind11;

namespace bipedlqr::python {

namespace {

using Matrix = Eigen::Ref<const Eigen::MatrixXd>;

CareOptions care_options(const std::string& method, bool balance, bool refine, bool allow_indefinite_q,
                         const std::optional<double>& axis_tolerance) {
  CareOptions o;
  o.method = parse_care_method(method, "care: method");
  o.balance = balance;
  o.refine = refine;
  o.allow_indefinite_q = allow_indefinite_q;
  if (axis_tolerance) {
    if (!(*axis_tolerance > 0) || !(*axis_tolerance < 1))
      throw InvalidArgument("care: axis_tolerance must lie in (0, 1), not " + cli::default_text(*axis_tolerance));
    o.imaginary_axis_tolerance = *axis_tolerance;
  }
  return o;
}

// The C++ function a message starts with, replaced by the Python one the user called.
std::string renamed(std::string message, const char* name) {
  for (const char* prefix : {"CareSolver::compute", "solve_care"}) {
    const std::string p = prefix;
    if (message.rfind(p, 0) == 0) return message.replace(0, p.size(), name);
  }
  return message;
}

CareResult solve(const Matrix& A, const Matrix& B, const Matrix& Q, const Matrix& R,
                 const std::optional<Eigen::MatrixXd>& N, const CareOptions& o, const char* name) {
  py::gil_scoped_release release;
  try {
    if (N) return solve_care(A, B, Q, R, *N, o);
    return solve_care(A, B, Q, R, o);
  } catch (const NoSolution& e) {
    throw NoSolution(renamed(e.what(), name));
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(renamed(e.what(), name));
  }
}

}  // namespace

void bind_riccati(py::module_& m) {
  py::class_<CareResult>(m, "CareSolution",
                         "The stabilizing solution of AᵀP + PA − (PB + N) R⁻¹ (BᵀP + Nᵀ) + Q = 0 and its "
                         "diagnostics. np.asarray(solution) is P; `K, P, E = solution` unpacks as "
                         "python-control's lqr does.")
      .def_property_readonly(
          "P", [](const CareResult& r) { return to_numpy(r.P); }, "(n, n), symmetric")
      .def_property_readonly(
          "K", [](const CareResult& r) { return to_numpy(r.K); },
          "(m, n): K = R⁻¹(BᵀP + Nᵀ); u = −Kx makes A − BK Hurwitz")
      .def_property_readonly(
          "closed_loop_eigenvalues", [](const CareResult& r) { return to_numpy(r.closed_loop_eigenvalues); },
          "(n,) complex: the eigenvalues of A − BK")
      .def_readonly("nres", &CareResult::nres, "relative residual of P (long double; runtime/riccati/care_residual.h)")
      .def_readonly("nres_direct", &CareResult::nres_direct, "nres of the direct solution before refinement")
      .def_readonly("nres_floor", &CareResult::nres_floor,
                    "the nres that rounding the exact solution to double alone would give")
      .def_readonly("accurate", &CareResult::accurate, "nres ≤ 1e-8")
      .def_property_readonly(
          "status", [](const CareResult& r) { return r.accurate ? "success" : "inaccurate"; },
          "'success', or 'inaccurate' when nres > 1e-8 (the solution is returned all the same)")
      .def_property_readonly(
          "method", [](const CareResult& r) { return std::string(to_string(r.method)); },
          "the direct method used: 'hamiltonian' or 'pencil'")
      .def_readonly("refinement_steps", &CareResult::refinement_steps, "accepted Newton–Kleinman steps")
      .def_readonly("rcond_u11", &CareResult::rcond_u11, "reciprocal condition number of U₁₁ (1-norm)")
      .def_readonly("rcond_r", &CareResult::rcond_r, "reciprocal condition number of R (1-norm)")
      .def(
          "__array__",
          [](const CareResult& r, py::object dtype) {
            py::array P = to_numpy(r.P);
            return dtype.is_none() ? P : P.attr("astype")(dtype).cast<py::array>();
          },
          py::arg("dtype") = py::none())
      .def("__iter__",
           [](const CareResult& r) {
             return py::iter(py::make_tuple(to_numpy(r.K), to_numpy(r.P), to_numpy(r.closed_loop_eigenvalues)));
           })
      .def("__repr__", [](const CareResult& r) {
        return "<bipedlqr.CareSolution n=" + std::to_string(r.P.rows()) +
               " nres=" + py::repr(py::float_(r.nres)).cast<std::string>() + " method=" + to_string(r.method) +
               (r.accurate ? "" : " INACCURATE") + ">";
      });

  m.def(
      "care",
      [](const Matrix& A, const Matrix& B, const Matrix& Q, const Matrix& R, const std::optional<Eigen::MatrixXd>& N,
         const std::string& method, bool balanced, bool refine, bool allow_indefinite_q,
         const std::optional<double>& axis_tolerance) {
        return solve(A, B, Q, R, N, care_options(method, balanced, refine, allow_indefinite_q, axis_tolerance), "care");
      },
      py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"), py::arg("N") = py::none(), py::kw_only(),
      py::arg("method") = "auto", py::arg("balanced") = true, py::arg("refine") = true,
      py::arg("allow_indefinite_q") = false, py::arg("axis_tolerance") = py::none(),
      R"(The stabilizing solution of the continuous-time algebraic Riccati equation

    AᵀP + PA − (PB + N) R⁻¹ (BᵀP + Nᵀ) + Q = 0

with SciPy's argument order (solve_continuous_are(a, b, q, r, s=N)). A (n, n), B (n, m),
Q = Qᵀ (n, n), R = Rᵀ (m, m) positive definite, N (n, m) or None. Any float64-convertible arrays
of any memory order.

method: 'auto' (the Hamiltonian unless R is ill-conditioned, then the extended pencil),
'hamiltonian' (Laub's Schur method) or 'pencil' (QZ on the extended pencil, as SciPy);
balanced: symplectic balancing (as SciPy's); refine: Newton–Kleinman refinement in long double;
allow_indefinite_q: skip the check that Q (Q − N R⁻¹ Nᵀ) is positive semidefinite (H∞-type
equations; solve_continuous_are skips it, as SciPy does); axis_tolerance: refuse when an
eigenvalue of the Hamiltonian lies within axis_tolerance·‖H‖_F of the imaginary axis (default
100 ε, as `bipedlqr care --axis-tolerance`).

Returns a CareSolution (P, K, closed_loop_eigenvalues, nres, status, ...). Raises ValueError on
wrong sizes, non-finite entries or asymmetric Q, R, and bipedlqr.NoSolution (a RuntimeError) when
no stabilizing solution exists (the message says why: not stabilizable, eigenvalues on the
imaginary axis, R not positive definite, ...).)");

  m.def(
      "lqr",
      [](const Matrix& A, const Matrix& B, const Matrix& Q, const Matrix& R, const std::optional<Eigen::MatrixXd>& N,
         const std::string& method) {
        const CareOptions o = care_options(method, true, true, false, std::nullopt);
        py::gil_scoped_release release;
        if (N) return bipedlqr::lqr(A, B, Q, R, *N, o);
        return bipedlqr::lqr(A, B, Q, R, o);
      },
      py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"), py::arg("N") = py::none(), py::kw_only(),
      py::arg("method") = "auto",
      R"(Infinite-horizon LQR of ẋ = Ax + Bu with cost ∫ xᵀQx + 2xᵀNu + uᵀRu dt.

Returns a CareSolution: K (m, n) with u = −Kx (u = K(r − x) for a reference r), P (n, n), the
closed-loop eigenvalues; `K, S, E = bipedlqr.lqr(A, B, Q, R)` unpacks as python-control's lqr.
Raises ValueError on caller errors and bipedlqr.NoSolution when no stabilizing solution exists.)");
}

}  // namespace bipedlqr::python
