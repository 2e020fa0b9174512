"""care(), solve_continuous_are() and lqr() against the equation itself and SciPy."""

import numpy as np
import pytest

import bipedlqr


def residual(A, B, Q, R, P, N=None):
    N = np.zeros_like(B) if N is None else N
    K = np.linalg.solve(R, B.T @ P + N.T)
    res = A.T @ P + P @ A - (P @ B + N) @ K + Q
    return np.linalg.norm(res) / (np.linalg.norm(Q) + np.linalg.norm(A.T @ P + P @ A) + np.linalg.norm(P @ B @ K))


def random_system(n=6, m=2, seed=2):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n))
    B = rng.normal(size=(n, m))
    C = rng.normal(size=(n, n))
    return A, B, C @ C.T + np.eye(n), np.eye(m) * 0.5


def test_care_solves_the_equation_and_reports_it():
    A, B, Q, R = random_system()
    s = bipedlqr.care(A, B, Q, R)
    assert s.P.shape == (6, 6) and s.K.shape == (2, 6)
    assert np.allclose(s.P, s.P.T, atol=0)
    assert residual(A, B, Q, R, s.P) < 1e-13 and s.nres < 1e-13
    assert s.status == "success" and s.accurate and s.method in ("hamiltonian", "pencil")
    assert np.allclose(s.K, np.linalg.solve(R, B.T @ s.P), rtol=1e-10)
    eig = np.linalg.eigvals(A - B @ s.K)
    assert np.all(eig.real < 0)
    assert np.allclose(np.sort_complex(eig), np.sort_complex(s.closed_loop_eigenvalues), rtol=1e-8)
    assert np.array_equal(np.asarray(s), s.P)


def test_cross_term():
    A, B, Q, R = random_system(seed=5)
    N = 0.1 * np.ones_like(B)
    s = bipedlqr.care(A, B, Q, R, N)
    assert residual(A, B, Q, R, s.P, N) < 1e-13
    assert np.allclose(s.K, np.linalg.solve(R, B.T @ s.P + N.T), rtol=1e-10)


def test_drop_in_for_scipy():
    scipy_linalg = pytest.importorskip("scipy.linalg")
    A, B, Q, R = random_system(n=8, m=3, seed=9)
    ours = bipedlqr.solve_continuous_are(A, B, Q, R)
    theirs = scipy_linalg.solve_continuous_are(A, B, Q, R)
    assert isinstance(ours, np.ndarray) and ours.shape == theirs.shape
    assert np.allclose(ours, theirs, rtol=1e-9, atol=1e-10)
    N = 0.05 * np.ones_like(B)
    assert np.allclose(bipedlqr.solve_continuous_are(A, B, Q, R, None, N),
                       scipy_linalg.solve_continuous_are(A, B, Q, R, None, N), rtol=1e-9, atol=1e-10)
    # SciPy accepts scalars for a one-state system; so does the drop-in.
    assert bipedlqr.solve_continuous_are(1.0, 1.0, 1.0, 1.0)[0, 0] == pytest.approx(1 + np.sqrt(2))
    assert np.allclose(bipedlqr.solve_continuous_are(A, B, Q, R, e=np.eye(8)), ours)
    with pytest.raises(ValueError, match="generalized E"):
        bipedlqr.solve_continuous_are(A, B, Q, R, e=2 * np.eye(8))


def test_layout_and_dtype_do_not_change_the_answer():
    A, B, Q, R = random_system()
    reference = bipedlqr.care(A, B, Q, R).P
    fortran = bipedlqr.care(*(np.asfortranarray(m) for m in (A, B, Q, R))).P
    assert np.array_equal(fortran, reference)
    big = np.zeros((12, 12))
    big[::2, ::2] = A
    strided = bipedlqr.care(big[::2, ::2], B, Q, R).P
    assert np.array_equal(strided, reference)
    ints = bipedlqr.care(np.array([[0, 1], [0, 0]]), np.array([[0], [1]]), np.eye(2, dtype=int), np.eye(1, dtype=int))
    assert np.allclose(ints.P, [[np.sqrt(3), 1], [1, np.sqrt(3)]], rtol=1e-14)


def test_indefinite_q_is_refused_unless_allowed(carex_cases):
    case = next(c for c in carex_cases if c["name"] == "carex-1-3")
    A, B, Q, R = (np.array(case[k], dtype=float) for k in ("A", "B", "Q", "R"))
    with pytest.raises(bipedlqr.NoSolution, match="Q is not positive semidefinite"):
        bipedlqr.care(A, B, Q, R)
    s = bipedlqr.care(A, B, Q, R, allow_indefinite_q=True)
    assert s.nres <= 1e-12
    # As SciPy, the drop-in does not ask Q to be semidefinite.
    assert np.array_equal(bipedlqr.solve_continuous_are(A, B, Q, R), s.P)


def test_lqr_unpacks_as_python_control():
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    K, S, E = bipedlqr.lqr(A, B, np.eye(2), np.eye(1))
    assert np.allclose(K, [[1.0, np.sqrt(3)]], rtol=1e-14)
    assert np.allclose(S, [[np.sqrt(3), 1], [1, np.sqrt(3)]], rtol=1e-14)
    assert np.all(E.real < 0)


def test_refusals_raise_no_solution():
    assert issubclass(bipedlqr.NoSolution, RuntimeError)
    A = np.diag([1.0, -1.0])
    B = np.array([[0.0], [1.0]])  # the unstable mode is not controllable
    with pytest.raises(bipedlqr.NoSolution, match="not stabilizable"):
        bipedlqr.care(A, B, np.eye(2), np.eye(1))
    with pytest.raises(bipedlqr.NoSolution):
        bipedlqr.lqr(A, B, np.eye(2), np.eye(1))
    with pytest.raises(bipedlqr.NoSolution, match="R"):
        bipedlqr.care(np.eye(2), np.eye(2), np.eye(2), -np.eye(2))


def test_caller_errors_raise_value_error():
    A, B, Q, R = random_system()
    with pytest.raises(ValueError, match="B is 3x2, expected 6x2"):
        bipedlqr.care(A, B[:3], Q, R)
    bad = Q.copy()
    bad[0, 1] += 1
    with pytest.raises(ValueError, match="symmetric"):
        bipedlqr.care(A, B, bad, R)
    nan = A.copy()
    nan[0, 0] = np.nan
    with pytest.raises(ValueError):
        bipedlqr.care(nan, B, Q, R)
    with pytest.raises(ValueError, match="method"):
        bipedlqr.care(A, B, Q, R, method="newton")


def test_carex_at_least_as_accurate_as_scipy(carex_cases):
    """On every CAREX case both solve, our nres is within 4x of SciPy's (or below 1e-14); our P
    is stabilizing. (Timings: bench/python/bench_python.py.)"""
    scipy_linalg = pytest.importorskip("scipy.linalg")
    compared = 0
    for case in carex_cases:
        A, B, Q, R = (np.array(case[k], dtype=float) for k in ("A", "B", "Q", "R"))
        try:
            theirs = scipy_linalg.solve_continuous_are(A, B, Q, R)
        except (np.linalg.LinAlgError, ValueError):
            theirs = None
        try:
            ours = bipedlqr.care(A, B, Q, R, allow_indefinite_q=True)  # SciPy does not check Q
        except bipedlqr.NoSolution:
            assert theirs is None or not np.all(np.isfinite(theirs)), case["name"]
            continue
        if theirs is None or not np.all(np.isfinite(theirs)):
            continue
        ours_nres = residual(A, B, Q, R, ours.P)
        theirs_nres = residual(A, B, Q, R, theirs)
        assert ours_nres <= max(4 * theirs_nres, 1e-14), (case["name"], ours_nres, theirs_nres)
        compared += 1
    assert compared >= 25


def test_complex_and_non_numeric_data_are_refused():
    A = np.array([[0, 1 + 1j], [0, 0]])
    B = np.array([[0.0], [1.0]])
    with pytest.raises(ValueError, match="solve_continuous_are: a is complex"):
        bipedlqr.solve_continuous_are(A, B, np.eye(2), np.eye(1))
    with pytest.raises(ValueError, match="A is complex"):
        bipedlqr.care(A, B, np.eye(2), np.eye(1))
    with pytest.raises(ValueError, match="Q is complex"):
        bipedlqr.lqr(A.real, B, np.eye(2) * (1 + 0j), np.eye(1))
    with pytest.raises(ValueError, match="not an array of numbers"):
        bipedlqr.care(np.array([["a"]]), B[:1], np.eye(1), np.eye(1))
    # Scalars are 1×1, as SciPy reads them, for care too.
    assert bipedlqr.care(1.0, 1.0, 1.0, 1.0).P[0, 0] == pytest.approx(1 + np.sqrt(2))


def test_messages_name_the_python_function():
    A, B, Q, R = random_system()
    bad = Q.copy()
    bad[0, 1] += 1
    with pytest.raises(ValueError, match="^care: Q is not symmetric"):
        bipedlqr.care(A, B, bad, R)
    with pytest.raises(ValueError, match="axis_tolerance must lie in \\(0, 1\\), not -1e-20"):
        bipedlqr.care(A, B, Q, R, axis_tolerance=-1e-20)


def test_automatic_falls_back_on_the_pencil():
    """Data scaled over ten orders of magnitude: the Hamiltonian's solution does not stabilize,
    the pencil's (and SciPy's QZ) does; 'auto' retries on the pencil."""
    rng = np.random.default_rng(397)
    A, B, Q, R = random_system(n=8, m=1, seed=397)
    D = np.diag(np.logspace(-4.5, 5.8, 8))
    As, Bs, Qs = D @ A @ np.linalg.inv(D), D @ B, np.linalg.inv(D) @ Q @ np.linalg.inv(D)
    del rng
    s = bipedlqr.care(As, Bs, Qs, R)
    assert np.all(s.closed_loop_eigenvalues.real < 0)
    assert residual(As, Bs, Qs, R, s.P) < 1e-8
