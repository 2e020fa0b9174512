// gait(), linearize(), design_lqr(), simulate() and sweep(): the command line's `gait`,
// `linearize`, `lqr`, `simulate` and `sweep` with its options as keywords (keyword_arguments.h), each
// returning an object whose arrays are NumPy views of the C++ result (no copy) and whose `json` is
// the document the command prints with --json.
#include <memory>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "cli/design_args.h"
#include "cli/experiment.h"
#include "python/bindings/bindings.h"
#include "python/bindings/keyword_arguments.h"
#include "runtime/common/error.h"
#include "runtime/experiment/experiment.h"

namespace py = pybind11;

namespace bipedlqr::python {

namespace {

struct GaitResult {
  std::string model, phase;
  gait::GaitSamples samples;
};

struct LinearResult {
  cli::DesignArgs args;
  cli::DesignInputs inputs;
  LinearModel linear;
};

struct DesignResult {
  cli::DesignArgs args;
  cli::DesignInputs inputs;
  cli::LqrRun run;
};

struct Simulation {
  ExperimentResult result;
};

ExperimentResult run_simulation(cli::ExperimentArgs& a) {
  resolve_model(a.model, a.model_file, a.model_lib, a.gait_file);
  py::gil_scoped_release release;
  return run_experiment(cli::make_spec(a));
}

py::object simulation_json(const ExperimentResult& r) { return json_to_python(cli::summary_json(r).dump()); }

}  // namespace

void bind_experiment(py::module_& m) {
  // gait
  py::class_<GaitResult>(m, "Gait", "A support phase's gait sampled every Δ (thesis Table 6).")
      .def_readonly("model", &GaitResult::model)
      .def_readonly("phase", &GaitResult::phase)
      .def_property_readonly("joint_names", [](const GaitResult& g) { return g.samples.joint_names; })
      .def_property_readonly(
          "ssp", [](const GaitResult& g) { return g.samples.grid.duration; }, "t_f, s")
      .def_property_readonly(
          "step", [](const GaitResult& g) { return g.samples.grid.step; }, "Δ, s")
      .def_property_readonly(
          "times", [](py::object self) { return vector_view(self.cast<const GaitResult&>().samples.times, self); },
          "(N + 1,) s")
      .def_property_readonly(
          "position",
          [](py::object self) { return matrix_view(self.cast<const GaitResult&>().samples.position, self); },
          "(N + 1, num_joints) rad")
      .def_property_readonly(
          "velocity_backward",
          [](py::object self) { return matrix_view(self.cast<const GaitResult&>().samples.backward_velocity, self); },
          "(N + 1, num_joints) rad/s: backward differences of the positions (zero at t = 0, as the thesis "
          "tabulates them)")
      .def_property_readonly(
          "velocity",
          [](py::object self) { return matrix_view(self.cast<const GaitResult&>().samples.analytic_velocity, self); },
          "(N + 1, num_joints) rad/s: the gait polynomial's")
      .def_property_readonly(
          "acceleration",
          [](py::object self) {
            return matrix_view(self.cast<const GaitResult&>().samples.analytic_acceleration, self);
          },
          "(N + 1, num_joints) rad/s²: the gait polynomial's")
      .def_property_readonly(
          "json",
          [](const GaitResult& g) { return json_to_python(cli::gait_json(g.model, g.phase, g.samples).dump()); },
          "what `bipedlqr gait --json` prints");
  {
    const auto add = [](CLI::App& app, cli::DesignArgs& a) {
      static std::string phase = "right";
      cli::add_gait_options(&app, a, phase);
    };
    m.def(
        "gait",
        [](py::kwargs kwargs) {
          OptionSet o;
          cli::DesignArgs a;
          std::string phase = "right";
          cli::add_gait_options(&o.app, a, phase);
          parse_keywords(o.app, kwargs, "gait");
          resolve_model(a.model, a.model_file, a.model_lib, a.gait_file);
          GaitResult g{a.model, phase + "_ssp", cli::sample_design_gait(a, phase)};
          return g;
        },
        help_of<cli::DesignArgs>("gait(**keywords) -> Gait: the sampled gait of a support phase.", "gait", add)
            .c_str());
  }

  // linearize
  py::class_<LinearResult>(m, "LinearModel",
                           "x' ≈ A (x − x*) + B (u − u*) about the gait at time `at`: x = [q; qd] (rad, rad/s) in "
                           "state_names order, u the motor torques of input_names (N·m).")
      .def_property_readonly(
          "A", [](py::object self) { return matrix_view(self.cast<const LinearResult&>().linear.A, self); },
          "(num_x, num_x)")
      .def_property_readonly(
          "B", [](py::object self) { return matrix_view(self.cast<const LinearResult&>().linear.B, self); },
          "(num_x, num_u)")
      .def_property_readonly(
          "x_star", [](py::object self) { return vector_view(self.cast<const LinearResult&>().linear.x_star, self); })
      .def_property_readonly(
          "u_star", [](py::object self) { return vector_view(self.cast<const LinearResult&>().linear.u_star, self); },
          "N·m")
      .def_property_readonly("state_names", [](const LinearResult& l) { return l.linear.state_names; })
      .def_property_readonly("input_names", [](const LinearResult& l) { return l.linear.input_names; })
      .def_property_readonly(
          "at", [](const LinearResult& l) { return l.inputs.at; }, "s")
      .def_property_readonly(
          "json",
          [](const LinearResult& l) { return json_to_python(cli::linearize_json(l.args, l.inputs, l.linear).dump()); },
          "what `bipedlqr linearize --json` prints");
  m.def(
      "linearize",
      [](py::kwargs kwargs) {
        OptionSet o;
        cli::DesignArgs a;
        cli::add_design_options(&o.app, a);
        parse_keywords(o.app, kwargs, "linearize");
        resolve_model(a.model, a.model_file, a.model_lib, a.gait_file);
        py::gil_scoped_release release;
        const cli::DesignInputs d = cli::resolve_design(a);
        const gait::Gait g(d.gait, d.ssp);
        LinearModel lm = cli::linearize_design(a, d, g);
        return LinearResult{a, d, std::move(lm)};
      },
      help_of<cli::DesignArgs>("linearize(**keywords) -> LinearModel: A = ∂f/∂x, B = ∂f/∂u of a variant about "
                               "its gait at time `at` (analytic Jacobians).",
                               "linearize", [](CLI::App& app, cli::DesignArgs& a) { cli::add_design_options(&app, a); })
          .c_str());

  // design_lqr
  py::class_<DesignResult>(m, "LqrDesign", "The LQR gain of a variant linearized on its gait: u = K (r − x).")
      .def_property_readonly(
          "K", [](const DesignResult& d) { return to_numpy(d.run.design.care.K); }, "(num_u, num_x)")
      .def_property_readonly("Q", [](const DesignResult& d) { return to_numpy(d.run.design.Q); })
      .def_property_readonly("R", [](const DesignResult& d) { return to_numpy(d.run.design.R); })
      .def_property_readonly(
          "care", [](const DesignResult& d) { return d.run.design.care; },
          "the CareSolution (P, K, eigenvalues, nres, ...)")
      .def_property_readonly(
          "linear",
          [](const DesignResult& d) {
            return LinearResult{d.args, d.inputs, d.run.design.linear};
          },
          "the LinearModel designed on")
      .def_property_readonly(
          "json", [](const DesignResult& d) { return json_to_python(cli::lqr_json(d.args, d.inputs, d.run).dump()); },
          "what `bipedlqr lqr --json` prints");
  m.def(
      "design_lqr",
      [](py::kwargs kwargs) {
        OptionSet o;
        cli::DesignArgs a;
        cli::add_design_options(&o.app, a);
        cli::add_lqr_options(&o.app, a);
        parse_keywords(o.app, kwargs, "design_lqr");
        resolve_model(a.model, a.model_file, a.model_lib, a.gait_file);
        py::gil_scoped_release release;
        const cli::DesignInputs d = cli::resolve_design(a);
        const gait::Gait g(d.gait, d.ssp);
        cli::LqrRun run = cli::design_lqr(a, d, g);
        return DesignResult{a, d, std::move(run)};
      },
      help_of<cli::DesignArgs>("design_lqr(**keywords) -> LqrDesign: the LQR gain K (u = K(r − x)) of a variant "
                               "linearized at `at`, for Q = I, R = γI or given diagonals (`bipedlqr lqr`).",
                               "lqr",
                               [](CLI::App& app, cli::DesignArgs& a) {
                                 cli::add_design_options(&app, a);
                                 cli::add_lqr_options(&app, a);
                               })
          .c_str());

  // simulate, sweep
  py::class_<Simulation>(m, "Simulation",
                         "One closed-loop run of the nonlinear biped over a support phase. Arrays are read-only views "
                         "of the run (no copy), one row per sample (every accepted integrator step and every step "
                         "instant kΔ).")
      .def_property_readonly(
          "t",
          [](py::object self) { return vector_view(self.cast<const Simulation&>().result.sim.trajectory.time, self); },
          "(T,) s")
      .def_property_readonly(
          "x",
          [](py::object self) { return matrix_view(self.cast<const Simulation&>().result.sim.trajectory.state, self); },
          "(T, 2n): [q, qd], rad and rad/s, in state_names order")
      .def_property_readonly(
          "q",
          [](py::object self) {
            const auto& tr = self.cast<const Simulation&>().result.sim.trajectory;
            return column_block_view(tr.state, 0, tr.num_joints(), self);
          },
          "(T, n) rad")
      .def_property_readonly(
          "qd",
          [](py::object self) {
            const auto& tr = self.cast<const Simulation&>().result.sim.trajectory;
            return column_block_view(tr.state, tr.num_joints(), tr.num_joints(), self);
          },
          "(T, n) rad/s")
      .def_property_readonly(
          "reference",
          [](py::object self) {
            return matrix_view(self.cast<const Simulation&>().result.sim.trajectory.reference, self);
          },
          "(T, 2n): the reference r = [q_ref, qd_ref]")
      .def_property_readonly(
          "u",
          [](py::object self) {
            return matrix_view(self.cast<const Simulation&>().result.sim.trajectory.torque, self);
          },
          "(T, m) N·m: the torque each actuated joint receives (zero on a failed one)")
      .def_property_readonly("joint_names", [](const Simulation& s) { return s.result.sim.trajectory.joint_names; })
      .def_property_readonly("input_names", [](const Simulation& s) { return s.result.sim.trajectory.torque_names; })
      .def_property_readonly("state_names",
                             [](const Simulation& s) {
                               std::vector<std::string> names;
                               for (const auto& j : s.result.sim.trajectory.joint_names) names.push_back("q:" + j);
                               for (const auto& j : s.result.sim.trajectory.joint_names) names.push_back("qd:" + j);
                               return names;
                             })
      .def_property_readonly("completed", [](const Simulation& s) { return s.result.sim.completed; })
      .def_property_readonly(
          "failed_at",
          [](const Simulation& s) -> py::object {
            return s.result.sim.completed ? py::object(py::none()) : py::object(py::float_(s.result.sim.failed_at));
          },
          "s, or None")
      .def_property_readonly("failure",
                             [](const Simulation& s) -> py::object {
                               return s.result.sim.completed ? py::object(py::none())
                                                             : py::object(py::str(s.result.sim.failure));
                             })
      .def_property_readonly("gamma", [](const Simulation& s) { return s.result.spec.gamma; })
      .def_property_readonly(
          "pi",
          [](const Simulation& s) -> py::object {
            if (!s.result.score.metrics) return py::none();
            const auto& mt = *s.result.score.metrics;
            py::dict d;
            d["position"] = mt.all.position, d["velocity"] = mt.all.velocity;
            d["position_actuated"] = mt.subset.position, d["velocity_actuated"] = mt.subset.velocity;
            return std::move(d);
          },
          "the performance index (thesis eq. 35) over every joint and over the actuated ones, or None when the run "
          "failed before Δ")
      .def_property_readonly(
          "gains",
          [](const Simulation& s) {
            py::list gains;
            for (const LqrDesign& d : s.result.designs) gains.append(to_numpy(d.care.K));
            return gains;
          },
          "the LQR gains of the schedule, one (num_u, num_x) array per design: (5, 10) full, (4, 8) a reduced "
          "design; empty for the TV-LQR and the MPC")
      .def_property_readonly("plant_variants", [](const Simulation& s) { return s.result.sim.plant_variants; })
      .def_property_readonly(
          "json", [](const Simulation& s) { return simulation_json(s.result); },
          "what `bipedlqr simulate --json` prints")
      .def("__repr__", [](const Simulation& s) {
        return "<bipedlqr.Simulation " + s.result.spec.phase +
               " gamma=" + py::repr(py::float_(s.result.spec.gamma)).cast<std::string>() + " " +
               (s.result.sim.completed ? "completed" : "failed") + ", " +
               std::to_string(s.result.sim.trajectory.num_samples()) + " samples>";
      });

  const auto add_simulate = [](CLI::App& app, cli::ExperimentArgs& a) { cli::add_experiment_options(&app, a); };
  m.def(
      "simulate",
      [](py::kwargs kwargs) {
        OptionSet o;
        cli::ExperimentArgs a;
        cli::add_experiment_options(&o.app, a);
        parse_keywords(o.app, kwargs, "simulate");
        return Simulation{run_simulation(a)};
      },
      help_of<cli::ExperimentArgs>(
          "simulate(**keywords) -> Simulation: one closed-loop run of the nonlinear biped over a support phase "
          "with an LQR (schedule), TV-LQR or MPC controller, optional faults and torque limit, scored by the "
          "performance index. Runs without the GIL: Python threads may simulate in parallel. A fall is a "
          "result (completed False), not an error.",
          "simulate", add_simulate)
          .c_str());
  m.def(
      "sweep",
      [](const std::vector<double>& gammas, py::kwargs kwargs) {
        if (gammas.empty()) throw InvalidArgument("sweep: gammas is empty");
        OptionSet o;
        cli::ExperimentArgs a;
        cli::add_experiment_options(&o.app, a, false);
        parse_keywords(o.app, kwargs, "sweep");
        resolve_model(a.model, a.model_file, a.model_lib, a.gait_file);
        std::vector<ExperimentSpec> specs;
        for (std::size_t i = 0; i < gammas.size(); ++i) {
          cli::ExperimentArgs b = a;
          b.gamma = cli::default_text(gammas[i]);
          const std::string error = cli::number_error(b.gamma, cli::kWeight);
          if (!error.empty()) throw InvalidArgument("sweep: gammas[" + std::to_string(i) + "]: " + error);
          specs.push_back(cli::make_spec(b));  // every γ checked before the first run
        }
        py::list runs;
        try {
          for (const ExperimentSpec& spec : specs) {
            check_interrupt();
            ExperimentResult r;
            {
              py::gil_scoped_release release;
              r = run_experiment(spec);
            }
            runs.append(py::cast(Simulation{std::move(r)}));
          }
        } catch (py::error_already_set& e) {
          // Ctrl-C: the runs done so far travel with the KeyboardInterrupt, as tune's best point.
          if (e.matches(PyExc_KeyboardInterrupt)) e.value().attr("result") = runs;
          throw;
        }
        return runs;
      },
      py::arg("gammas"),
      help_of<cli::ExperimentArgs>(
          "sweep(gammas, **keywords) -> list of Simulation: one run per γ (R = γI), every other option as "
          "simulate's (thesis Fig. 19, 27); Ctrl-C between runs raises KeyboardInterrupt, whose `result` is the list "
          "of the runs done.",
          "sweep", [](CLI::App& app, cli::ExperimentArgs& a) { cli::add_experiment_options(&app, a, false); })
          .c_str());
}

}  // namespace bipedlqr::python
