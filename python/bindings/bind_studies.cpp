// tune(), walk() and faults(): the command line's `tune`, `walk` and `faults` with its options as
// keywords (keyword_arguments.h) and without its output files, each returning an object whose
// `json` is the document the command prints with --json. They run without the GIL; tune runs the
// tuner on a thread of its own so that the calling thread can deliver its progress to Python and
// answer Ctrl-C.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <pybind11/stl.h>

#include "cli/cli_common.h"
#include "cli/faults_args.h"
#include "cli/tune_args.h"
#include "cli/walk_args.h"
#include "python/bindings/bindings.h"
#include "python/bindings/keyword_arguments.h"
#include "runtime/tune/tune_report.h"
#include "runtime/walk/walk_figures.h"
#include "runtime/walk/walk_json.h"

namespace py = pybind11;

namespace bipedlqr::python {

namespace {

// walk, faults: a --gait of "thesis" is the thesis' gait, not a file.
std::string gait_file_of(const cli::WalkArgs& a) { return a.gait_file == "thesis" ? std::string() : a.gait_file; }

// A read-only NumPy view of a vector of integers that `owner` keeps alive.
py::array int_view(const std::vector<std::int64_t>& v, py::handle owner) {
  py::array a(py::dtype::of<std::int64_t>(), {static_cast<py::ssize_t>(v.size())},
              {static_cast<py::ssize_t>(sizeof(std::int64_t))}, v.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// ---- walk

// The walk with its steps' trajectories joined into one sample sequence, as walk_csv writes them.
struct Walk {
  cli::WalkRun run;
  std::vector<std::string> columns;  // walk_csv's header
  Eigen::VectorXd t, stance_foot_x;
  std::vector<std::int64_t> step;
  Eigen::MatrixXd x, reference, u;
};

// walk_csv's header: walk_csv of the first two steps' phases without their samples, so that the
// names cannot drift from the CSV's.
std::vector<std::string> walk_columns(const Model& model, const WalkResult& w) {
  WalkResult phases;
  for (std::size_t k = 0; k < w.steps.size() && k < 2; ++k) {
    phases.steps.emplace_back();
    phases.steps.back().phase = w.steps[k].phase;
  }
  const std::string csv = walk_csv(model, phases);
  return cli::split(csv.substr(0, csv.find('\n')), ',');
}

Walk make_walk(cli::WalkRun run) {
  Walk o;
  o.run = std::move(run);
  const WalkResult& w = o.run.walk();
  o.columns = walk_columns(find_model(w.spec.step.model), w);
  Eigen::Index rows = 0, n = w.steps.empty() ? 0 : w.steps.front().run.trajectory.num_joints(),
               m = w.steps.empty() ? 0 : w.steps.front().run.trajectory.torque.cols();
  for (const WalkStep& st : w.steps) {
    const metrics::Trajectory& tr = st.run.trajectory;
    // Mirrored phases have as many coordinates and actuators; a walk of others is not one table.
    if (tr.num_joints() != n || tr.torque.cols() != m)
      throw std::runtime_error("walk: step " + st.phase + " has other coordinates or actuators than the first");
    rows += tr.num_samples();
  }
  o.t.resize(rows), o.stance_foot_x.resize(rows), o.step.resize(static_cast<std::size_t>(rows));
  o.x.resize(rows, 2 * n), o.reference.resize(rows, 2 * n), o.u.resize(rows, m);
  Eigen::Index r = 0;
  for (std::size_t k = 0; k < w.steps.size(); ++k) {
    const WalkStep& st = w.steps[k];
    const metrics::Trajectory& tr = st.run.trajectory;
    const Eigen::Index T = tr.num_samples();
    o.t.segment(r, T) = tr.time.array() + st.start_time;
    o.stance_foot_x.segment(r, T).setConstant(st.stance_foot.x());
    std::fill(o.step.begin() + r, o.step.begin() + r + T, static_cast<std::int64_t>(k + 1));
    o.x.middleRows(r, T) = tr.state;
    o.reference.middleRows(r, T) = tr.reference;
    o.u.middleRows(r, T) = tr.torque;
    r += T;
  }
  return o;
}

py::object optional_text(bool present, const std::string& text) {
  return present ? py::object(py::str(text)) : py::object(py::none());
}

void bind_walk(py::module_& m) {
  py::class_<Walk>(m, "Walk",
                   "A walk of many steps (`bipedlqr walk`): right and left single support phases with the "
                   "touchdown between them, or a fault-tolerant walk. The arrays are read-only, one row per sample "
                   "of every step in walk order (the rows of `bipedlqr walk --csv`); step k's coordinates are its "
                   "phase's (the two phases' k-th coordinates mirror each other: `columns` names both).")
      .def_property_readonly(
          "json", [](const Walk& w) { return json_to_python(cli::walk_run_json(w.run).dump()); },
          "what `bipedlqr walk --json` prints (with a fault walk's fault_tolerance, or --poincare's analysis)")
      .def_property_readonly(
          "completed", [](const Walk& w) { return w.run.walk().completed; }, "every step touched down")
      .def_property_readonly("steps_completed", [](const Walk& w) { return w.run.walk().steps_completed; })
      .def_property_readonly("steps_requested", [](const Walk& w) { return w.run.walk().spec.steps; })
      .def_property_readonly(
          "failure", [](const Walk& w) { return optional_text(!w.run.walk().completed, w.run.walk().failure); },
          "why the walk ended early, or None")
      .def_property_readonly(
          "failure_kind",
          [](const Walk& w) {
            const WalkResult& r = w.run.walk();
            return optional_text(r.failure_kind != WalkFailure::none, to_string(r.failure_kind));
          },
          "fall, integrator, no-touchdown, foot-lift, foot-slip, backward-step, or None")
      .def_property_readonly(
          "failed_step",
          [](const Walk& w) -> py::object {
            const int k = w.run.walk().failed_step;
            return k < 0 ? py::object(py::none()) : py::object(py::int_(k + 1));
          },
          "the step (from 1) that ended the walk, or None")
      .def_property_readonly(
          "fault_tolerant", [](const Walk& w) { return w.run.fault.has_value(); },
          "a fault-tolerant walk (strategy or fault given on the full phase): json holds fault_tolerance")
      .def_property_readonly(
          "poincare",
          [](const Walk& w) -> py::object {
            if (!w.run.poincare) return py::none();
            return json_to_python(poincare_json(*w.run.poincare).dump());
          },
          "the Poincaré analysis of poincare=True (fixed point, Floquet multipliers, stable), or None")
      .def_property_readonly(
          "phases",
          [](const Walk& w) {
            std::vector<std::string> p;
            for (const WalkStep& s : w.run.walk().steps) p.push_back(s.phase);
            return p;
          },
          "the phase of each step walked")
      .def_readonly("columns", &Walk::columns, "the columns of `bipedlqr walk --csv` (to_pandas' columns)")
      .def_property_readonly(
          "t", [](py::object self) { return vector_view(self.cast<const Walk&>().t, self); }, "(T,) s, walk time")
      .def_property_readonly(
          "step", [](py::object self) { return int_view(self.cast<const Walk&>().step, self); },
          "(T,) int64: the step of each sample, from 1")
      .def_property_readonly(
          "stance_foot_x", [](py::object self) { return vector_view(self.cast<const Walk&>().stance_foot_x, self); },
          "(T,) m: the step's stance foot in the walk's world frame")
      .def_property_readonly(
          "x", [](py::object self) { return matrix_view(self.cast<const Walk&>().x, self); },
          "(T, 2n): [q, qd] of the step's phase, rad and rad/s")
      .def_property_readonly(
          "q",
          [](py::object self) {
            const Walk& w = self.cast<const Walk&>();
            return column_block_view(w.x, 0, w.x.cols() / 2, self);
          },
          "(T, n) rad")
      .def_property_readonly(
          "qd",
          [](py::object self) {
            const Walk& w = self.cast<const Walk&>();
            return column_block_view(w.x, w.x.cols() / 2, w.x.cols() / 2, self);
          },
          "(T, n) rad/s")
      .def_property_readonly(
          "reference", [](py::object self) { return matrix_view(self.cast<const Walk&>().reference, self); },
          "(T, 2n): the reference r = [q_ref, qd_ref]")
      .def_property_readonly(
          "u", [](py::object self) { return matrix_view(self.cast<const Walk&>().u, self); },
          "(T, m) N·m: the torque the plant received (zero on a failed joint)")
      .def("__repr__", [](const Walk& w) {
        const WalkResult& r = w.run.walk();
        return "<bipedlqr.Walk " + std::to_string(r.steps_completed) + "/" + std::to_string(r.spec.steps) + " steps " +
               (r.completed ? "completed" : "failed") + ", " + std::to_string(w.t.size()) + " samples>";
      });

  m.def(
      "walk",
      [](py::kwargs kwargs) {
        OptionSet o;
        cli::WalkArgs a;
        cli::add_walk_command_options(&o.app, a);
        parse_keywords(o.app, kwargs, "walk");
        resolve_model(a.model, a.model_file, a.model_lib, gait_file_of(a));
        py::gil_scoped_release release;
        return make_walk(cli::run_walk(a));
      },
      help_of<cli::WalkArgs>(
          "walk(**keywords) -> Walk: many steps of the nonlinear biped, right and left single support phases "
          "with the touchdown (impact) between them; with fault or strategy on the full phase a fault-tolerant "
          "walk (detection, switching, MJLS, brakes); poincare=True adds the fixed point and Floquet "
          "multipliers of the step-to-step map. A walk that fails is a result (completed False), not an "
          "error. Runs without the GIL (Python threads may walk in parallel); a walk cannot be stopped "
          "midway, so Ctrl-C is seen when it returns. The command's files (--csv, --svg) are not written: "
          "the arrays and to_pandas() hold the CSV's samples.",
          "walk", [](CLI::App& app, cli::WalkArgs& a) { cli::add_walk_command_options(&app, a); })
          .c_str());
}

// ---- faults

struct FaultStudy {
  FaultStudyResult result;
};

void bind_faults(py::module_& m) {
  py::class_<FaultStudy>(m, "FaultStudy",
                         "A fault study (`bipedlqr faults`): seeded random fault scenarios in a walk, each walked "
                         "with every strategy.")
      .def_property_readonly(
          "json", [](const FaultStudy& s) { return json_to_python(fault_study_json(s.result).dump()); },
          "what `bipedlqr faults --json` prints (no timings: the same for every thread count)")
      .def_property_readonly(
          "strategies",
          [](const FaultStudy& s) {
            std::vector<std::string> names;
            for (FaultStrategy k : s.result.options.strategies) names.push_back(to_string(k));
            return names;
          },
          "the strategies' names, the columns of completed and steps")
      .def_property_readonly(
          "scenarios", [](const FaultStudy& s) { return s.result.scenarios.size(); }, "scenarios drawn")
      .def_property_readonly(
          "joints", [](const FaultStudy& s) { return s.result.joints; }, "the joints faults were drawn on")
      .def_property_readonly(
          "completed",
          [](const FaultStudy& s) {
            const auto& out = s.result.outcomes;
            const std::size_t K = s.result.options.strategies.size();
            py::array_t<bool> a({static_cast<py::ssize_t>(out.size()), static_cast<py::ssize_t>(K)});
            auto r = a.mutable_unchecked<2>();
            for (std::size_t i = 0; i < out.size(); ++i)
              for (std::size_t k = 0; k < K; ++k) r(i, k) = out[i][k].completed;
            return a;
          },
          "(scenarios, strategies) bool: the scenario's walk completed with the strategy")
      .def_property_readonly(
          "steps",
          [](const FaultStudy& s) {
            const auto& out = s.result.outcomes;
            const std::size_t K = s.result.options.strategies.size();
            py::array_t<std::int64_t> a({static_cast<py::ssize_t>(out.size()), static_cast<py::ssize_t>(K)});
            auto r = a.mutable_unchecked<2>();
            for (std::size_t i = 0; i < out.size(); ++i)
              for (std::size_t k = 0; k < K; ++k) r(i, k) = out[i][k].steps;
            return a;
          },
          "(scenarios, strategies) int64: the steps the walk completed")
      .def_property_readonly(
          "walks_completed",
          [](const FaultStudy& s) {
            py::dict d;
            for (std::size_t k = 0; k < s.result.options.strategies.size(); ++k) {
              long n = 0;
              for (const auto& row : s.result.outcomes) n += row[k].completed ? 1 : 0;
              d[py::str(to_string(s.result.options.strategies[k]))] = n;
            }
            return d;
          },
          "{strategy: walks completed}, of `scenarios`")
      .def_property_readonly(
          "timings",
          [](const FaultStudy& s) {
            py::dict d;
            d["design_s"] = s.result.design_s, d["simulate_s"] = s.result.simulate_s;
            d["detect_s"] = s.result.detect_s, d["wall_s"] = s.result.wall_s;
            return d;
          },
          "s: the walks' time designing, simulating and detecting (summed over the threads), and the study's "
          "wall time; not in json")
      .def_property_readonly(
          "threads", [](const FaultStudy& s) { return s.result.threads; }, "worker threads used")
      .def("__repr__", [](const FaultStudy& s) {
        return "<bipedlqr.FaultStudy " + std::to_string(s.result.scenarios.size()) + " scenarios × " +
               std::to_string(s.result.options.strategies.size()) + " strategies>";
      });

  m.def(
      "faults",
      [](py::kwargs kwargs) {
        OptionSet o;
        cli::FaultsArgs a;
        cli::add_faults_options(&o.app, a);
        parse_keywords(o.app, kwargs, "faults");
        resolve_model(a.model, a.model_file, a.model_lib, gait_file_of(a));
        py::gil_scoped_release release;
        return FaultStudy{run_fault_study(cli::make_fault_study_options(a))};
      },
      help_of<cli::FaultsArgs>(
          "faults(**keywords) -> FaultStudy: the fault study, seeded random faults (joint, free or locked, "
          "time, detection settings, noise) in a walk of `steps` steps, each walked with every strategy and "
          "summarized per strategy and per (joint, kind); the results depend on the seed only, never on "
          "threads. Runs without the GIL on its worker threads; the study has no way to stop midway, so "
          "Ctrl-C is seen when it returns. The command's heat maps (--svg) are not written.",
          "faults", [](CLI::App& app, cli::FaultsArgs& a) { cli::add_faults_options(&app, a); })
          .c_str());
}

// ---- tune

struct TuneRun {
  cli::TuneArgs args;
  cli::TuneProblem problem;  // its options without progress and stop
  tune::TuneResult result;
};

// What the tuner's threads and the calling thread share: the progress events queued for Python,
// which only the calling thread (holding the GIL) calls.
struct TuneChannel {
  TuneChannel(cli::TuneArgs a, cli::TuneProblem p) : run{std::move(a), std::move(p), {}} {}
  TuneRun run;
  std::mutex mu;
  std::condition_variable cv;
  std::deque<tune::Progress> events;
  bool done = false;
  std::atomic<bool> stop{false};
  std::exception_ptr error;  // the tuner's
};

py::dict progress_dict(const tune::Progress& p) {
  py::dict d;
  d["evaluations"] = p.evaluations, d["budget"] = p.budget, d["best_objective"] = p.best_objective;
  d["best_gamma"] = p.best_gamma, d["best_feasible"] = p.best_feasible, d["elapsed_s"] = p.elapsed_s;
  return d;
}

// Stops and joins the tuner's thread on the way out (an exception between start and join
// included): it never outlives the call. Destroyed with the GIL held.
struct TuneThread {
  std::thread thread;
  std::atomic<bool>* stop = nullptr;
  ~TuneThread() {
    if (!thread.joinable()) return;
    stop->store(true);
    py::gil_scoped_release release;
    thread.join();
  }
};

py::object run_tune(const py::object& progress, py::kwargs kwargs) {
  if (!progress.is_none() && PyCallable_Check(progress.ptr()) == 0)
    throw py::type_error("tune: progress must be a callable or None, not " + py::repr(progress).cast<std::string>());
  OptionSet o;
  cli::TuneArgs a;
  cli::add_tune_options(&o.app, a);
  parse_keywords(o.app, kwargs, "tune");
  resolve_model(a.model, a.model_file, a.model_lib, "");
  std::shared_ptr<TuneChannel> ch;
  {
    py::gil_scoped_release release;
    cli::TuneProblem problem = cli::make_tune_problem(a);
    ch = std::make_shared<TuneChannel>(std::move(a), std::move(problem));
  }
  tune::TuneOptions to = ch->run.problem.options;
  to.stop = &ch->stop;
  if (!progress.is_none())
    to.progress = [c = ch.get()](const tune::Progress& p) {  // a worker's, under the tuner's lock
      {
        std::lock_guard<std::mutex> lock(c->mu);
        c->events.push_back(p);
      }
      c->cv.notify_one();
    };

  std::optional<py::error_already_set> raised;  // the callback's exception, or KeyboardInterrupt
  {
    TuneThread worker;
    worker.stop = &ch->stop;
    worker.thread = std::thread([ch, to] {
      try {
        const cli::TuneProblem& p = ch->run.problem;
        ch->run.result = tune::tune_weights(p.scenarios, p.space, p.objective, to);
      } catch (...) {
        ch->error = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(ch->mu);
        ch->done = true;
      }
      ch->cv.notify_all();
    });
    for (bool finished = false; !finished;) {
      std::deque<tune::Progress> batch;
      {
        py::gil_scoped_release release;
        std::unique_lock<std::mutex> lock(ch->mu);
        // A short timeout: Ctrl-C is seen within it even when no evaluation ends.
        ch->cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return ch->done || !ch->events.empty(); });
        batch.swap(ch->events);
        finished = ch->done;
      }
      if (raised) continue;  // stopping: no more calls into Python
      if (PyErr_CheckSignals() != 0) {
        raised.emplace();  // fetches the handler's exception (KeyboardInterrupt)
        ch->stop = true;
        continue;
      }
      for (const tune::Progress& p : batch) {
        try {
          progress(progress_dict(p));
        } catch (py::error_already_set& e) {
          raised.emplace(std::move(e));
          ch->stop = true;
          break;
        }
      }
    }
    // ~TuneThread joins: the tuner has finished.
  }
  if (raised) {
    if (raised->matches(PyExc_KeyboardInterrupt))
      py::setattr(raised->value(), "result", ch->error ? py::object(py::none()) : py::cast(std::move(ch->run)));
    throw std::move(*raised);
  }
  if (ch->error) std::rethrow_exception(ch->error);
  return py::cast(std::move(ch->run));
}

template <class Range>
py::dict name_map(const std::vector<std::string>& names, const Range& values) {
  py::dict d;
  for (std::size_t i = 0; i < names.size() && i < values.size(); ++i) d[py::str(names[i])] = values[i];
  return d;
}

py::dict weights_dict(const tune::Weights& w) {
  py::dict d;
  d["gamma"] = w.gamma;
  d["q"] = w.q_by_state;
  d["r"] = w.r_by_input;
  return d;
}

void bind_tune(py::module_& m) {
  py::class_<TuneRun>(m, "TuneResult",
                      "A tuning run (`bipedlqr tune`): the best LQR weights found and every evaluation. Parameters "
                      "are log₁₀ of the weights (γ, Q_ii, R_jj/γ).")
      .def_property_readonly(
          "json", [](const TuneRun& r) { return json_to_python(cli::tune_json(r.args, r.problem, r.result).dump()); },
          "what `bipedlqr tune --json` prints: the result and its inputs")
      .def_property_readonly(
          "stopped", [](const TuneRun& r) { return r.result.stopped; }, "stopped by Ctrl-C before its budget")
      .def_property_readonly(
          "evaluations", [](const TuneRun& r) { return r.result.evaluations; },
          "objective evaluations, the start point's included")
      .def_property_readonly(
          "algorithm", [](const TuneRun& r) { return r.result.algorithm; }, "what ran, e.g. AUGLAG(LN_BOBYQA)")
      .def_property_readonly(
          "result", [](const TuneRun& r) { return r.result.result; }, "NLopt's result, e.g. MAXEVAL_REACHED")
      .def_property_readonly("message", [](const TuneRun& r) { return r.result.message; })
      .def_property_readonly(
          "feasible", [](const TuneRun& r) { return r.result.feasible; }, "the best point satisfies every constraint")
      .def_property_readonly(
          "objective", [](const TuneRun& r) { return r.result.objective_best; },
          "at the best point: Σ weight · (PI position + velocity_weight · PI velocity), deg² and (deg/s)²")
      .def_property_readonly("objective_start", [](const TuneRun& r) { return r.result.objective_start; })
      .def_property_readonly(
          "gamma", [](const TuneRun& r) { return r.result.weights_best.gamma; }, "γ at the best point")
      .def_property_readonly(
          "weights", [](const TuneRun& r) { return weights_dict(r.result.weights_best); },
          "the best weights: {gamma, q: {state: Q_ii}, r: {joint: R_jj/γ}}")
      .def_property_readonly("weights_start", [](const TuneRun& r) { return weights_dict(r.result.weights_start); })
      .def_property_readonly("parameter_names", [](const TuneRun& r) { return r.result.parameter_names; })
      .def_property_readonly(
          "parameters", [](const TuneRun& r) { return name_map(r.result.parameter_names, r.result.x_best); },
          "{name: log₁₀ value} at the best point")
      .def_property_readonly(
          "x_best",
          [](const TuneRun& r) {
            return py::array_t<double>(static_cast<py::ssize_t>(r.result.x_best.size()), r.result.x_best.data());
          },
          "(P,) log₁₀ parameters at the best point, in parameter_names order")
      .def_property_readonly(
          "constraints",
          [](const TuneRun& r) { return name_map(r.result.constraint_names, r.result.best.constraints); },
          "{name: value at the best point}, ≤ 0 when satisfied")
      .def_property_readonly(
          "K",
          [](const TuneRun& r) -> py::object {
            if (r.result.best.scenarios.empty() || r.result.best.scenarios[0].K.size() == 0) return py::none();
            return to_numpy(r.result.best.scenarios[0].K);
          },
          "(m, 2n): the first scenario's gain at the best point (u = K (r − x)), or None")
      .def_property_readonly(
          "history",
          [](const TuneRun& r) {
            const auto& h = r.result.history;
            const auto E = static_cast<py::ssize_t>(h.size());
            const auto P = static_cast<py::ssize_t>(r.result.parameter_names.size());
            const auto C = static_cast<py::ssize_t>(r.result.constraint_names.size());
            py::array_t<std::int64_t> start(E), evaluation(E);
            py::array_t<double> x({E, P}), objective(E), constraints({E, C});
            py::array_t<bool> feasible(E), penalized(E);
            auto xs = x.mutable_unchecked<2>();
            auto cs = constraints.mutable_unchecked<2>();
            for (py::ssize_t i = 0; i < E; ++i) {
              const tune::HistoryEntry& e = h[static_cast<std::size_t>(i)];
              start.mutable_at(i) = e.start, evaluation.mutable_at(i) = e.evaluation;
              for (py::ssize_t k = 0; k < P && k < static_cast<py::ssize_t>(e.x.size()); ++k) xs(i, k) = e.x[k];
              for (py::ssize_t k = 0; k < C && k < static_cast<py::ssize_t>(e.constraints.size()); ++k)
                cs(i, k) = e.constraints[k];
              objective.mutable_at(i) = e.objective;
              feasible.mutable_at(i) = e.feasible, penalized.mutable_at(i) = e.penalized;
            }
            py::dict d;
            d["start"] = start, d["evaluation"] = evaluation, d["x"] = x, d["objective"] = objective;
            d["constraints"] = constraints, d["feasible"] = feasible, d["penalized"] = penalized;
            return d;
          },
          "every evaluation, by start then evaluation (E rows), as a dict of arrays: start (E,), evaluation (E,) "
          "1-based within its start, x (E, P) log₁₀ parameters, objective (E,), constraints (E, C), feasible "
          "(E,), penalized (E,): the objective is a failure penalty (a fall or no CARE solution)")
      .def(
          "history_csv", [](const TuneRun& r) { return tune::history_csv(r.result); },
          "the history as `bipedlqr tune --history` writes it (text)")
      .def(
          "convergence_svg",
          [](const TuneRun& r) {
            return tune::convergence_svg(
                r.result, r.result.algorithm + ", " + std::to_string(r.result.evaluations) + " evaluations");
          },
          "the convergence plot as `bipedlqr tune --svg` writes it (SVG text)")
      .def("__repr__", [](const TuneRun& r) {
        return "<bipedlqr.TuneResult " + r.result.algorithm + ", " + std::to_string(r.result.evaluations) +
               " evaluations, objective " + py::repr(py::float_(r.result.objective_best)).cast<std::string>() +
               (r.result.stopped ? ", stopped" : "") + ">";
      });

  m.def("tune", &run_tune, py::kw_only(), py::arg("progress") = py::none(),
        help_of<cli::TuneArgs>(
            "tune(**keywords, progress=None) -> TuneResult: the NLopt search of the LQR weights (γ, Q, R; log₁₀) "
            "against the performance index over the scenarios (scenario=[...], `simulate`'s options as "
            "key=value,...), under torque (and damping) constraints.\n\n"
            "The tuner runs on threads of its own, without the GIL. progress, if given, is called in the "
            "calling thread after evaluations (several may be delivered together, in order) with a dict: "
            "evaluations, budget (starts · max_evals), best_objective, best_gamma, best_feasible, elapsed_s "
            "(s). If it raises, the tuner is stopped and the exception propagates. Ctrl-C stops the tuner "
            "cleanly and raises KeyboardInterrupt whose attribute `result` is the TuneResult so far (its "
            "stopped is True; None if the tuner itself failed). The command's progress lines and files "
            "(--progress-every, --quiet, --history, --svg, --out) are not keywords: see progress, history, "
            "history_csv() and convergence_svg().",
            "tune", [](CLI::App& app, cli::TuneArgs& a) { cli::add_tune_options(&app, a); })
            .c_str());
}

}  // namespace

void bind_studies(py::module_& m) {
  bind_walk(m);
  bind_faults(m);
  bind_tune(m);
}

}  // namespace bipedlqr::python
