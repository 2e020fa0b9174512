#!/usr/bin/env python3
"""The fault study over MPI on this machine: scenarios per second at 1, 2 and 4 ranks (4 oversubscribed
on 2 cores), against one process with as many threads; parallel efficiency; the share of rank 0's time
in MPI calls, in passing the chunks' results on and in rebuilding the study; and the projected time
of a 10⁶-scenario study on 64 nodes from the measured per-scenario cost and communication volume.

  python3 bench/mpi/bench_mpi.py [--exe build/cli/bipedlqr] [--scenarios 96] [--repeats 3]

Every figure is the median of --repeats whole-process runs (wall time from outside the process, by
this script); the machine is shared, so the ratios to the peer measured in the same run are what to
quote. Needs mpirun (Open MPI) and a bipedlqr built with MPI."""
import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

FARM = re.compile(r"rank 0's ([0-9.]+) s: ([0-9.]+) % in MPI calls, ([0-9.]+) % passing results on, "
                  r"([0-9]+) bytes received")
REBUILT = re.compile(r"the study rebuilt from ([0-9]+) parts in ([0-9.]+) s")


def mpirun():
    exe = shutil.which("mpirun")
    if not exe:
        sys.exit("bench_mpi: mpirun not found (Debian: openmpi-bin)")
    flags = ["--oversubscribe"] + (["--allow-run-as-root"] if os.geteuid() == 0 else [])
    return [exe] + flags


def timed(cmd, env):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        sys.exit("bench_mpi: failed (%d): %s\n%s" % (p.returncode, " ".join(cmd), p.stderr[-2000:]))
    return wall, p.stdout, p.stderr


def median_run(cmd, env, repeats):
    runs = [timed(cmd, env) for _ in range(repeats)]
    walls = [r[0] for r in runs]
    mid = sorted(range(len(runs)), key=lambda i: walls[i])[len(runs) // 2]
    return statistics.median(walls), min(walls), max(walls), runs[mid][1], runs[mid][2]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--exe", default="build/cli/bipedlqr")
    ap.add_argument("--scenarios", type=int, default=96)
    ap.add_argument("--steps", type=int, default=4)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMPI_MCA_btl="self,vader,tcp", OMPI_MCA_btl_tcp_if_include="lo",
               OMPI_MCA_oob_tcp_if_include="lo", OMPI_MCA_btl_vader_single_copy_mechanism="none")
    study = [args.exe, "faults", "--scenarios", str(args.scenarios), "--steps", str(args.steps), "--json"]
    S = args.scenarios
    cores = os.cpu_count() or 1
    print("fault study: %d scenarios of %d steps, 5 strategies; %d cores; median of %d runs (min–max)" %
          (S, args.steps, cores, args.repeats))

    rows = []
    reference = None
    base = None
    for label, cmd, ranks in [
        ("1 process, 1 thread", study + ["--threads", "1"], 1),
        ("1 process, 2 threads", study + ["--threads", "2"], 1),
        ("mpirun -np 1, 1 thread", mpirun() + ["-np", "1"] + study + ["--mpi", "--threads", "1"], 1),
        ("mpirun -np 2, 1 thread each", mpirun() + ["-np", "2"] + study + ["--mpi", "--threads", "1"], 2),
        ("mpirun -np 4, 1 thread each", mpirun() + ["-np", "4"] + study + ["--mpi", "--threads", "1"], 4),
    ]:
        med, lo, hi, out, err = median_run(cmd, env, args.repeats)
        if reference is None:
            reference = out
        same = out == reference
        farm = FARM.search(err)
        rebuilt = REBUILT.search(err)
        rows.append(dict(label=label, ranks=ranks, wall=med, lo=lo, hi=hi, rate=S / med, same=same,
                         farm=farm.groups() if farm else None, rebuilt=rebuilt.groups() if rebuilt else None))
        if base is None:
            base = rows[-1]

    print("%-30s %9s %16s %12s %8s %10s %8s %8s %10s %s" % ("run", "wall (s)", "(min–max)", "scenarios/s",
                                                         "speedup", "efficiency", "MPI %", "pass-on %",
                                                         "rebuild %", "JSON"))
    for r in rows:
        workers = 2 if "2 threads" in r["label"] else r["ranks"]
        speedup = r["rate"] / base["rate"]
        # Efficiency over the cores the run could use (4 ranks share 2 cores).
        eff = speedup / min(workers, cores)
        mpi = pass_on = rebuild = "–"
        if r["farm"]:
            mpi, pass_on = r["farm"][1], r["farm"][2]
        if r["rebuilt"]:
            rebuild = "%.2f" % (100 * float(r["rebuilt"][1]) / r["wall"])
        print("%-30s %9.3f %16s %12.1f %8.2f %10.2f %8s %8s %10s %s" % (
            r["label"], r["wall"], "(%.3f–%.3f)" % (r["lo"], r["hi"]), r["rate"], speedup, eff, mpi, pass_on,
            rebuild, "same" if r["same"] else "DIFFERS"))

    # The model: rank 0 hands out chunks and receives every result; the ranks compute in parallel.
    #   T(N, P·c) = T₀ + N·t₁/(P·c) + N·h + N·b/B_net
    # t₁: one scenario on one core (the 1-thread process); T₀: start-up (mpirun, MPI_Init, the fault-
    # free designs: the -np 1 run's time beyond N·t₁); h: rank 0's serial cost per scenario (passing
    # results on, rebuilding the study: measured at -np 2); b: bytes per scenario received; B_net: an
    # assumed network bandwidth at rank 0. Rank 0 saturates when P·c/t₁ > 1/h.
    t1 = base["wall"] / S
    np1 = rows[2]
    T0 = max(0.0, np1["wall"] - S * t1)
    np2 = rows[3]
    wall0 = float(np2["farm"][0])
    h = (float(np2["farm"][2]) / 100 * wall0 + float(np2["rebuilt"][1])) / S
    b = int(np2["farm"][3]) / max(1, S * 0.5)  # about half the scenarios come from the other rank
    N, P = 10**6, 64
    print("\nper scenario: %.4f s on one core; rank 0's serial handling %.2e s; %.0f bytes to rank 0; start-up %.2f s"
          % (t1, h, b, T0))
    for c, bandwidth in [(2, 1.25e9), (32, 1.25e9), (32, 12.5e9)]:
        compute = N * t1 / (P * c)
        serial = N * h
        net = N * b / bandwidth
        total = T0 + compute + serial + net
        print("10⁶ scenarios on %d nodes × %d cores (network %.0f Gbit/s at rank 0): %.0f s = start %.1f + compute %.0f"
              " + rank 0 serial %.0f + transfer %.1f; rank 0 saturates above %.0f cores" % (
                  P, c, bandwidth * 8 / 1e9, total, T0, compute, serial, net, t1 / h if h > 0 else float("inf")))
    print("rank 0 holds every chunk's result until the study is rebuilt: about %.1f GB of JSON text for 10⁶ scenarios"
          % (N * b / 1e9))


if __name__ == "__main__":
    main()
