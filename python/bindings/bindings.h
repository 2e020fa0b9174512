// The parts of the bipedlqr Python module (bipedlqr._core), one per stage of the data flow, and the
// NumPy conversions they share.
#pragma once

#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <Eigen/Core>

namespace bipedlqr::python {

void bind_models(pybind11::module_& m);      ///< models(), load(), Model, Variant and its kernels
void bind_riccati(pybind11::module_& m);     ///< care(), solve_continuous_are(), lqr()
void bind_experiment(pybind11::module_& m);  ///< gait(), linearize(), design_lqr(), simulate(), sweep()
void bind_studies(pybind11::module_& m);     ///< tune(), walk(), faults()

/// A read-only NumPy view of an Eigen matrix (column-major: a Fortran-ordered array) that `owner`
/// keeps alive: no copy.
pybind11::array matrix_view(const Eigen::MatrixXd& M, pybind11::handle owner);
/// A column block of `M` (rows × cols starting at column `col`) as such a view.
pybind11::array column_block_view(const Eigen::MatrixXd& M, Eigen::Index col, Eigen::Index cols,
                                  pybind11::handle owner);
pybind11::array vector_view(const Eigen::VectorXd& v, pybind11::handle owner);
/// A copy as a new NumPy array (C-ordered for a matrix).
pybind11::array to_numpy(const Eigen::MatrixXd& M);
pybind11::array to_numpy(const Eigen::VectorXd& v);
pybind11::array to_numpy(const Eigen::VectorXcd& v);

/// A JSON document as Python objects (dict, list, float, …): the C++ side's documented JSON, read
/// back by Python's json module, so that it equals what the command line prints.
pybind11::object json_to_python(const std::string& json_text);

/// Raises KeyboardInterrupt (pybind11::error_already_set) if Ctrl-C was pressed; takes the GIL.
void check_interrupt();

/// Checks a --gait file, then loads --model-file / --model-lib as the commands do; the load (a build
/// may take minutes) runs without the GIL. Call with the GIL held.
void resolve_model(std::string& model, const std::string& model_file, const std::string& model_lib,
                   const std::string& gait_file);

}  // namespace bipedlqr::python
