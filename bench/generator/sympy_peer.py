#!/usr/bin/python3
"""The SymPy peer of bipedgen's right-SSP kernel: what a user would otherwise write.

Derives the same planar 5-link biped (models/leines2010.toml, right foot pinned at the origin,
relative joint angles q = (right_knee, right_hip, left_hip, right_ankle, left_knee)) with
sympy.physics.mechanics' LagrangesMethod, and emits the mass matrix M(q) and the forcing vector
F(q, q̇, u) (so that M q̈ = F) as C with SymPy's own codegen + cse. Two ways to turn them into q̈:
- the Cholesky solve a user writes by hand next to them (loops, sympy_peer_solve.c);
- the same kind of solve as bipedgen's forward_dynamics, for a like-for-like comparison: one function
  (sympy_peer_forward_dynamics) holding SymPy's cse'd M and F in locals, followed by a straight-line
  (fully unrolled) dense 5×5 LDLᵀ factorization and solve, emitted by this script.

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
import re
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


def ldlt_lines(n, m, f, out):
    """C statements of a straight-line (fully unrolled) dense LDLᵀ solve of M out = f.

    m(i, j) names the entry M_ij for j <= i (only the lower triangle is read), f(i) the right-hand
    side, out(i) the destination of q̈_i. The algorithm and its form are bipedgen's (natural pivot
    order, since M in relative coordinates is dense): d_j = M_jj − Σ_k L_jk Ld_jk with Ld_jk =
    L_jk d_k, one reciprocal per pivot, then L y = f, x = D⁻¹ y − Lᵀ x from the last row up."""
    lines = []
    ld = {}  # (i, j) -> name of Ld_ij = L_ij d_j (for j = 0 that is M_i0 itself)
    for j in range(n):
        d = m(j, j) + "".join(f" - L{j}{k}*{ld[j, k]}" for k in range(j))
        lines.append(f"const double d{j} = {d};")
        lines.append(f"const double inv_d{j} = 1.0/d{j};")
        for i in range(j + 1, n):
            if j == 0:
                ld[i, j] = m(i, j)
            else:
                ld[i, j] = f"LongDouble{i}{j}"
                lines.append(f"const double LongDouble{i}{j} = {m(i, j)}"
                             + "".join(f" - L{i}{k}*{ld[j, k]}" for k in range(j)) + ";")
            lines.append(f"const double L{i}{j} = {ld[i, j]}*inv_d{j};")
    for i in range(n):
        lines.append(f"const double y{i} = {f(i)}" + "".join(f" - L{i}{k}*y{k}" for k in range(i)) + ";")
    for i in reversed(range(n)):
        lines.append(f"const double a{i} = y{i}*inv_d{i}" + "".join(f" - L{k}{i}*a{k}" for k in range(i + 1, n)) + ";")
    lines += [f"{out(i)} = a{i};" for i in range(n)]
    return lines


def fused_forward_dynamics(c_code, n):
    """sympy_peer_forward_dynamics: the body SymPy's codegen wrote for sympy_peer_mass_forcing, with
    its outputs M[k], F[k] turned into locals (the lower triangle of M only), then the straight-line
    LDLᵀ solve. The expressions are SymPy's, character for character."""
    head = "void sympy_peer_mass_forcing("
    start = c_code.index(head)
    body_start = c_code.index("{", start) + 1
    body_end = c_code.index("\n}", body_start)
    out_re = re.compile(r"^\s*([MF])\[(\d+)\] = (.*);$")
    lower, upper, body = {}, {}, []
    for line in c_code[body_start:body_end].splitlines():
        hit = out_re.match(line)
        if not hit:
            if line.strip():
                body.append("   " + line.strip())
            continue
        which, k, rhs = hit.group(1), int(hit.group(2)), hit.group(3)
        r, c = divmod(k, n)
        if which == "F":
            body.append(f"   const double F{k} = {rhs};")
        elif c <= r:
            lower[r, c] = rhs
            body.append(f"   const double M{r}{c} = {rhs};")
        else:
            upper[c, r] = rhs
    for rc, rhs in upper.items():
        if lower.get(rc) != rhs:
            sys.exit(f"sympy_peer.py: codegen's M above the diagonal is not the transpose of M below it at {rc};"
                     " the fused peer reads the lower triangle only")
    if len(lower) != n * (n + 1) // 2 or len(upper) != n * (n - 1) // 2:
        sys.exit("sympy_peer.py: unexpected codegen output for M (the fused peer parses `M[k] = ...;` lines)")
    args = c_code[start + len(head):c_code.index(")", start)].replace(", double *M, double *F", ", double *qdd")
    body += ["   " + l for l in ldlt_lines(n, lambda i, j: f"M{i}{j}", lambda i: f"F{i}", lambda i: f"qdd[{i}]")]
    return f"void sympy_peer_forward_dynamics({args}) {{\n" + "\n".join(body) + "\n}\n"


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
        + "/* The same kind of solve as bipedgen's forward_dynamics, emitted by sympy_peer.py: a straight-line\n"
        + " * dense LDL^T of M (lower triangle) and the solve M qdd = F. */\n"
        + "void sympy_peer_ldlt_solve5(const double *M, const double *F, double *qdd);\n\n"
        + "/* qdd = M^-1 F in one function, like bipedgen's forward_dynamics: SymPy's cse'd M and F (the body\n"
        + " * of sympy_peer_mass_forcing) in locals, then the straight-line LDL^T solve. */\n"
        + "void sympy_peer_forward_dynamics(double q0, double q1, double q2, double q3, double q4,\n"
        + "                                 double qd0, double qd1, double qd2, double qd3, double qd4,\n"
        + "                                 double u0, double u1, double u2, double u3, double u4,\n"
        + "                                 double *qdd);\n\n"
        + "#ifdef __cplusplus\n}\n#endif\n\n#endif\n")
    c_text = banner + '#include "sympy_peer.h"\n' + c_code.split("\n", 1)[1] if c_code.startswith("#include") else banner + c_code
    n = Mq.shape[0]
    c_text += ("\nvoid sympy_peer_ldlt_solve5(const double *M, const double *F, double *qdd) {\n"
               + "".join(f"   {l}\n" for l in ldlt_lines(n, lambda i, j: f"M[{i * n + j}]", lambda i: f"F[{i}]",
                                                          lambda i: f"qdd[{i}]"))
               + "}\n\n" + fused_forward_dynamics(c_code, n))
    with open(os.path.join(args.out, "sympy_peer.h"), "w") as f:
        f.write(h_text)
    with open(os.path.join(args.out, "sympy_peer.c"), "w") as f:
        f.write(c_text)
    print(f"sympy_peer.py: SymPy {sm.__version__}: derivation {t1 - t0:.3f} s, cse + codegen {t2 - t1:.3f} s, "
          f"whole script {t_total:.3f} s; count_ops {total}, {calls} sin/cos calls -> {args.out}/sympy_peer.{{c,h}}")


if __name__ == "__main__":
    main()
