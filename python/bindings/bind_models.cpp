// models(), load() and a variant's generated kernels as functions of NumPy arrays. A kernel takes
// one state (1-D arrays) or a batch of them (2-D arrays, one row per sample) and writes its result
// straight into the array it returns; float64 C-contiguous inputs are read in place, anything else
// (another dtype, Fortran order, a strided view) is converted first.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "cli/cli_common.h"
#include "python/bindings/bindings.h"
#include "runtime/common/error.h"
#include "runtime/linearize/linearize.h"
#include "runtime/model/model_registry.h"

namespace py = pybind11;

namespace bipedlqr::python {

namespace {

using InputArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A complex array (or a list of complex numbers) would be cast to its real part with a mere
// warning: refused instead.
bool is_complex(const py::handle& value) {
  if (py::isinstance<py::array>(value)) return py::reinterpret_borrow<py::array>(value).dtype().kind() == 'c';
  if (PyComplex_Check(value.ptr())) return true;
  if (!py::isinstance<py::list>(value) && !py::isinstance<py::tuple>(value)) return false;
  const py::array a = py::module_::import("numpy").attr("asarray")(value);
  return a.dtype().kind() == 'c';
}

std::string shape_text(const py::array& a) {
  std::string shape = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(a.shape(d));
  return shape + (a.ndim() == 1 ? ",)" : ")");
}

// A kernel's array arguments checked against their per-sample sizes: all one sample (1-D) or all a
// batch of the same count (2-D, count × size).
struct KernelInputs {
  std::vector<InputArray> arrays;
  std::vector<py::ssize_t> sizes;
  std::optional<py::ssize_t> batch;  ///< unset: one sample
  std::vector<double> params;
};

KernelInputs kernel_inputs(const Variant& v, const std::string& kernel,
                           const std::vector<std::tuple<const char*, py::object, py::ssize_t>>& args,
                           const py::object& p) {
  KernelInputs in;
  const std::string where = std::string(v.name) + "." + kernel;
  for (const auto& [name, value, size] : args) {
    if (value.is_none()) throw InvalidArgument(where + ": " + name + " is required");
    if (is_complex(value)) throw InvalidArgument(where + ": " + name + " is complex; the kernels take real arrays");
    InputArray a;
    try {
      a = InputArray::ensure(value);
    } catch (const py::error_already_set&) {}
    if (!a) throw InvalidArgument(where + ": " + name + " is not an array of numbers");
    std::optional<py::ssize_t> count;
    if (a.ndim() == 1 && a.shape(0) == size) {
    } else if (a.ndim() == 2 && a.shape(1) == size) {
      count = a.shape(0);
    } else {
      throw InvalidArgument(where + ": " + name + " has shape " + shape_text(a) + ", not (" + std::to_string(size) +
                            ",) or (count, " + std::to_string(size) + ")");
    }
    if (in.arrays.empty())
      in.batch = count;
    else if (in.batch != count)
      throw InvalidArgument(where + ": " + name + " is " +
                            (count ? "a batch of " + std::to_string(*count) : std::string("one sample")) + " but " +
                            std::get<0>(args.front()) + " is " +
                            (in.batch ? "a batch of " + std::to_string(*in.batch) : std::string("one sample")));
    in.arrays.push_back(std::move(a));
    in.sizes.push_back(size);
  }
  if (v.num_p > 0) {
    if (p.is_none()) {
      std::string names;
      for (int i = 0; i < v.num_p; ++i) names += (i ? ", " : "") + std::string(v.param_names[i]);
      throw InvalidArgument(where + ": the variant takes " + std::to_string(v.num_p) + " parameter(s) p (" + names +
                            ")");
    }
    if (is_complex(p)) throw InvalidArgument(where + ": p is complex");
    const InputArray a = InputArray::ensure(p);
    // One parameter (a lock angle) may be given as a number.
    const bool fits = a && ((a.ndim() == 1 && a.shape(0) == v.num_p) || (a.ndim() == 0 && v.num_p == 1));
    if (!fits)
      throw InvalidArgument(where + ": p must be a 1-D array of " + std::to_string(v.num_p) + " value(s)" +
                            (v.num_p == 1 ? " or a number" : ""));
    in.params.assign(a.data(), a.data() + v.num_p);
  } else if (!p.is_none()) {
    const InputArray a = InputArray::ensure(p);
    if (!a || a.size() != 0) throw InvalidArgument(where + ": the variant takes no parameters p");
  }
  return in;
}

// Runs `kernel(inputs of sample i, params, outputs of sample i)` over the samples into new arrays
// of the per-sample shapes `shapes` (an empty shape: a scalar).
py::object run_kernel(
    const KernelInputs& in, const std::vector<std::vector<py::ssize_t>>& shapes,
    const std::function<void(const std::vector<const double*>&, const double*, const std::vector<double*>&)>& kernel) {
  const py::ssize_t count = in.batch.value_or(1);
  std::vector<py::array_t<double>> outs;
  std::vector<py::ssize_t> out_sizes;
  for (const auto& shape : shapes) {
    std::vector<py::ssize_t> full = shape;
    if (in.batch) full.insert(full.begin(), count);
    py::ssize_t size = 1;
    for (py::ssize_t d : shape) size *= d;
    outs.emplace_back(full);
    out_sizes.push_back(size);
  }
  std::vector<const double*> x(in.arrays.size());
  std::vector<double*> y(outs.size());
  const double* p = in.params.empty() ? nullptr : in.params.data();
  {
    // A batch runs without the GIL; one sample is too short for the release to pay.
    std::optional<py::gil_scoped_release> release;
    if (count > 64) release.emplace();
    for (py::ssize_t i = 0; i < count; ++i) {
      for (std::size_t k = 0; k < x.size(); ++k) x[k] = in.arrays[k].data() + i * in.sizes[k];
      for (std::size_t k = 0; k < y.size(); ++k) y[k] = outs[k].mutable_data() + i * out_sizes[k];
      kernel(x, p, y);
    }
  }
  auto result = [&](std::size_t k) -> py::object {
    if (shapes[k].empty() && !in.batch) return py::float_(*outs[k].data());
    return std::move(outs[k]);
  };
  if (outs.size() == 1) return result(0);
  py::tuple t(outs.size());
  for (std::size_t k = 0; k < outs.size(); ++k) t[k] = result(k);
  return std::move(t);
}

std::vector<std::string> names(const char* const* list, int count) {
  return count > 0 ? std::vector<std::string>(list, list + count) : std::vector<std::string>{};
}

const char* kBatchNote =
    "\n\nArrays are float64 (others are converted); give one sample as 1-D arrays or a batch as 2-D "
    "arrays, one row per sample (the result then has a leading batch axis). p: the variant's "
    "run-time parameters (Variant.param_names; locked variants: the lock angle, rad), else None.";

std::string doc(const std::string& text) { return text + kBatchNote; }

}  // namespace

void bind_models(py::module_& m) {
  py::class_<Variant>(m, "Variant",
                      "One generated variant of a model: a support phase with every joint actuated (full), one "
                      "joint passive (free) or locked at an angle (locked), and its kernels. State x = [q; qd] "
                      "in coordinate_names order (rad, rad/s); inputs u in input_names order (N·m).")
      .def_property_readonly("name", [](const Variant& v) { return std::string(v.name); })
      .def_property_readonly("phase", [](const Variant& v) { return std::string(v.phase); })
      .def_property_readonly(
          "kind", [](const Variant& v) { return std::string(to_string(v.kind)); }, "'full', 'free' or 'locked'")
      .def_readonly("num_q", &Variant::num_q)
      .def_readonly("num_u", &Variant::num_u)
      .def_readonly("num_p", &Variant::num_p)
      .def_property_readonly("coordinate_names", [](const Variant& v) { return names(v.coordinate_names, v.num_q); })
      .def_property_readonly("input_names", [](const Variant& v) { return names(v.input_names, v.num_u); })
      .def_property_readonly(
          "input_coordinates",
          [](const Variant& v) { return std::vector<int>(v.input_coordinates, v.input_coordinates + v.num_u); })
      .def_property_readonly("passive_names", [](const Variant& v) { return names(v.passive_names, v.num_passive); })
      .def_property_readonly("param_names", [](const Variant& v) { return names(v.param_names, v.num_p); })
      .def_property_readonly("point_names", [](const Variant& v) { return names(v.point_names, v.num_points); })
      .def_property_readonly("link_names", [](const Variant& v) { return names(v.link_names, v.num_links); })
      .def_property_readonly(
          "state_names", [](const Variant& v) { return bipedlqr::state_names(v); },
          "'q:<coordinate>' then 'qd:<coordinate>'")
      .def_property_readonly("operation_counts", [](const Variant& v) { return std::string(v.operation_counts); })
      .def_property_readonly(
          "touchdown_phase",
          [](const Variant& v) -> py::object {
            return v.touchdown_phase ? py::object(py::str(v.touchdown_phase)) : py::object(py::none());
          },
          "the support phase after touchdown (full and free variants), else None")
      .def(
          "mass_matrix",
          [](const Variant& v, py::object q, py::object p) {
            auto in = kernel_inputs(v, "mass_matrix", {{"q", q, v.num_q}}, p);
            return run_kernel(in, {{v.num_q, v.num_q}},
                              [&v](const auto& x, const double* pp, const auto& y) { v.mass_matrix(x[0], pp, y[0]); });
          },
          py::arg("q"), py::arg("p") = py::none(), doc("D(q): the mass matrix, (num_q, num_q), kg·m².").c_str())
      .def(
          "mass_matrix_partials",
          [](const Variant& v, py::object q, py::object p) {
            auto in = kernel_inputs(v, "mass_matrix_partials", {{"q", q, v.num_q}}, p);
            return run_kernel(in, {{v.num_q, v.num_q, v.num_q}}, [&v](const auto& x, const double* pp, const auto& y) {
              v.mass_matrix_partials(x[0], pp, y[0]);
            });
          },
          py::arg("q"), py::arg("p") = py::none(),
          doc("dD[k, i, j] = ∂D_ij/∂q_k, (num_q, num_q, num_q), kg·m²/rad.").c_str())
      .def(
          "coriolis_matrix",
          [](const Variant& v, py::object q, py::object qd, py::object p) {
            auto in = kernel_inputs(v, "coriolis_matrix", {{"q", q, v.num_q}, {"qd", qd, v.num_q}}, p);
            return run_kernel(in, {{v.num_q, v.num_q}}, [&v](const auto& x, const double* pp, const auto& y) {
              v.coriolis_matrix(x[0], x[1], pp, y[0]);
            });
          },
          py::arg("q"), py::arg("qd"), py::arg("p") = py::none(),
          doc("C(q, qd): the Coriolis and centripetal matrix (Christoffel symbols), (num_q, num_q), kg·m²/s.").c_str())
      .def(
          "gravity",
          [](const Variant& v, py::object q, py::object p) {
            auto in = kernel_inputs(v, "gravity", {{"q", q, v.num_q}}, p);
            return run_kernel(in, {{v.num_q}},
                              [&v](const auto& x, const double* pp, const auto& y) { v.gravity(x[0], pp, y[0]); });
          },
          py::arg("q"), py::arg("p") = py::none(), doc("g(q) = ∂V/∂q: gravity torques, (num_q,), N·m.").c_str())
      .def(
          "bias",
          [](const Variant& v, py::object q, py::object qd, py::object p) {
            auto in = kernel_inputs(v, "bias", {{"q", q, v.num_q}, {"qd", qd, v.num_q}}, p);
            return run_kernel(in, {{v.num_q}},
                              [&v](const auto& x, const double* pp, const auto& y) { v.bias(x[0], x[1], pp, y[0]); });
          },
          py::arg("q"), py::arg("qd"), py::arg("p") = py::none(),
          doc("b(q, qd) = C(q, qd) qd + g(q): bias torques, (num_q,), N·m.").c_str())
      .def(
          "inverse_dynamics",
          [](const Variant& v, py::object q, py::object qd, py::object qdd, py::object p) {
            auto in = kernel_inputs(v, "inverse_dynamics",
                                    {{"q", q, v.num_q}, {"qd", qd, v.num_q}, {"qdd", qdd, v.num_q}}, p);
            return run_kernel(in, {{v.num_q}}, [&v](const auto& x, const double* pp, const auto& y) {
              v.inverse_dynamics(x[0], x[1], x[2], pp, y[0]);
            });
          },
          py::arg("q"), py::arg("qd"), py::arg("qdd"), py::arg("p") = py::none(),
          doc("τ = D(q) qdd + C(q, qd) qd + g(q): torques on every coordinate, (num_q,), N·m.").c_str())
      .def(
          "forward_dynamics",
          [](const Variant& v, py::object q, py::object qd, py::object u, py::object p) {
            auto in =
                kernel_inputs(v, "forward_dynamics", {{"q", q, v.num_q}, {"qd", qd, v.num_q}, {"u", u, v.num_u}}, p);
            return run_kernel(in, {{v.num_q}}, [&v](const auto& x, const double* pp, const auto& y) {
              v.forward_dynamics(x[0], x[1], x[2], pp, y[0]);
            });
          },
          py::arg("q"), py::arg("qd"), py::arg("u"), py::arg("p") = py::none(),
          doc("qdd = D(q)⁻¹ (B u − b(q, qd)): accelerations, (num_q,), rad/s², for motor torques u (num_u,), "
              "N·m.")
              .c_str())
      .def(
          "dynamics_jacobian",
          [](const Variant& v, py::object q, py::object qd, py::object u, py::object p) {
            auto in =
                kernel_inputs(v, "dynamics_jacobian", {{"q", q, v.num_q}, {"qd", qd, v.num_q}, {"u", u, v.num_u}}, p);
            const py::ssize_t nx = 2 * v.num_q;
            return run_kernel(in, {{nx, nx}, {nx, v.num_u}}, [&v](const auto& x, const double* pp, const auto& y) {
              v.dynamics_jacobian(x[0], x[1], x[2], pp, y[0], y[1]);
            });
          },
          py::arg("q"), py::arg("qd"), py::arg("u"), py::arg("p") = py::none(),
          doc("(A, B): A = ∂f/∂x (2 num_q, 2 num_q) and B = ∂f/∂u (2 num_q, num_u) of x' = f(x, u) = [qd; qdd] at "
              "x = [q; qd], analytic (no finite differences).")
              .c_str())
      .def(
          "kinetic_energy",
          [](const Variant& v, py::object q, py::object qd, py::object p) {
            auto in = kernel_inputs(v, "kinetic_energy", {{"q", q, v.num_q}, {"qd", qd, v.num_q}}, p);
            return run_kernel(in, {{}}, [&v](const auto& x, const double* pp, const auto& y) {
              *y[0] = v.kinetic_energy(x[0], x[1], pp);
            });
          },
          py::arg("q"), py::arg("qd"), py::arg("p") = py::none(), doc("T(q, qd): kinetic energy, J.").c_str())
      .def(
          "potential_energy",
          [](const Variant& v, py::object q, py::object p) {
            auto in = kernel_inputs(v, "potential_energy", {{"q", q, v.num_q}}, p);
            return run_kernel(in, {{}}, [&v](const auto& x, const double* pp, const auto& y) {
              *y[0] = v.potential_energy(x[0], pp);
            });
          },
          py::arg("q"), py::arg("p") = py::none(),
          doc("V(q): potential energy, J (zero at the stance foot's height).").c_str())
      .def(
          "joint_positions",
          [](const Variant& v, py::object q, py::object p) {
            auto in = kernel_inputs(v, "joint_positions", {{"q", q, v.num_q}}, p);
            return run_kernel(in, {{v.num_points, 2}}, [&v](const auto& x, const double* pp, const auto& y) {
              v.joint_positions(x[0], pp, y[0]);
            });
          },
          py::arg("q"), py::arg("p") = py::none(),
          doc("Positions of point_names, (num_points, 2): x forward, y up, m; the stance foot is the origin.").c_str())
      .def(
          "link_endpoints",
          [](const Variant& v, py::object q, py::object p) {
            auto in = kernel_inputs(v, "link_endpoints", {{"q", q, v.num_q}}, p);
            return run_kernel(in, {{v.num_links, 4}}, [&v](const auto& x, const double* pp, const auto& y) {
              v.link_endpoints(x[0], pp, y[0]);
            });
          },
          py::arg("q"), py::arg("p") = py::none(),
          doc("Each link's ends in link_names order, (num_links, 4): x_top, y_top, x_bottom, y_bottom, m.").c_str())
      .def(
          "center_of_mass",
          [](const Variant& v, py::object q, py::object p) {
            auto in = kernel_inputs(v, "center_of_mass", {{"q", q, v.num_q}}, p);
            return run_kernel(
                in, {{2}}, [&v](const auto& x, const double* pp, const auto& y) { v.center_of_mass(x[0], pp, y[0]); });
          },
          py::arg("q"), py::arg("p") = py::none(), doc("The whole body's centre of mass (x, y), (2,), m.").c_str())
      .def(
          "swing_foot_jacobian",
          [](const Variant& v, py::object q, py::object p) {
            auto in = kernel_inputs(v, "swing_foot_jacobian", {{"q", q, v.num_q}}, p);
            return run_kernel(in, {{2, v.num_q}}, [&v](const auto& x, const double* pp, const auto& y) {
              v.swing_foot_jacobian(x[0], pp, y[0]);
            });
          },
          py::arg("q"), py::arg("p") = py::none(),
          doc("J_s = ∂p_swing/∂q, (2, num_q), m/rad: the swing foot's position Jacobian, the stance foot pinned.")
              .c_str())
      .def(
          "com_jacobian",
          [](const Variant& v, py::object q, py::object p) {
            auto in = kernel_inputs(v, "com_jacobian", {{"q", q, v.num_q}}, p);
            return run_kernel(in, {{2, v.num_q}},
                              [&v](const auto& x, const double* pp, const auto& y) { v.com_jacobian(x[0], pp, y[0]); });
          },
          py::arg("q"), py::arg("p") = py::none(),
          doc("J_c = ∂com/∂q, (2, num_q), m/rad, the stance foot pinned.").c_str())
      .def(
          "total_mass",
          [](const Variant& v, py::object p) {
            auto in = kernel_inputs(v, "total_mass", {}, p);
            return v.total_mass(in.params.empty() ? nullptr : in.params.data());
          },
          py::arg("p") = py::none(), "The biped's total mass, kg.")
      .def(
          "reduced_model",
          [](const Variant& v, py::object q, py::object qd, py::object p) {
            if (v.reduced_model == nullptr)
              throw InvalidArgument(std::string(v.name) + ".reduced_model: only free variants have one (this one is " +
                                    to_string(v.kind) + ")");
            auto in = kernel_inputs(v, "reduced_model", {{"q", q, v.num_q}, {"qd", qd, v.num_q}}, p);
            const py::ssize_t a = v.num_u;
            return run_kernel(in, {{a, a}, {a}, {a, a, a}, {a, a}, {a, a}},
                              [&v](const auto& x, const double* pp, const auto& y) {
                                v.reduced_model(x[0], x[1], pp, y[0], y[1], y[2], y[3], y[4]);
                              });
          },
          py::arg("q"), py::arg("qd"), py::arg("p") = py::none(),
          doc("Free variants: the reduced under-actuated model in the actuated coordinates (thesis eq. 23–25), "
              "(Dbar (num_u, num_u), bbar (num_u,), dDbar[k, i, j] = ∂Dbar_ij/∂q_a[k], dbbar_dq[i, k] = "
              "∂bbar_i/∂q_a[k], dbbar_dqd[i, k] = ∂bbar_i/∂qd_a[k]); τ_a = Dbar qdd_a + bbar.")
              .c_str())
      .def("__repr__", [](const Variant& v) {
        return "<bipedlqr.Variant " + std::string(v.name) + " (" + to_string(v.kind) +
               ", num_q=" + std::to_string(v.num_q) + ", num_u=" + std::to_string(v.num_u) + ")>";
      });

  py::class_<Model>(m, "Model",
                    "A biped model: its link table's variants (generated kernels), joints and torque limits. "
                    "Compiled into bipedlqr or loaded by bipedlqr.load(model_file=...).")
      .def_property_readonly("name", [](const Model& md) { return std::string(md.name); })
      .def_property_readonly("link_table", [](const Model& md) { return std::string(md.link_table); })
      .def_property_readonly(
          "content_hash", [](const Model& md) { return std::string(md.content_hash); },
          "FNV-1a 64 of the link table's bytes")
      .def_property_readonly(
          "variants",
          [](const Model& md) {
            std::vector<const Variant*> v;
            for (int i = 0; i < md.num_variants; ++i) v.push_back(&md.variants[i]);
            return v;
          },
          py::return_value_policy::reference, "every variant, in the registry's order")
      .def(
          "variant", [](const Model& md, const std::string& name) { return &find_variant(md, name); }, py::arg("name"),
          py::return_value_policy::reference,
          "The variant of that name ('right_ssp', 'right_ssp_free_left_knee', …); ValueError lists them.")
      .def_property_readonly("joint_names", [](const Model& md) { return names(md.joint_names, md.num_joints); })
      .def_property_readonly(
          "torque_limits", [](const Model& md) { return model_torque_limits(md); },
          "the link table's actuator torque limits by joint, N·m (joints without one are absent)")
      .def_property_readonly("trunk_link", [](const Model& md) { return std::string(md.trunk_link); })
      .def("__repr__", [](const Model& md) {
        return "<bipedlqr.Model " + std::string(md.name) + " (" + std::to_string(md.num_variants) + " variants)>";
      });

  m.def(
      "models",
      [] {
        std::vector<std::string> all;
        for (const Model* md : registered_models()) all.emplace_back(md->name);
        for (const Model* md : models())
          if (std::find(all.begin(), all.end(), md->name) == all.end()) all.emplace_back(md->name);
        return all;
      },
      "The names of the models bipedlqr.load(model=...) finds: those loaded from files so far, then the compiled "
      "ones (the default, leines2010, first among them).");
  m.def(
      "load",
      [](const std::optional<std::string>& model, const std::optional<std::string>& model_file,
         const std::optional<std::string>& model_lib) -> const Model& {
        if (int(bool(model)) + int(bool(model_file)) + int(bool(model_lib)) > 1)
          throw InvalidArgument("load: give one of model, model_file and model_lib");
        std::string name = model.value_or("leines2010");
        if (model_file) cli::check_input_file(*model_file, "--model-file");
        {
          py::gil_scoped_release release;  // a link table's first use builds its library (minutes)
          cli::resolve_model_source(name, model_file.value_or(""), model_lib.value_or(""));
        }
        return find_model(name);
      },
      py::kw_only(), py::arg("model") = py::none(), py::arg("model_file") = py::none(),
      py::arg("model_lib") = py::none(), py::return_value_policy::reference,
      "A model: a compiled one by name (default 'leines2010'), a link table (model_file: TOML, built with this "
      "build's bipedgen into a cached model library on first use, progress on stderr) or a model library "
      "(model_lib). The model then serves every function's model=<name> keyword. ValueError names the cause.");
}

}  // namespace bipedlqr::python
