#!/usr/bin/env python3
"""tune --algorithm DE with its generations over MPI on this machine: evaluations per second at 1, 2
and 4 ranks (4 oversubscribed on 2 cores), against one process with 1 and 2 threads; parallel
efficiency; rank 0's share of time in MPI calls and in taking the evaluations back; and what each
generation's synchronization costs (every rank waits for the generation's slowest chunk).

  python3 bench/mpi/bench_tune_de.py [--exe build/cli/bipedlqr] [--population 20] [--max-evals 400]
                                     [--scenario integrator=rk4,dt=1e-4] [--repeats 3]

Every figure is the median of --repeats whole-process runs (wall time from outside, by this script);
the machine is shared, so the ratios to the peers measured in the same run are what to quote. Needs
mpirun (Open MPI) and a bipedlqr built with MPI."""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_mpi import FARM, median_run, mpirun  # noqa: E402


def without_wall_time(text):
    doc = json.loads(text)
    doc.pop("wall_time_s", None)
    doc["inputs"].pop("threads", None)
    return doc


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--exe", default="build/cli/bipedlqr")
    ap.add_argument("--population", type=int, default=20)
    ap.add_argument("--max-evals", type=int, default=400)
    ap.add_argument("--scenario", default="integrator=rk4,dt=1e-4")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMPI_MCA_btl="self,vader,tcp", OMPI_MCA_btl_tcp_if_include="lo",
               OMPI_MCA_oob_tcp_if_include="lo", OMPI_MCA_btl_vader_single_copy_mechanism="none")
    run = [args.exe, "tune", "--algorithm", "DE", "--population", str(args.population), "--max-evals",
           str(args.max_evals), "--scenario", args.scenario, "--json"]
    E = args.max_evals
    generations = E / args.population
    cores = os.cpu_count() or 1
    print("tune DE: population %d, %d evaluations (%.0f generations), one start, scenario %s; %d cores; "
          "median of %d runs (min–max)" % (args.population, E, generations, args.scenario, cores, args.repeats))
    rows, reference, base = [], None, None
    for label, cmd, workers in [
        ("1 process, 1 thread", run + ["--threads", "1", "--quiet"], 1),
        ("1 process, 2 threads", run + ["--threads", "2", "--quiet"], 2),
        ("mpirun -np 1, 1 thread", mpirun() + ["-np", "1"] + run + ["--mpi", "--threads", "1", "--progress-every",
                                                                   str(10 * E)], 1),
        ("mpirun -np 2, 1 thread each", mpirun() + ["-np", "2"] + run + ["--mpi", "--threads", "1",
                                                                        "--progress-every", str(10 * E)], 2),
        ("mpirun -np 4, 1 thread each", mpirun() + ["-np", "4"] + run + ["--mpi", "--threads", "1",
                                                                        "--progress-every", str(10 * E)], 4),
    ]:
        med, lo, hi, out, err = median_run(cmd, env, args.repeats)
        doc = without_wall_time(out)
        if reference is None:
            reference = doc
        farm = FARM.search(err)
        rows.append(dict(label=label, workers=workers, wall=med, lo=lo, hi=hi, rate=E / med, same=doc == reference,
                         farm=farm.groups() if farm else None))
        if base is None:
            base = rows[-1]
    print("%-30s %9s %16s %12s %8s %10s %8s %10s %s" % ("run", "wall (s)", "(min–max)", "evaluations/s", "speedup",
                                                      "efficiency", "MPI %", "taking %", "JSON"))
    for r in rows:
        speedup = r["rate"] / base["rate"]
        eff = speedup / min(r["workers"], cores)
        mpi, taking = (r["farm"][1], r["farm"][2]) if r["farm"] else ("–", "–")
        print("%-30s %9.3f %16s %12.1f %8.2f %10.2f %8s %10s %s" % (
            r["label"], r["wall"], "(%.3f–%.3f)" % (r["lo"], r["hi"]), r["rate"], speedup, eff, mpi, taking,
            "same" if r["same"] else "DIFFERS"))
    # Per generation, against the peer that uses the same 2 cores (one process, 2 threads): the time
    # beyond it, less the job's start-up (mpirun, MPI_Init on every rank), measured alone with a run
    # of one generation of 4 points.
    tiny = ["--population", "4", "--max-evals", "4", "--scenario", args.scenario, "--json", "--quiet"]
    start_mpi = median_run(mpirun() + ["-np", "2", args.exe, "tune", "--algorithm", "DE", "--mpi", "--threads", "1"]
                           + tiny, env, args.repeats)[0]
    start_one = median_run([args.exe, "tune", "--algorithm", "DE", "--threads", "2"] + tiny, env, args.repeats)[0]
    startup = start_mpi - start_one
    peer = rows[1]
    for r in rows[3:]:
        lost = r["wall"] - startup - peer["wall"]
        print("%s: %.2f of the 2-thread process's speed; %.1f ms lost per generation beyond the job's start-up "
              "(%.2f s)" % (r["label"], peer["wall"] / r["wall"], 1000 * lost / generations, startup))
    t1 = base["wall"] / E
    print("per evaluation: %.4f s on one core" % t1)


if __name__ == "__main__":
    main()
