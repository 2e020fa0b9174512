"""bipedlqr: LQR control of a planar biped that keeps walking when a joint actuator fails.

The model registry and a variant's generated kernels (models, load, Model, Variant), the Riccati
solvers (care, solve_continuous_are, lqr), and the command line's studies with its options as
keywords (gait, linearize, design_lqr, simulate, sweep, tune, walk, faults): keyword a_b is option
--a-b of `bipedlqr <command>`, with the same defaults and checks.

Errors: ValueError for bad input (the message names the keyword; a missing or malformed input
file is bad input too), bipedlqr.NoSolution (a RuntimeError) when no stabilizing solution exists,
TypeError for an argument of the wrong type (a string where a matrix is due).
Long calls (simulate, sweep, tune, walk, faults) run without the GIL.
"""

import numpy as _np

from . import _core
from ._core import (  # noqa: F401  (the public names)
    CareSolution,
    FaultStudy,
    Gait,
    LinearModel,
    LqrDesign,
    Model,
    NoSolution,
    Simulation,
    TuneResult,
    Variant,
    Walk,
    design_lqr,
    faults,
    gait,
    linearize,
    load,
    models,
    simulate,
    sweep,
    tune,
    walk,
)

__all__ = [
    "CareSolution", "FaultStudy", "Gait", "LinearModel", "LqrDesign", "Model", "NoSolution", "Simulation",
    "TuneResult", "Variant", "Walk",
    "care", "design_lqr", "faults", "gait", "linearize", "load", "lqr", "models", "simulate",
    "solve_continuous_are", "sweep", "sweep_table", "tune", "walk",
]


def _real_matrices(function, **matrices):
    """The matrices as NumPy arrays of at least two dimensions (a scalar is 1×1, as SciPy reads
    it), their memory order and float64 kept for a copy-free pass; complex or non-numeric data
    refused (it would be cast to its real part)."""
    arrays = []
    for name, m in matrices.items():
        if m is None:
            arrays.append(None)
            continue
        a = _np.asarray(m)
        if _np.iscomplexobj(a):
            raise ValueError(f"{function}: {name} is complex; only real equations are solved")
        if a.dtype.kind not in "biuf":
            raise ValueError(f"{function}: {name} is not an array of numbers (dtype {a.dtype})")
        arrays.append(_np.atleast_2d(a))
    return arrays


def care(A, B, Q, R, N=None, *, method="auto", balanced=True, refine=True, allow_indefinite_q=False,
         axis_tolerance=None):
    A, B, Q, R, N = _real_matrices("care", A=A, B=B, Q=Q, R=R, N=N)
    return _core.care(A, B, Q, R, N, method=method, balanced=balanced, refine=refine,
                      allow_indefinite_q=allow_indefinite_q, axis_tolerance=axis_tolerance)


def lqr(A, B, Q, R, N=None, *, method="auto"):
    A, B, Q, R, N = _real_matrices("lqr", A=A, B=B, Q=Q, R=R, N=N)
    return _core.lqr(A, B, Q, R, N, method=method)


care.__doc__ = _core.care.__doc__.split("\n", 2)[2] if _core.care.__doc__.startswith("care(") else _core.care.__doc__
lqr.__doc__ = _core.lqr.__doc__.split("\n", 2)[2] if _core.lqr.__doc__.startswith("lqr(") else _core.lqr.__doc__


def solve_continuous_are(a, b, q, r, e=None, s=None, balanced=True):
    """Drop-in for scipy.linalg.solve_continuous_are: the stabilizing solution X (n, n) of

        AᵀX + XA − (XB + S) R⁻¹ (BᵀX + Sᵀ) + Q = 0.

    Same argument order and defaults as SciPy; e must be None or the identity (the generalized
    equation EᵀXA + AᵀXE − … is not solved); as SciPy, Q need not be positive semidefinite. Raises ValueError on bad input and bipedlqr.NoSolution
    (where SciPy raises LinAlgError) when no stabilizing solution exists. care() returns the
    solution with its diagnostics (nres, K, closed-loop eigenvalues, method).
    """
    a, b, q, r, e, s = _real_matrices("solve_continuous_are", a=a, b=b, q=q, r=r, e=e, s=s)
    if e is not None and (e.shape != a.shape or not _np.array_equal(e, _np.eye(a.shape[0]))):
        raise ValueError("solve_continuous_are: only e = None (or the identity) is supported, "
                         "not a generalized E")
    return care(a, b, q, r, s, balanced=balanced, allow_indefinite_q=True).P


def _frame(columns, data):
    try:
        import pandas as pd
    except ImportError as error:  # pandas is optional
        raise ImportError("to_pandas needs pandas (Debian: python3-pandas); the arrays themselves "
                          "need nothing") from error
    frame = pd.DataFrame(_np.asarray(data), columns=columns)
    return frame


def _simulation_to_pandas(self):
    """The trajectory as a pandas DataFrame: time, q:<joint>…, qd:<joint>…, r:<joint>…, rd:<joint>…,
    u:<joint>… (the columns of `bipedlqr simulate --csv`). Needs pandas."""
    joints = self.joint_names
    columns = (["time"] + ["q:" + j for j in joints] + ["qd:" + j for j in joints]
               + ["r:" + j for j in joints] + ["rd:" + j for j in joints]
               + ["u:" + j for j in self.input_names])
    data = _np.column_stack([self.t, self.x, self.reference, self.u])
    return _frame(columns, data)


Simulation.to_pandas = _simulation_to_pandas


def _walk_to_pandas(self):
    """The walk as a pandas DataFrame with the columns of `bipedlqr walk --csv` (Walk.columns):
    time_s, step, phase, stance_foot_x_m, then q<k>, qd<k>, r<k>, rd<k>, u<k> per coordinate. Needs
    pandas."""
    columns = self.columns
    frame = _frame(columns[4:], _np.column_stack([self.x, self.reference, self.u]))
    phases = _np.asarray(self.phases, dtype=object)
    frame.insert(0, columns[0], self.t)
    frame.insert(1, columns[1], self.step)
    frame.insert(2, columns[2], phases[self.step - 1] if len(phases) else _np.array([], dtype=object))
    frame.insert(3, columns[3], self.stance_foot_x)
    return frame


Walk.to_pandas = _walk_to_pandas


def sweep_table(runs):
    """One row per run of sweep(): gamma, completed, and the four performance indices (NaN where a
    run failed before Δ), as a dict of NumPy arrays, or a pandas DataFrame when pandas is importable."""
    keys = ["position", "velocity", "position_actuated", "velocity_actuated"]
    table = {"gamma": _np.array([run.gamma for run in runs]),
             "completed": _np.array([run.completed for run in runs])}
    for key in keys:
        table["pi_" + key] = _np.array([run.pi[key] if run.pi is not None else _np.nan for run in runs])
    try:
        import pandas as pd
    except ImportError:
        return table
    return pd.DataFrame(table)
