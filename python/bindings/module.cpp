// bipedlqr._core: the compiled part of the Python package bipedlqr (python/bipedlqr/__init__.py).
// C++ errors become Python exceptions carrying the C++ message: InvalidArgument → ValueError,
// NoSolution → bipedlqr.NoSolution (a RuntimeError), IoError → OSError.
#include <complex>

#include <pybind11/pybind11.h>
#include <CLI/CLI.hpp>

#include "cli/cli_common.h"
#include "python/bindings/bindings.h"
#include "runtime/common/error.h"

namespace py = pybind11;

namespace bipedlqr::python {

py::array matrix_view(const Eigen::MatrixXd& M, py::handle owner) {
  constexpr auto s = static_cast<py::ssize_t>(sizeof(double));
  py::array a(py::dtype::of<double>(), {static_cast<py::ssize_t>(M.rows()), static_cast<py::ssize_t>(M.cols())},
              {s, s * static_cast<py::ssize_t>(M.rows())}, M.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::array column_block_view(const Eigen::MatrixXd& M, Eigen::Index col, Eigen::Index cols, py::handle owner) {
  constexpr auto s = static_cast<py::ssize_t>(sizeof(double));
  py::array a(py::dtype::of<double>(), {static_cast<py::ssize_t>(M.rows()), static_cast<py::ssize_t>(cols)},
              {s, s * static_cast<py::ssize_t>(M.rows())}, M.data() + col * M.rows(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::array vector_view(const Eigen::VectorXd& v, py::handle owner) {
  py::array a(py::dtype::of<double>(), {static_cast<py::ssize_t>(v.size())}, {static_cast<py::ssize_t>(sizeof(double))},
              v.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::array to_numpy(const Eigen::MatrixXd& M) {
  py::array_t<double> a({static_cast<py::ssize_t>(M.rows()), static_cast<py::ssize_t>(M.cols())});
  auto r = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = 0; j < M.cols(); ++j) r(i, j) = M(i, j);
  return std::move(a);
}

py::array to_numpy(const Eigen::VectorXd& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return std::move(a);
}

py::array to_numpy(const Eigen::VectorXcd& v) {
  py::array_t<std::complex<double>> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return std::move(a);
}

py::object json_to_python(const std::string& json_text) { return py::module_::import("json").attr("loads")(json_text); }

void check_interrupt() {
  py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

void resolve_model(std::string& model, const std::string& model_file, const std::string& model_lib,
                   const std::string& gait_file) {
  if (!gait_file.empty()) cli::check_input_file(gait_file, "--gait");
  py::gil_scoped_release release;
  cli::resolve_model_source(model, model_file, model_lib);
}

}  // namespace bipedlqr::python

PYBIND11_MODULE(_core, m) {
  using namespace bipedlqr;
  m.doc() = "bipedlqr's compiled core; use the package bipedlqr.";
  static py::exception<NoSolution> no_solution(m, "NoSolution", PyExc_RuntimeError);
  no_solution.doc() = "No stabilizing (finite, ...) solution exists for the problem as posed; the message says why.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const NoSolution& e) {
      no_solution(e.what());
    } catch (const InvalidArgument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const IoError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const CLI::Error& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  python::bind_models(m);
  python::bind_riccati(m);
  python::bind_experiment(m);
  python::bind_studies(m);
}
