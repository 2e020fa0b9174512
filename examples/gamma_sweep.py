# %% [markdown]
# # The thesis' γ sweep from Python
#
# R = γI, Q = I: one closed-loop run of the fully actuated right SSP per γ, for the thesis' two SSP
# durations (Leines 2010, Fig. 19 and 27; `bipedlqr reproduce`, section 3). The thesis' choices are
# keywords: its sign-flipped operating torque (`operating_torque="thesis"`) and its fall criterion
# (hip below 0.4 m). The physical operating torque is run beside it.
#
# Run it as a script (`PYTHONPATH=build/python python3 examples/gamma_sweep.py`) or cell by cell
# in an editor that knows `# %%` cells (VS Code, Spyder, Jupytext).

# %%
import numpy as np

import bipedlqr

gammas = [1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10]
ssps = [0.9, 1.8]

# %% The sweep: every option of `bipedlqr sweep` is a keyword.
tables = {}
for ssp in ssps:
    for torque in ("thesis", "inverse-dynamics"):
        runs = bipedlqr.sweep(gammas, ssp=ssp, operating_torque=torque, min_hip_height=0.4)
        tables[ssp, torque] = bipedlqr.sweep_table(runs)

# %% The table (a pandas DataFrame when pandas is installed, else a dict of arrays).
for (ssp, torque), table in tables.items():
    print(f"t_f = {ssp} s, operating torque {torque}")
    print(table)
    print()

# %% The figure, if matplotlib is installed.
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    plt = None

if plt is not None:
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharex=True)
    for (ssp, torque), table in tables.items():
        style = "-o" if torque == "thesis" else "--s"
        label = f"t_f = {ssp} s, {torque}"
        axes[0].loglog(np.asarray(table["gamma"]), np.asarray(table["pi_position"]), style, label=label)
        axes[1].loglog(np.asarray(table["gamma"]), np.asarray(table["pi_velocity"]), style, label=label)
    axes[0].set_ylabel("PI, position (deg²)")
    axes[1].set_ylabel("PI, velocity ((deg/s)²)")
    for ax in axes:
        ax.set_xlabel("γ (R = γI)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("Performance index against γ, fully actuated right SSP (thesis Fig. 19, 27)")
    fig.tight_layout()
    fig.savefig("gamma_sweep.png", dpi=120)
    print("wrote gamma_sweep.png")
