"""tune(), walk() and faults(): the command line's options as keywords, the same JSON as the
command prints, the walk's samples as its CSV, and tune's progress callback and Ctrl-C."""

import _thread
import csv
import io
import subprocess
import threading

import numpy as np
import pytest

import bipedlqr
from conftest import _cli_path, assert_json_close, in_threads

# The keys that time the run: they differ from run to run, nothing else does.
TIMINGS = ("wall_time_s",)


def test_walk_agrees_with_the_command_line(cli):
    w = bipedlqr.walk(steps=2)
    assert w.completed and w.steps_completed == 2 and w.steps_requested == 2
    assert w.failure is None and w.failed_step is None and not w.fault_tolerant and w.poincare is None
    assert w.phases == ["right_ssp", "left_ssp"]
    assert_json_close(w.json, cli("walk", "--steps", "2"), skip=TIMINGS)


def test_a_walk_that_fails_is_a_result(cli):
    w = bipedlqr.walk(steps=2, variant="right_ssp_free_left_knee", controller="reduced")
    expected = cli("walk", "--steps", "2", "--variant", "right_ssp_free_left_knee", "--controller", "reduced")
    assert_json_close(w.json, expected, skip=TIMINGS)
    assert w.completed == (expected["status"] == "completed")
    assert w.steps_completed == expected["steps_completed"]
    assert w.failure_kind == expected["failure_kind"]


def test_fault_walk_agrees_with_the_command_line(cli):
    # A free knee, detected by the observer, held by the brakes: the walk completes.
    w = bipedlqr.walk(steps=3, fault=["free:left_knee@0.3"], strategy="switch+brakes")
    assert w.fault_tolerant and w.completed
    modes = [m["mode"] for m in w.json["fault_tolerance"]["modes"]]
    assert modes[:2] == ["free:left_knee", "locked:left_knee"]
    expected = cli("walk", "--steps", "3", "--fault", "free:left_knee@0.3", "--strategy", "switch+brakes")
    assert_json_close(w.json, expected, skip=TIMINGS)


def test_poincare_agrees_with_the_command_line(cli):
    # A first step that falls: the analysis says why it did not run (the fixed point's search itself
    # takes seconds; the command line's suite runs it).
    keywords = ["--steps", "1", "--gamma", "1e3", "--poincare"]
    w = bipedlqr.walk(steps=1, gamma=1e3, poincare=True)
    expected = cli("walk", *keywords)
    assert w.poincare is not None and w.poincare["fixed_point_found"] is False
    assert "not run" in w.poincare["message"]
    assert_json_close(w.json, expected, skip=TIMINGS)


def test_walk_arrays_match_the_csv(tmp_path):
    w = bipedlqr.walk(steps=2)
    T = w.t.shape[0]
    n = w.q.shape[1]
    assert w.x.shape == (T, 2 * n) and w.reference.shape == (T, 2 * n) and w.u.shape == (T, 5)
    assert w.step.shape == (T,) and w.stance_foot_x.shape == (T,) and w.step.dtype == np.int64
    assert np.array_equal(w.x[:, :n], w.q) and np.array_equal(w.x[:, n:], w.qd)
    assert not w.x.flags.writeable and not w.t.flags.writeable and not w.step.flags.writeable
    assert list(np.unique(w.step)) == [1, 2] and np.all(np.diff(w.t) >= 0)

    path = tmp_path / "walk.csv"
    subprocess.run([str(_cli_path()), "walk", "--steps", "2", "--csv", str(path)], check=True, capture_output=True)
    rows = list(csv.reader(io.StringIO(path.read_text())))
    header, body = rows[0], rows[1:]
    assert w.columns == header and len(body) == T
    assert [int(r[1]) for r in body] == list(w.step)
    assert [r[2] for r in body] == [w.phases[k - 1] for k in w.step]
    numbers = np.array([[r[0], r[3]] + r[4:] for r in body], dtype=float)
    assert np.array_equal(numbers[:, 0], w.t)
    assert np.array_equal(numbers[:, 1], w.stance_foot_x)
    assert np.array_equal(numbers[:, 2:2 + 2 * n], w.x)
    assert np.array_equal(numbers[:, 2 + 2 * n:2 + 4 * n], w.reference)
    assert np.array_equal(numbers[:, 2 + 4 * n:], w.u)

    pandas = pytest.importorskip("pandas")
    frame = w.to_pandas()
    assert isinstance(frame, pandas.DataFrame) and list(frame.columns) == header
    assert list(frame["phase"]) == [r[2] for r in body]
    assert np.array_equal(frame.drop(columns=["step", "phase"]).to_numpy(dtype=float), numbers)


def test_faults_agree_with_the_command_line(cli):
    study = bipedlqr.faults(scenarios=3, steps=2, threads=2)
    expected = cli("faults", "--scenarios", "3", "--steps", "2", "--threads", "2")
    assert_json_close(study.json, expected)  # no timings in it
    assert study.scenarios == 3 and study.strategies == [s["name"] for s in expected["strategies"]]
    assert study.completed.shape == (3, 5) and study.steps.shape == (3, 5)
    assert study.walks_completed == {s["name"]: s["walks_completed"] for s in expected["strategies"]}
    assert list(study.completed.sum(axis=0)) == [s["walks_completed"] for s in expected["strategies"]]
    assert list(study.steps.sum(axis=0)) == [s["steps_completed"] for s in expected["strategies"]]
    assert set(study.timings) == {"design_s", "simulate_s", "detect_s", "wall_s"}


def test_faults_keywords_choose_the_strategies(cli):
    study = bipedlqr.faults(scenarios=2, steps=2, strategies=["none", "switch"], seed=7, threads=1)
    assert study.strategies == ["none", "switch"] and study.completed.shape == (2, 2)
    expected = cli("faults", "--scenarios", "2", "--steps", "2", "--strategies", "none,switch", "--seed", "7",
                   "--threads", "1")
    assert_json_close(study.json, expected)


def test_tune_agrees_with_the_command_line(cli, tmp_path):
    r = bipedlqr.tune(tune="gamma", max_evals=5)
    history = tmp_path / "history.csv"
    expected = cli("tune", "--tune", "gamma", "--max-evals", "5", "--quiet", "--history", str(history))
    assert_json_close(r.json, expected, skip=TIMINGS)
    assert not r.stopped and r.evaluations == expected["evaluations"] == 5
    assert r.gamma == expected["weights"]["gamma"] and r.weights["gamma"] == r.gamma
    assert r.parameter_names == ["gamma"] and r.parameters == expected["parameters"]
    assert r.objective == expected["objective_best"] and r.feasible == expected["feasible"]
    assert r.x_best.shape == (1,) and r.x_best[0] == pytest.approx(np.log10(r.gamma), abs=1e-12)
    assert r.K.shape == (5, 10) and np.array_equal(r.K, np.array(expected["K"]))
    h = r.history
    assert h["x"].shape == (5, 1) and h["objective"].shape == (5,) and h["constraints"].shape == (5, 0)
    assert list(h["evaluation"]) == [1, 2, 3, 4, 5] and h["objective"].min() == r.objective
    assert r.history_csv() == history.read_text()
    assert "<svg" in r.convergence_svg()


def test_tune_under_a_constraint_agrees_with_the_command_line(cli):
    keywords = dict(tune="gamma", max_evals=4, torque_limit=300, scenario=["variant=right_ssp,label=a",
                                                                           "variant=left_ssp,weight=2"])
    r = bipedlqr.tune(**keywords)
    expected = cli("tune", "--tune", "gamma", "--max-evals", "4", "--torque-limit", "300", "--scenario",
                   "variant=right_ssp,label=a", "--scenario", "variant=left_ssp,weight=2", "--quiet")
    assert_json_close(r.json, expected, skip=TIMINGS)
    assert r.algorithm == expected["algorithm"] and set(r.constraints) == set(expected["constraints"])
    assert r.history["constraints"].shape[1] == len(r.constraints) > 0


def test_tune_with_differential_evolution_agrees_with_the_command_line(cli):
    r = bipedlqr.tune(tune="gamma,q", q_grouping="shared", algorithm="DE", population=5, max_evals=15,
                      mutation=0.7, crossover=0.5, seed=3, threads=2)
    expected = cli("tune", "--tune", "gamma,q", "--q-grouping", "shared", "--algorithm", "DE", "--population", "5",
                   "--max-evals", "15", "--mutation", "0.7", "--crossover", "0.5", "--seed", "3", "--threads", "2",
                   "--quiet")
    assert_json_close(r.json, expected, skip=TIMINGS)
    assert r.algorithm.startswith("DE/rand/1/bin (population 5, F 0.7, CR 0.5)")
    assert len(r.history["objective"]) == 15 and r.objective <= r.history["objective"][0]
    with pytest.raises(ValueError, match="at least 4"):
        bipedlqr.tune(algorithm="DE", population=3, max_evals=4)


def test_progress_is_called_with_increasing_evaluations():
    events, callers = [], set()

    def progress(event):
        events.append(event)
        callers.add(threading.get_ident())

    r = bipedlqr.tune(tune="gamma", max_evals=8, progress=progress)
    assert events, "the callback was not called"
    assert callers == {threading.get_ident()}  # in the calling thread, never the tuner's
    assert set(events[0]) == {"evaluations", "budget", "best_objective", "best_gamma", "best_feasible", "elapsed_s"}
    counts = [e["evaluations"] for e in events]
    assert counts == sorted(set(counts))  # strictly increasing
    assert counts[-1] == r.evaluations and all(e["budget"] == 8 for e in events)
    assert events[-1]["best_objective"] == r.objective and events[-1]["best_gamma"] == r.gamma


def test_tune_in_another_thread_calls_progress_there():
    callers, results = set(), []

    def worker():
        results.append(bipedlqr.tune(tune="gamma", max_evals=4,
                                     progress=lambda event: callers.add(threading.get_ident())))
        results.append(threading.get_ident())

    t = threading.Thread(target=worker)
    t.start()
    t.join()
    assert results[0].evaluations == 4 and callers == {results[1]}


def test_progress_that_raises_stops_the_tuner():
    calls = []

    def progress(event):
        calls.append(event["evaluations"])
        if len(calls) == 2:
            raise RuntimeError("enough of that")

    with pytest.raises(RuntimeError, match="enough of that"):
        bipedlqr.tune(tune="gamma", max_evals=10000, xtol_rel=0, ftol_rel=0, algorithm="GN_CRS2_LM",
                      progress=progress)
    assert len(calls) == 2  # not called again once it raised
    with pytest.raises(TypeError, match="progress must be a callable"):
        bipedlqr.tune(max_evals=2, progress=5)


@pytest.mark.parametrize("with_progress", [False, True])
def test_ctrl_c_stops_tune_with_the_result_so_far(with_progress):
    budget = 1000000
    events = []
    # Interrupts the main thread, as Ctrl-C does, while tune runs there.
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt) as caught:
            bipedlqr.tune(tune="gamma", algorithm="GN_CRS2_LM", max_evals=budget, xtol_rel=0, ftol_rel=0,
                          progress=events.append if with_progress else None)
    finally:
        timer.cancel()
    result = caught.value.result
    assert isinstance(result, bipedlqr.TuneResult)
    assert result.stopped and result.json["stopped"] is True
    assert result.result == "FORCED_STOP"
    assert 1 <= result.evaluations < budget
    assert result.objective <= result.objective_start
    # The tuner is gone: another run starts and ends normally.
    assert not bipedlqr.tune(tune="gamma", max_evals=2).stopped


def test_bad_keywords_raise_value_error():
    # The command's --json and its files are not keywords.
    for function, keyword in [(bipedlqr.walk, "json"), (bipedlqr.walk, "csv"), (bipedlqr.walk, "svg"),
                              (bipedlqr.faults, "json"), (bipedlqr.faults, "svg"), (bipedlqr.tune, "json"),
                              (bipedlqr.tune, "history"), (bipedlqr.tune, "out"), (bipedlqr.tune, "svg"),
                              (bipedlqr.tune, "quiet"), (bipedlqr.tune, "progress_every")]:
        with pytest.raises(ValueError, match=f"unknown keyword '{keyword}'"):
            function(**{keyword: True})
    with pytest.raises(ValueError, match="unknown keyword 'fault'"):  # the study draws its own
        bipedlqr.faults(fault=["free:left_knee@0.3"])
    with pytest.raises(ValueError, match="--steps"):
        bipedlqr.walk(steps=0)
    with pytest.raises(ValueError, match="--poincare: the step-to-step map of a supervised walk"):
        bipedlqr.walk(steps=2, fault=["free:left_knee@0.3"], poincare=True)
    with pytest.raises(ValueError, match="--strategy"):
        bipedlqr.walk(strategy="pray")
    with pytest.raises(ValueError, match="--strategies: none twice"):
        bipedlqr.faults(scenarios=2, strategies="none,none")
    with pytest.raises(ValueError, match="--scenarios"):
        bipedlqr.faults(scenarios=0)
    with pytest.raises(ValueError, match="--tune: 'nothing' is not gamma, q or r"):
        bipedlqr.tune(tune="nothing")
    with pytest.raises(ValueError, match=r"--scenario 1 \('bogus=1'\): unknown key 'bogus'"):
        bipedlqr.tune(scenario=["bogus=1"])
    with pytest.raises(ValueError, match="--max-evals"):
        bipedlqr.tune(max_evals=0)
    with pytest.raises(ValueError, match="unknown algorithm|LN_NOSUCH"):
        bipedlqr.tune(algorithm="LN_NOSUCH", max_evals=2)


def test_two_threads_walk_as_sequential_walks():
    gammas = [1e-5, 1e-7]
    sequential = [bipedlqr.walk(steps=2, gamma=g) for g in gammas]
    results = in_threads(lambda g: bipedlqr.walk(steps=2, gamma=g), gammas)
    for ours, theirs in zip(results, sequential):
        assert np.array_equal(ours.t, theirs.t) and np.array_equal(ours.x, theirs.x)
        assert np.array_equal(ours.u, theirs.u)
        assert_json_close(ours.json, theirs.json, rtol=0, skip=TIMINGS)


def test_the_studies_are_exported():
    for name in ("tune", "walk", "faults", "TuneResult", "Walk", "FaultStudy"):
        assert name in bipedlqr.__all__ and hasattr(bipedlqr, name)
    for name in bipedlqr.__all__:
        assert hasattr(bipedlqr, name), name
    for function in (bipedlqr.tune, bipedlqr.walk, bipedlqr.faults):
        keywords = function.__doc__.split("Keywords:\n")[1].splitlines()
        names = [line.split()[0].rstrip(":") for line in keywords if line.strip()]
        assert "steps" in names or "max_evals" in names
        assert not {"json", "csv", "svg", "out", "history", "quiet"} & set(names)


def test_a_walk_without_fault_tolerance_refuses_its_options():
    with pytest.raises(ValueError, match="--noise-q: only a fault-tolerant walk reads it"):
        bipedlqr.walk(steps=1, noise_q=0.01)
    with pytest.raises(ValueError, match="--min-hip-height"):
        bipedlqr.simulate(min_hip_height=-5)
