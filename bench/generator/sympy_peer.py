#!/usr/bin/python3
"""The SymPy peer of bipedgen's right-SSP kernel: what a user would otherwise write.

Derives the same planar 5-link biped (models/leines2010.toml, right foot pinned at the origin,
relative joint angles q = (right_knee, right_hip, left_hip, right_ankle, left_knee)) with
sympy.physics.mechanics' LagrangesMethod, and emits the mass matrix M(q) and the forcing vector
F(q, q̇, u) (so that M q̈ = F) as C with SymPy's own codegen + cse. The Cholesky solve that turns
them into q̈ is written by hand in sympy_peer_solve.c, as a user would.

Usage: /usr/bin/python3 sympy_peer.py --model models/leines2010.toml --out DIR
Writes DIR/sympy_peer.c and DIR/sympy_peer.h, and prints its own wall time (the header records it
too, with SymPy's version and the operation counts of the emitted code).

Conventions (README, "Link tables" and "Coordinates and support phases"): x forward, y up; a link at
absolute angle φ points along (sin φ, −cos φ) from its upper to its lower end, i.e. a frame rotated
by φ about +z has its y axis pointing from the link's lower end to its upper end. Absolute angles:
right shank = q3, right thigh = q3+q0, torso = q3+q0+q1, left thigh = torso+q2, left shank =
left thigh+q4. Every link's CoM is `com` below its upper end (the torso's is at its upper end).
"""
import argparse
import os
import sys
import time

T_START = time.perf_counter()

import sympy as sm  # noqa: E402
import sympy.physics.mechanics as me  # noqa: E402
from sympy.utilities.codegen import C99CodeGen, codegen  # noqa: E402

try:
    import tomllib  # Python 3.11
except ImportError:  # pragma: no cover
    tomllib = None


def read_links(path):
    with open(path, "rb") as f:
        if tomllib is None:
            sys.exit("sympy_peer.py: needs Python >= 3.11 (tomllib)")
        table = tomllib.load(f)
    links = {l["name"]: l for l in table["link"]}
    for name in ("torso", "right_thigh", "right_shank", "left_thigh", "left_shank"):
        if name not in links:
            sys.exit(f"sympy_peer.py: {path}: no link '{name}' (the peer is written for the leines2010 tree)")
        for key in ("joint_at", "parent_at"):
            if key in links[name]:
                sys.exit(f"sympy_peer.py: {path}: link '{name}' sets '{key}'; the peer assumes the defaults")
    return links, float(table["model"]["gravity"])


def derive(links, gravity):
    """M(q) and F(q, q̇, u) of the right SSP, as plain SymPy expressions with numbers folded in."""
    q = me.dynamicsymbols("q0:5")
    qd = [qi.diff(me.dynamicsymbols._t) for qi in q]
    u = sm.symbols("u0:5")

    # Symbolic parameters, substituted with the link table's numbers before code generation.
    names = ["rs", "rt", "to", "lt", "ls"]
    link_of = {"rs": "right_shank", "rt": "right_thigh", "to": "torso", "lt": "left_thigh", "ls": "left_shank"}
    m = {n: sm.Symbol(f"m_{n}") for n in names}
    l = {n: sm.Symbol(f"l_{n}") for n in names}
    c = {n: sm.Symbol(f"c_{n}") for n in names}     # CoM distance from the upper end
    I = {n: sm.Symbol(f"I_{n}") for n in names}     # inertia about the CoM
    g = sm.Symbol("g")
    values = {g: gravity}
    for n in names:
        link = links[link_of[n]]
        values[m[n]] = float(link["mass"])
        values[l[n]] = float(link["length"])
        values[c[n]] = float(link["com"])
        values[I[n]] = float(link["inertia"])

    N = me.ReferenceFrame("N")
    phi = {
        "rs": q[3],
        "rt": q[3] + q[0],
        "to": q[3] + q[0] + q[1],
    }
    phi["lt"] = phi["to"] + q[2]
    phi["ls"] = phi["lt"] + q[4]
    F = {}
    for n in names:
        F[n] = me.ReferenceFrame(f"F_{n}")
        F[n].orient_axis(N, N.z, phi[n])
        F[n].set_ang_vel(N, phi[n].diff(me.dynamicsymbols._t) * N.z)

    O = me.Point("O")                   # the right foot, pinned
    O.set_vel(N, 0)
    # Stance leg and torso: upward from the lower joint (+y of the link frame).
    knee_r = O.locatenew("knee_r", l["rs"] * F["rs"].y)
    hip = knee_r.locatenew("hip", l["rt"] * F["rt"].y)
    top = hip.locatenew("top", l["to"] * F["to"].y)
    # Swing leg: downward from the hip (−y of the link frame).
    knee_l = hip.locatenew("knee_l", -l["lt"] * F["lt"].y)
    com = {
        "rs": knee_r.locatenew("G_rs", -c["rs"] * F["rs"].y),
        "rt": hip.locatenew("G_rt", -c["rt"] * F["rt"].y),
        "to": top.locatenew("G_to", -c["to"] * F["to"].y),
        "lt": hip.locatenew("G_lt", -c["lt"] * F["lt"].y),
        "ls": knee_l.locatenew("G_ls", -c["ls"] * F["ls"].y),
    }
    for P in (knee_r, hip, top, knee_l, *com.values()):
        P.set_vel(N, P.pos_from(O).dt(N))

    bodies = []
    for n in names:
        body = me.RigidBody(f"B_{n}", com[n], F[n], m[n], (me.inertia(F[n], 0, 0, I[n]), com[n]))
        body.potential_energy = m[n] * g * com[n].pos_from(O).dot(N.y)
        bodies.append(body)
    L = me.Lagrangian(N, *bodies)

    # Motor torques, each acting between the two links its joint connects (the ankle: ground–shank).
    T = {n: F[n] for n in names}
    forces = [
        (T["rs"], u[3] * N.z),                                  # right ankle
        (T["rt"], u[0] * N.z), (T["rs"], -u[0] * N.z),          # right knee
        (T["to"], u[1] * N.z), (T["rt"], -u[1] * N.z),          # right hip
        (T["lt"], u[2] * N.z), (T["to"], -u[2] * N.z),          # left hip (torso -> left thigh)
        (T["ls"], u[4] * N.z), (T["lt"], -u[4] * N.z),          # left knee
    ]
    lm = me.LagrangesMethod(L, q, forcelist=forces, frame=N)
    lm.form_lagranges_equations()
    Mq = lm.mass_matrix
    Fq = lm.forcing

    # Plain symbols for the C arguments; numbers for the parameters.
    qs = sm.symbols("q0:5")
    qds = sm.symbols("qd0:5")
    subs = {qd[i]: qds[i] for i in range(5)}
    subs.update({q[i]: qs[i] for i in range(5)})
    Mq = me.msubs(Mq, subs).xreplace(values)
    Fq = me.msubs(Fq, subs).xreplace(values)
    return Mq, Fq, qs, qds, u


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", required=True)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()

    links, gravity = read_links(args.model)
    t0 = time.perf_counter()
    Mq, Fq, qs, qds, u = derive(links, gravity)
    t1 = time.perf_counter()

    M_out = sm.MatrixSymbol("M", 5, 5)
    F_out = sm.MatrixSymbol("F", 5, 1)
    gen = C99CodeGen(project="bipedlqr-bench", cse=True)
    [(c_name, c_code), (h_name, h_code)] = codegen(
        ("sympy_peer_mass_forcing", [sm.Eq(M_out, Mq), sm.Eq(F_out, Fq)]),
        prefix="sympy_peer", header=False, empty=True, code_gen=gen,
        argument_sequence=[*qs, *qds, *u, M_out, F_out])
    t2 = time.perf_counter()

    # Operation counts of what the C compiler sees: after cse, M and F together.
    repl, red = sm.cse([*Mq, *Fq])
    ops = sm.count_ops([e for _, e in repl] + red, visual=True)
    calls = sum(int(ops.coeff(sm.Symbol(k))) for k in ("SIN", "COS"))
    total = int(sm.count_ops([e for _, e in repl] + red))
    trig = sorted({str(f) for e in [e for _, e in repl] + red for f in e.atoms(sm.sin, sm.cos)})

    os.makedirs(args.out, exist_ok=True)
    t_total = time.perf_counter() - T_START
    banner = (
        f"/* Generated by bench/generator/sympy_peer.py with SymPy {sm.__version__}"
        f" (LagrangesMethod + codegen, cse=True) from {os.path.basename(args.model)}.\n"
        f" * The peer of bipedgen's right_ssp: M(q) q'' = F(q, q', u), M row-major 5x5.\n"
        f" * Derivation {t1 - t0:.3f} s, cse + codegen {t2 - t1:.3f} s, whole script {t_total:.3f} s.\n"
        f" * count_ops after cse: {total} ({calls} sin/cos calls: {', '.join(trig)}). */\n")
    h_text = (
        banner
        + "#ifndef SYMPY_PEER_H\n#define SYMPY_PEER_H\n\n"
        + f'#define SYMPY_PEER_SYMPY_VERSION "{sm.__version__}"\n'
        + f"#define SYMPY_PEER_DERIVE_SECONDS {t1 - t0:.3f}\n"
        + f"#define SYMPY_PEER_CODEGEN_SECONDS {t2 - t1:.3f}\n"
        + f"#define SYMPY_PEER_TOTAL_SECONDS {t_total:.3f}\n"
        + f"#define SYMPY_PEER_COUNT_OPS {total}\n"
        + f"#define SYMPY_PEER_TRIG_CALLS {calls}\n\n"
        + "#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n"
        + "void sympy_peer_mass_forcing(double q0, double q1, double q2, double q3, double q4,\n"
        + "                             double qd0, double qd1, double qd2, double qd3, double qd4,\n"
        + "                             double u0, double u1, double u2, double u3, double u4,\n"
        + "                             double *M, double *F);\n\n"
        + "/* The solve a user writes by hand (sympy_peer_solve.c): Cholesky of M, then M qdd = F. */\n"
        + "void sympy_peer_cholesky_solve5(const double *M, const double *F, double *qdd);\n\n"
        + "#ifdef __cplusplus\n}\n#endif\n\n#endif\n")
    c_text = banner + '#include "sympy_peer.h"\n' + c_code.split("\n", 1)[1] if c_code.startswith("#include") else banner + c_code
    with open(os.path.join(args.out, "sympy_peer.h"), "w") as f:
        f.write(h_text)
    with open(os.path.join(args.out, "sympy_peer.c"), "w") as f:
        f.write(c_text)
    print(f"sympy_peer.py: SymPy {sm.__version__}: derivation {t1 - t0:.3f} s, cse + codegen {t2 - t1:.3f} s, "
          f"whole script {t_total:.3f} s; count_ops {total}, {calls} sin/cos calls -> {args.out}/sympy_peer.{{c,h}}")


if __name__ == "__main__":
    main()
