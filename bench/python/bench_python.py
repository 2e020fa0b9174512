#!/usr/bin/python3
"""Benchmark of the Python module bipedlqr: what a call through Python costs against the same C++
call, and care against scipy.linalg.solve_continuous_are, measured in one run.

Run from a Release build that has the module (BIPEDLQR_PYTHON) and the C++ peer:

  cmake --build build -j2 --target bipedlqr_python bench_python_peer
  PYTHONPATH=build/python /usr/bin/python3 bench/python/bench_python.py [--quick] [--peer PATH] [--cpu N]

  --quick      fewer repetitions (a smoke run; the figures are noisier)
  --peer PATH  the C++ peer (default: bench/python/bench_python_peer in the build tree the module
               was imported from)
  --cpu N      the CPU this script and the peer are pinned to (default: the one it starts on), so
               that both sides run on the same one (a VM's CPUs may differ in speed)

What it prints (every time is this thread's CPU time, time.thread_time, as the peer's: the machine
may be shared; the median over repetitions; prints figures, asserts nothing):
  1. The call overhead, Python − C++ and Python / C++: Variant.forward_dynamics of the default
     model's right_ssp on the peer's q, qd, u (one sample per call, and per sample of a batch of
     10⁴), against the peer's direct call through the same function pointer; bipedlqr.simulate()
     with defaults against the peer's make_spec(ExperimentArgs{}) + run_experiment. In rounds (7;
     --quick 2), each the peer's run then the Python side's, so that a changing load falls on both
     alike: medians over the rounds, the ratio the median of the per-round ratios, and its range.
  2. The biped's CARE (bipedlqr.linearize() with defaults, Q = I, R = γI at γ = 1, 1e-7, 1e-10):
     bipedlqr.care and the drop-in bipedlqr.solve_continuous_are against SciPy's, timed in
     interleaved rounds in this process (ratio: the median of the per-round ratios), beside the
     peer's C++ solve_care (the median over the rounds' peer runs); nres of every solution by
     nres() below, and CareSolution.nres.
  3. The same comparison on the CAREX collection (tests/data/carex) through the drop-in (which, as
     SciPy, does not check that Q is semidefinite), and a summary line.
A time ratio is ours / SciPy's: below 1 we are faster. OPENBLAS_NUM_THREADS is set to 1 here (the
peer sets it too), so that SciPy's LAPACK and ours run on one thread alike.
"""
import argparse
import json
import math
import os
import pathlib
import statistics
import subprocess
import sys
import time

os.environ["OPENBLAS_NUM_THREADS"] = "1"  # before NumPy loads OpenBLAS

import numpy as np  # noqa: E402
import scipy  # noqa: E402
import scipy.linalg  # noqa: E402

import bipedlqr  # noqa: E402

REPOSITORY = pathlib.Path(__file__).resolve().parents[2]


def nres(A, B, Q, R, P):
    """‖AᵀP + PA − PBR⁻¹BᵀP + Q‖_F / (‖Q‖_F + ‖AᵀP + PA‖_F + ‖PBR⁻¹BᵀP‖_F), every product and the
    solve with R (Gaussian elimination, partial pivoting) in np.longdouble from the double data."""
    A, B, Q, R, P = (np.asarray(M, dtype=np.longdouble) for M in (A, B, Q, R, P))
    AP = A.T @ P + P @ A
    G = (P @ B) @ solve_longdouble(R, B.T @ P)
    fro = lambda M: np.sqrt(np.sum(M * M))  # noqa: E731
    return float(fro(AP - G + Q) / (fro(Q) + fro(AP) + fro(G)))


def solve_longdouble(R, X):
    M, Y = R.copy(), X.copy()
    m = M.shape[0]
    for k in range(m):
        p = k + int(np.argmax(np.abs(M[k:, k])))
        if p != k:
            M[[k, p]], Y[[k, p]] = M[[p, k]], Y[[p, k]]
        f = M[k + 1:, k] / M[k, k]
        M[k + 1:, k:] -= np.outer(f, M[k, k:])
        Y[k + 1:] -= np.outer(f, Y[k])
    for k in reversed(range(m)):
        Y[k] = (Y[k] - M[k, k + 1:] @ Y[k + 1:]) / M[k, k]
    return Y


def median_time(f, repeats):
    t = []
    for _ in range(repeats):
        a = time.thread_time()
        f()
        t.append(time.thread_time() - a)
    return statistics.median(t)


def loop(f, calls):
    def run():
        for _ in range(calls):
            f()
    return run


def interleaved(fs, budget, rounds, slow_rounds=3):
    """Per-call seconds of each of fs, timed in interleaved rounds (each round one batch of every
    f, so that a changing load affects them alike): the median per f, and the median of the
    per-round ratios fs[i] / fs[-1]. A batch is about budget / rounds s (at least one call); where
    one call takes over 0.2 s, slow_rounds rounds."""
    first = [median_time(f, 1) for f in fs]
    if max(first) > 0.2:
        rounds = min(rounds, slow_rounds)
    calls = [max(1, int(budget / rounds / max(t, 1e-9))) for t in first]
    rows = []
    for _ in range(rounds):
        rows.append([median_time(loop(f, c), 1) / c for f, c in zip(fs, calls)])
    medians = [statistics.median(r[i] for r in rows) for i in range(len(fs))]
    ratios = [statistics.median(r[i] / r[-1] for r in rows) for i in range(len(fs) - 1)]
    return medians, ratios


def find_peer(given):
    if given:
        return pathlib.Path(given)
    # build/python/bipedlqr/__init__.py -> build/bench/python/bench_python_peer
    return pathlib.Path(bipedlqr.__file__).resolve().parents[2] / "bench" / "python" / "bench_python_peer"


def pin(cpu):
    """Pins this process (and so the peer it starts) to `cpu`, by default the CPU it runs on."""
    if cpu is None:
        with open("/proc/self/stat") as f:
            cpu = int(f.read().rsplit(")", 1)[1].split()[36])  # field 39, processor
    os.sched_setaffinity(0, {cpu})
    return cpu


def run_peer(path, quick):
    done = subprocess.run([str(path)] + (["--quick"] if quick else []), capture_output=True, text=True, check=True)
    return json.loads(done.stdout)


def call_overhead(peer_path, quick):
    """Rounds of the peer's run then the same work through the module, so that a changing load on
    a shared machine falls on both sides alike. Returns the peers' runs."""
    rounds, calls, repeats = (2, 20000, 3) if quick else (7, 50000, 5)
    peers, rows = [], []
    for _ in range(rounds):
        peer = run_peer(peer_path, quick)
        peers.append(peer)
        fd = peer["forward_dynamics"]
        f = bipedlqr.load().variant(fd["variant"]).forward_dynamics
        q, qd, u = (np.array(fd[k], dtype=float) for k in ("q", "qd", "u"))
        batch = tuple(np.tile(x, (10000, 1)) for x in (q, qd, u))
        if not rows:  # warm-up, as the peer's (a process's first simulate costs about four later ones)
            f(q, qd, u), f(*batch), bipedlqr.simulate()

        def calls_of_f():
            for _ in range(calls):
                f(q, qd, u)

        def empty_loop():
            for _ in range(calls):
                pass

        rows.append({"single": (median_time(calls_of_f, repeats) / calls, fd["ns"] * 1e-9),
                     "batch": (median_time(lambda: f(*batch), 3 * repeats) / 10000, fd["ns"] * 1e-9),
                     "simulate": (median_time(bipedlqr.simulate, repeats), peer["simulate"]["us"] * 1e-6),
                     "empty": median_time(empty_loop, repeats) / calls})
    fd, sim = peers[0]["forward_dynamics"], peers[0]["simulate"]
    agree = all(np.array_equal(f(q, qd, u), np.array(p["forward_dynamics"]["qdd"])) for p in peers)
    s = bipedlqr.simulate()

    print(f"Call overhead: Python − C++ (medians over {rounds} rounds)   Python        C++   overhead    ratio"
          "  (ratio's range)")
    for key, label, unit, scale in (("single", "forward_dynamics, one sample per call", "ns", 1e9),
                                    ("batch", "forward_dynamics, per sample of a 10⁴ batch", "ns", 1e9),
                                    ("simulate", "simulate(), defaults", "µs", 1e6)):
        python = statistics.median(r[key][0] for r in rows)
        cpp = statistics.median(r[key][1] for r in rows)
        ratios = [r[key][0] / r[key][1] for r in rows]
        print(f"  {label:46} {python * scale:10.3f} {cpp * scale:10.3f} {(python - cpp) * scale:10.3f}"
              f" {statistics.median(ratios):8.2f}  ({min(ratios):.2f}–{max(ratios):.2f})  [{unit}]")
    print(f"  ({fd['variant']}; a round: the peer ({fd['calls']} calls × median of {fd['repeats']}; "
          f"{sim['repeats']} simulates), then {calls} calls × median of {repeats}, a batch × median of "
          f"{3 * repeats}, {repeats} simulates. The Python loop alone costs "
          f"{statistics.median(r['empty'] for r in rows) * 1e9:.1f} ns a call; qdd "
          f"{'equals' if agree else 'DIFFERS FROM'} the peer's. simulate: γ = {sim['gamma']:g}, "
          f"{sim['samples']} samples, completed {sim['completed']}; Python: {s.x.shape[0]} samples, "
          f"completed {s.completed}.)")
    print()
    return peers


def biped_care(peers, quick):
    lin = bipedlqr.linearize()
    A, B = np.array(lin.A), np.array(lin.B)
    n, m = B.shape
    Q = np.eye(n)
    budget, rounds = (0.05, 5) if quick else (0.3, 15)
    print(f"The biped's CARE (bipedlqr.linearize() defaults: {n} states, {m} inputs), Q = I, R = γI; "
          "µs per solve, ratios against SciPy")
    print("       γ     C++   care  drop-in  SciPy  care/SciPy drop-in/SciPy   nres care  CareSolution.nres"
          "  nres SciPy")
    for k, c in enumerate(peers[0]["care"]):
        gamma = c["gamma"]
        cpp = statistics.median(p["care"][k]["us"] for p in peers)
        if not (math.isclose(c["a_norm"], np.linalg.norm(A), rel_tol=1e-14)
                and math.isclose(c["b_norm"], np.linalg.norm(B), rel_tol=1e-14)):
            print(f"  warning: γ = {gamma:g}: the peer's A, B are not these (‖A‖, ‖B‖ differ)")
        R = gamma * np.eye(m)
        ours = bipedlqr.care(A, B, Q, R)
        theirs = scipy.linalg.solve_continuous_are(A, B, Q, R)
        (t_care, t_drop, t_scipy), (r_care, r_drop) = interleaved(
            [lambda: bipedlqr.care(A, B, Q, R), lambda: bipedlqr.solve_continuous_are(A, B, Q, R),
             lambda: scipy.linalg.solve_continuous_are(A, B, Q, R)], budget, rounds)
        print(f"  {gamma:6g} {cpp:7.1f} {t_care * 1e6:6.1f} {t_drop * 1e6:8.1f} {t_scipy * 1e6:6.1f}"
              f" {r_care:11.3f} {r_drop:14.3f} {nres(A, B, Q, R, ours.P):11.2e} {ours.nres:18.2e}"
              f" {nres(A, B, Q, R, theirs):10.2e}")
    print()


def carex(quick):
    folder = REPOSITORY / "tests" / "data" / "carex"
    index = json.loads((folder / "index.json").read_text())
    budget, rounds = (0.05, 3) if quick else (0.3, 9)
    print("CAREX (tests/data/carex) through the drop-in bipedlqr.solve_continuous_are; µs per solve")
    print("  case                     n    m       ours      SciPy   ratio   nres ours  CareSol.nres"
          "  nres SciPy")
    rows = []
    for entry in index["cases"]:
        case = json.loads((folder / entry["file"]).read_text())
        A, B, Q, R = (np.atleast_2d(np.array(case[k], dtype=float)) for k in ("A", "B", "Q", "R"))
        n, m = B.shape
        name = f"  {case['name']:22} {n:4} {m:4}"
        try:
            ours = bipedlqr.solve_continuous_are(A, B, Q, R)
        except (bipedlqr.NoSolution, ValueError) as error:
            ours = error
        try:
            theirs = scipy.linalg.solve_continuous_are(A, B, Q, R)
        except (np.linalg.LinAlgError, ValueError) as error:
            theirs = error
        if isinstance(ours, Exception) or isinstance(theirs, Exception):
            print(f"{name}   ours: {'refused: ' + str(ours) if isinstance(ours, Exception) else 'solved'}; "
                  f"SciPy: {'refused: ' + str(theirs) if isinstance(theirs, Exception) else 'solved'}")
            continue
        (t_ours, t_scipy), (ratio,) = interleaved(
            [lambda: bipedlqr.solve_continuous_are(A, B, Q, R), lambda: scipy.linalg.solve_continuous_are(A, B, Q, R)],
            budget, rounds, 1 if quick else 3)
        ours_nres, theirs_nres = nres(A, B, Q, R, ours), nres(A, B, Q, R, theirs)
        own = bipedlqr.care(A, B, Q, R, allow_indefinite_q=True).nres
        rows.append((case["name"], ratio, ours_nres, theirs_nres))
        print(f"{name} {t_ours * 1e6:10.1f} {t_scipy * 1e6:10.1f} {ratio:7.3f} {ours_nres:11.2e} {own:13.2e}"
              f" {theirs_nres:11.2e}")
    accurate = [r for r in rows if r[2] <= r[3]]
    within = [r for r in rows if r[2] <= 2 * r[3]]
    faster = [r for r in rows if r[1] < 1]
    geomean = math.exp(statistics.fmean(math.log(r[1]) for r in rows))
    print(f"  summary: of {len(rows)} cases both solve, ours is at least as accurate in {len(accurate)}, "
          f"within 2× in {len(within)}, faster in {len(faster)}; geometric-mean time ratio {geomean:.3f}")
    for label, lost in (("less accurate than SciPy (nres)", [r for r in rows if r not in accurate]),
                        ("slower than SciPy (time ratio)", [r for r in rows if r not in faster])):
        if lost:
            print(f"  {label}: " + ", ".join(
                f"{r[0]} ({r[2]:.1e} vs {r[3]:.1e})" if "nres" in label else f"{r[0]} ({r[1]:.2f})" for r in lost))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer repetitions")
    parser.add_argument("--peer", help="the C++ peer bench_python_peer (default: in the module's build tree)")
    parser.add_argument("--cpu", type=int, help="the CPU both sides are pinned to (default: the current one)")
    args = parser.parse_args()
    cpu = pin(args.cpu)
    peer_path = find_peer(args.peer)
    if not peer_path.exists():
        sys.exit(f"bench_python: the C++ peer is not built at {peer_path} (cmake --build <build> --target "
                 "bench_python_peer, or --peer PATH)")
    print(f"bench_python: {bipedlqr.__file__}, peer {peer_path}; Python {sys.version.split()[0]}, "
          f"NumPy {np.__version__}, SciPy {scipy.__version__}; OPENBLAS_NUM_THREADS=1, pinned to CPU {cpu}"
          f"{'; --quick' if args.quick else ''}")
    print()
    peers = call_overhead(peer_path, args.quick)
    if "warning" in peers[0]:
        print(f"peer: {peers[0]['warning']}\n")
    biped_care(peers, args.quick)
    carex(args.quick)


if __name__ == "__main__":
    main()
