"""gait(), linearize(), design_lqr(), simulate() and sweep(): the command line's options as
keywords, and the same numbers as its JSON."""

import csv
import io
import subprocess
import threading

import numpy as np
import pytest

import bipedlqr
from conftest import _cli_path, assert_json_close, in_threads


def test_simulate_agrees_with_the_command_line(cli):
    run = bipedlqr.simulate(gamma=1e-7, variant="right_ssp_free_left_knee", controller="reduced")
    assert run.completed and run.failed_at is None
    assert_json_close(run.json, cli("simulate", "--gamma", "1e-7", "--variant", "right_ssp_free_left_knee",
                                    "--controller", "reduced"))


def test_faults_schedule_and_limits_as_keywords(cli):
    keywords = dict(gamma=1e-3, schedule=[0, 0.3, 0.6], fault=["free:left_knee@0.3"], torque_limit=150,
                    feedforward=True, integrator="rk4", dt=2e-4)
    run = bipedlqr.simulate(**keywords)
    assert len(run.gains) == 3 and run.gains[0].shape == (5, 10)
    assert "right_ssp_free_left_knee" in run.plant_variants
    assert np.max(np.abs(run.u)) <= 150
    assert_json_close(run.json, cli("simulate", "--gamma", "1e-3", "--schedule", "0,0.3,0.6", "--fault",
                                    "free:left_knee@0.3", "--torque-limit", "150", "--feedforward",
                                    "--integrator", "rk4", "--dt", "2e-4"))


def test_trajectory_arrays_are_views_and_match_the_csv(tmp_path):
    run = bipedlqr.simulate(gamma=1e-7)
    T, n = run.q.shape
    assert run.t.shape == (T,) and run.x.shape == (T, 2 * n) and run.u.shape == (T, 5)
    assert np.array_equal(run.x[:, :n], run.q) and np.array_equal(run.x[:, n:], run.qd)
    assert not run.x.flags.writeable and run.q.base is not None
    assert run.state_names[0] == "q:" + run.joint_names[0]
    path = tmp_path / "run.csv"
    subprocess.run([str(_cli_path()), "simulate", "--gamma", "1e-7", "--csv", str(path)], check=True,
                   capture_output=True)
    rows = list(csv.reader(io.StringIO(path.read_text())))
    table = np.array(rows[1:], dtype=float)
    assert table.shape == (T, 1 + 4 * n + 5)
    assert np.array_equal(table[:, 0], run.t)
    assert np.array_equal(table[:, 1:1 + 2 * n], run.x)
    assert np.array_equal(table[:, -5:], run.u)
    pandas = pytest.importorskip("pandas")
    frame = run.to_pandas()
    assert isinstance(frame, pandas.DataFrame) and list(frame.columns) == rows[0]
    assert np.array_equal(frame.to_numpy(), table)


def test_to_pandas_without_pandas_says_so(monkeypatch):
    import builtins
    real_import = builtins.__import__

    def no_pandas(name, *args, **kwargs):
        if name == "pandas":
            raise ImportError("no pandas here")
        return real_import(name, *args, **kwargs)

    run = bipedlqr.simulate(ssp=0.1, step=0.05)
    monkeypatch.setattr(builtins, "__import__", no_pandas)
    with pytest.raises(ImportError, match="to_pandas needs pandas"):
        run.to_pandas()
    table = bipedlqr.sweep_table([run])  # a dict of arrays without pandas
    assert isinstance(table, dict) and table["gamma"][0] == run.gamma


def test_sweep_agrees_with_the_command_line(cli):
    gammas = [1, 1e-3, 1e-7]
    runs = bipedlqr.sweep(gammas, variant="right_ssp")
    assert [r.gamma for r in runs] == gammas
    expected = cli("sweep", "--gammas", "1,1e-3,1e-7", "--variant", "right_ssp")["rows"]
    for run, row in zip(runs, expected):
        assert_json_close(run.json, row)
    table = bipedlqr.sweep_table(runs)
    assert list(table["pi_position"]) == [r.pi["position"] for r in runs]


def test_design_functions_agree_with_the_command_line(cli):
    lm = bipedlqr.linearize(variant="right_ssp_free_left_knee", at=0.3, reduced=True)
    assert lm.A.shape == (8, 8) and lm.B.shape == (8, 4)
    assert_json_close(lm.json, cli("linearize", "--variant", "right_ssp_free_left_knee", "--at", "0.3", "--reduced"))
    d = bipedlqr.design_lqr(gamma=1e-7, at=0.45, r_diag=[1, 2, 3, 4, 5])
    assert d.K.shape == (5, 10) and np.allclose(np.diag(d.R), 1e-7 * np.array([1, 2, 3, 4, 5]) / 1e-7)
    assert_json_close(d.json, cli("lqr", "--gamma", "1e-7", "--at", "0.45", "--r-diag", "1,2,3,4,5"))
    # The design's gain is the CARE of its own linear model.
    s = bipedlqr.care(d.linear.A, d.linear.B, d.Q, d.R)
    assert np.allclose(s.K, d.K, rtol=1e-9, atol=1e-9 * np.abs(d.K).max())
    g = bipedlqr.gait(phase="left", step=0.05)
    assert g.position.shape == (19, 5) and g.times[-1] == pytest.approx(0.9)
    assert_json_close(g.json, cli("gait", "--phase", "left", "--step", "0.05"))


def test_numpy_values_are_keywords_as_lists_and_numbers_are(cli):
    as_list = bipedlqr.design_lqr(q_diag=[1.0] * 10, gamma=1e-7)
    as_array = bipedlqr.design_lqr(q_diag=np.ones(10), gamma=np.float64(1e-7))
    assert np.array_equal(as_list.K, as_array.K)
    a = bipedlqr.simulate(schedule=np.linspace(0, 0.6, 3), fault=np.array(["free:left_knee@0.3"]),
                          feedforward=np.bool_(True))
    b = bipedlqr.simulate(schedule=[0, 0.3, 0.6], fault=["free:left_knee@0.3"], feedforward=True)
    assert np.array_equal(a.x, b.x)
    with pytest.raises(ValueError, match="True/False is not a value"):
        bipedlqr.simulate(gamma=np.bool_(True))
    with pytest.raises(ValueError, match="is not a number"):
        bipedlqr.simulate(gamma=type("Bad", (), {"__float__": lambda self: 1 / 0})())


def test_ctrl_c_in_a_sweep_keeps_the_runs_done():
    import _thread

    timer = threading.Timer(0.6, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt) as caught:
            bipedlqr.sweep([1e-7] * 40, integrator="rk4", dt=1e-5)  # 90 000 steps a run
    finally:
        timer.cancel()
    done = caught.value.result
    assert 0 < len(done) < 40 and all(r.completed for r in done)


def test_bad_keywords_raise_value_error():
    with pytest.raises(ValueError, match="unknown keyword 'gama'.*gamma"):
        bipedlqr.simulate(gama=1)
    with pytest.raises(ValueError, match="--gamma"):
        bipedlqr.simulate(gamma=-1)
    with pytest.raises(ValueError, match="--gamma"):
        bipedlqr.simulate(gamma=float("nan"))
    with pytest.raises(ValueError, match="a flag takes True or False"):
        bipedlqr.simulate(feedforward="yes")
    with pytest.raises(ValueError, match="True/False is not a value"):
        bipedlqr.simulate(fall_detection=False)
    with pytest.raises(ValueError, match="is not a number or text"):
        bipedlqr.simulate(gamma={"a": 1})
    with pytest.raises(ValueError, match="--variant|no variant"):
        bipedlqr.simulate(variant="right_ssp_free_nothing")
    with pytest.raises(ValueError, match="--ssp"):
        bipedlqr.sweep([1, 2], ssp=100)
    with pytest.raises(ValueError, match=r"sweep: gammas\[1\]: .*1e-30"):
        bipedlqr.sweep([1, 1e-30])
    with pytest.raises(ValueError, match="gammas is empty"):
        bipedlqr.sweep([])
    with pytest.raises(ValueError, match="--gait: /no-such/gait.toml does not exist"):
        bipedlqr.simulate(gait="/no-such/gait.toml")


def test_no_stabilizing_design_raises_no_solution():
    # Weights 1e40 apart: beyond what double precision solves (the command line exits 3).
    with pytest.raises(bipedlqr.NoSolution, match="lqr fails: the data are too badly scaled"):
        bipedlqr.design_lqr(gamma=1e-20, q_diag=[1e20] * 10)


def test_two_threads_give_the_sequential_results():
    gammas = [1e-5, 1e-8]
    sequential = [bipedlqr.simulate(gamma=g, fault=["free:left_knee@0.3"]) for g in gammas]
    assert all(len(r.t) > 100 for r in sequential)
    results = in_threads(lambda g: bipedlqr.simulate(gamma=g, fault=["free:left_knee@0.3"]), gammas)
    for ours, theirs in zip(results, sequential):
        assert np.array_equal(ours.x, theirs.x) and np.array_equal(ours.u, theirs.u)


def test_simulate_releases_the_gil():
    done = threading.Event()
    ticks = 0

    def worker():
        bipedlqr.simulate(integrator="rk4", dt=5e-6)  # 180 000 steps
        done.set()

    t = threading.Thread(target=worker)
    t.start()
    while not done.is_set():
        ticks += 1
    t.join()
    # Holding the GIL the call would leave this loop a handful of turns; released, it spins on.
    assert ticks > 10000


def test_the_example_sweep_is_reproduce_s(cli):
    """examples/gamma_sweep.py's keywords (the thesis' operating torque and fall criterion) give
    the runs of `bipedlqr reproduce`'s γ sweep (section 3; --quick: γ = 1e-6, 1e-7 at t_f = 0.9 s)."""
    rows = cli("reproduce", "--quick")["gamma_sweep_full"]
    gammas = [row["inputs"]["gamma"] for row in rows]
    assert gammas == [1e-6, 1e-7]
    runs = bipedlqr.sweep(gammas, ssp=0.9, operating_torque="thesis", min_hip_height=0.4)
    for run, row in zip(runs, rows):
        assert_json_close(run.json["inputs"], row["inputs"])
        for key in ("pi_position", "pi_velocity", "pi_position_actuated", "pi_velocity_actuated"):
            assert run.json[key] == pytest.approx(row[key], rel=1e-12)
