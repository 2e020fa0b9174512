#!/usr/bin/python3
"""The SciPy peer of bench_simulate: the same closed-loop right-SSP simulation written as a user would
in Python, with NumPy and scipy.integrate.solve_ivp.

The dynamics are not the generated C++ kernels: they are ported by hand, as a Python user would, from
the README's coordinate conventions and the link table (models/leines2010.toml):
  - absolute link angles phi = T q: right shank = right_ankle, right thigh = + right_knee,
    torso = + right_hip, left thigh = torso + left_hip, left shank = left thigh + left_knee;
  - a link at absolute angle phi points along e(phi) = (sin phi, -cos phi) from its upper to its lower
    end; the stance (right) foot is the origin, the lower end of the right shank;
  - each centre of mass is a sum of alpha_cl * e(phi_l), so with M_ij = sum_c m_c alpha_ci alpha_cj
      D_abs = M * cos(phi_i - phi_j) + diag(I),
      b_abs_i = sum_j M_ij sin(phi_i - phi_j) phidot_j^2 + g sin(phi_i) sum_c m_c alpha_ci,
    and in the relative coordinates D = T^T D_abs T, b = T^T b_abs.
The port is checked against D, b and qdd that bench_simulate exports from the C++ kernels at a few
states (it exits with status 3 if they differ).

The controller u = K (r - x) with r the linear interpolation of the sampled gait (positions and
backward-difference velocities), x(0) the first sample at rest — the data come from bench_simulate
(--data FILE). One solve_ivp call over [0, t_f] per run; the wall time is the min over 3 runs (1 with
--quick or when a run takes over 2 s).

  /usr/bin/python3 scipy_peer.py --data FILE --out RESULT [--quick]
"""
import argparse
import json
import sys
import time

import numpy as np
import scipy.integrate

try:
    import tomllib  # Python >= 3.11
except ImportError:  # pragma: no cover
    tomllib = None


def load_links(path):
    if tomllib is None:
        sys.exit("scipy_peer: needs Python 3.11 (tomllib) to read the link table")
    with open(path, "rb") as f:
        table = tomllib.load(f)
    links = {link["name"]: link for link in table["link"]}
    for link in links.values():
        if "joint_at" in link or "parent_at" in link:
            sys.exit("scipy_peer: the port assumes joints at the links' ends (no joint_at/parent_at)")
    return links, table["model"].get("gravity", 9.81)


class RightSsp:
    """D(q), b(q, qd) of the five-link biped standing on its right foot, in NumPy."""

    # Absolute angles, in the order [right shank, right thigh, torso, left thigh, left shank], of the
    # coordinates q = [right_knee, right_hip, left_hip, right_ankle, left_knee].
    T = np.array([[0, 0, 0, 1, 0],
                  [1, 0, 0, 1, 0],
                  [1, 1, 0, 1, 0],
                  [1, 1, 1, 1, 0],
                  [1, 1, 1, 1, 1]], dtype=float)

    def __init__(self, links, gravity):
        rs, rt, t, lt, ls = (links[k] for k in ("right_shank", "right_thigh", "torso", "left_thigh", "left_shank"))
        L = lambda k: k["length"]
        c = lambda k: k["com"]
        # Centre of mass of each link as sum_l alpha[c, l] e(phi_l) (rows: links in the order above).
        alpha = np.array([
            [-(L(rs) - c(rs)), 0, 0, 0, 0],
            [-L(rs), -(L(rt) - c(rt)), 0, 0, 0],
            [-L(rs), -L(rt), -(L(t) - c(t)), 0, 0],
            [-L(rs), -L(rt), 0, c(lt), 0],
            [-L(rs), -L(rt), 0, L(lt), c(ls)],
        ])
        m = np.array([k["mass"] for k in (rs, rt, t, lt, ls)])
        self.inertia = np.diag([k["inertia"] for k in (rs, rt, t, lt, ls)])
        self.M = alpha.T @ (m[:, None] * alpha)
        self.G = gravity * (m @ alpha)

    def dynamics(self, q, qd):
        phi = self.T @ q
        phid = self.T @ qd
        d = phi[:, None] - phi[None, :]
        D_abs = self.M * np.cos(d) + self.inertia
        b_abs = (self.M * np.sin(d)) @ (phid * phid) + self.G * np.sin(phi)
        return self.T.T @ D_abs @ self.T, self.T.T @ b_abs


def check_port(model, checks, B):
    worst = 0.0
    for c in checks:
        q, qd, u = (np.array(c[k]) for k in ("q", "qd", "u"))
        D, b = model.dynamics(q, qd)
        qdd = np.linalg.solve(D, B @ u - b)
        D_ref = np.array(c["D"]).reshape(D.shape)
        for mine, ref in ((D, D_ref), (b, np.array(c["b"])), (qdd, np.array(c["qdd"]))):
            worst = max(worst, float(np.max(np.abs(mine - ref)) / max(1.0, float(np.max(np.abs(ref))))))
    return worst


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    with open(args.data) as f:
        data = json.load(f)

    links, gravity = load_links(data["model_toml"])
    model = RightSsp(links, gravity)
    n = len(data["coordinates"])
    if data["coordinates"] != ["right_knee", "right_hip", "left_hip", "right_ankle", "left_knee"]:
        sys.exit("scipy_peer: unexpected coordinate order %s" % data["coordinates"])
    B = np.zeros((n, len(data["input_coordinates"])))
    for a, c in enumerate(data["input_coordinates"]):
        B[c, a] = 1.0
    port_error = check_port(model, data["checks"], B)
    print("  NumPy port of D(q), b(q, qd) against the C++ kernels: max relative difference %.1e" % port_error)
    if port_error > 1e-9:
        print("scipy_peer: the NumPy model disagrees with the kernels", file=sys.stderr)
        return 3

    times = np.array(data["sample_times"])
    R = np.hstack([np.array(data["sample_position"]), np.array(data["sample_velocity"])])  # (N+1) x 2n
    N = len(times) - 1
    tf, step = data["duration"], data["step"]
    x0 = np.array(data["x0"])

    def reference(t):
        tc = min(max(t, 0.0), tf)
        k = min(int(tc // step), N - 1)
        s = min(max((tc - times[k]) / (times[k + 1] - times[k]), 0.0), 1.0)
        return (1.0 - s) * R[k] + s * R[k + 1]

    out = {"port_error": port_error, "cases": []}
    for case in data["cases"]:
        K = np.array(case["K"])

        def rhs(t, x):
            q, qd = x[:n], x[n:]
            u = K @ (reference(t) - x)
            D, b = model.dynamics(q, qd)
            return np.concatenate([qd, np.linalg.solve(D, B @ u - b)])

        # What a user would pick: the explicit default while the loop is mildly stiff, an implicit
        # method (finite-difference Jacobian, as nobody writes the analytic one by hand) when it is not.
        if case["gamma"] >= 1e-8:
            methods = [("RK45", 1e-6, 1e-8), ("LSODA", 1e-6, 1e-8)]
        else:
            methods = [("BDF", 1e-6, 1e-8), ("LSODA", 1e-6, 1e-8)]
        res = {"gamma": case["gamma"], "methods": []}
        for method, rtol, atol in methods:
            wall, runs = float("inf"), 0
            while runs < (1 if args.quick else 3):  # min of 3, or 1 run when one takes over 2 s
                t0 = time.perf_counter()
                sol = scipy.integrate.solve_ivp(rhs, (0.0, tf), x0, method=method, rtol=rtol, atol=atol)
                wall = min(wall, time.perf_counter() - t0)
                runs += 1
                if wall > 2.0:
                    break
            xf = sol.y[:, -1]
            err = float(np.max(np.abs(xf - np.array(case["x_final_reference"]))))
            print("  gamma %.0e  %-5s rtol %.0e atol %.0e: %8.3f s (min of %d), %7d rhs, %5d Jacobians, error %.2e%s"
                  % (case["gamma"], method, rtol, atol, wall, runs, sol.nfev, sol.njev, err,
                     "" if sol.success else " FAILED: " + sol.message))
            sys.stdout.flush()
            res["methods"].append({"method": method, "rtol": rtol, "atol": atol, "wall_s": wall, "runs": runs,
                                   "nfev": int(sol.nfev),
                                   "njev": int(sol.njev), "success": bool(sol.success), "x_final": xf.tolist()})
        out["cases"].append(res)
    with open(args.out, "w") as f:
        json.dump(out, f)
    return 0


if __name__ == "__main__":
    sys.exit(main())
