// tune(), walk() and faults(): the command line's `tune`, `walk` and `faults`.
#include "python/bindings/bindings.h"

namespace py = pybind11;

namespace bipedlqr::python {

void bind_studies(py::module_&) {}

}  // namespace bipedlqr::python
