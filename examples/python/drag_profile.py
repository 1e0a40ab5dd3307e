# %% [markdown]
# # Where the drag comes from: the paper's Fig. 9 at toy scale
#
# The drag on the intruder resolved by contact angle theta (0 straight ahead,
# +pi/2 on top), F_D,theta / F_D, for a few velocities: the paper's Fig. 9 (a),
# here for one shape (S3, a disk) in a 30 d box of 600 grains instead of the
# paper's 300 d and 63000, so that it runs in well under a minute on one core.
#
#     PYTHONPATH=build/release/python python3 examples/python/drag_profile.py [OUT_DIR]
#
# writes OUT_DIR/fig9_toy.png (default OUT_DIR: runs/python-example). Each cell
# below (# %%) runs as a notebook cell in Jupyter or VS Code.

# %%
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: no display needed
import matplotlib.pyplot as plt
import numpy as np

import dragdem

out = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/python-example")
out.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# One configuration, with `--set`-style overrides; every run below shares its
# bed (poured once, then found in the cache by its bed-defining keys).

# %%
base = dragdem.Config.parse("""
[run]
name = "fig9-toy"
threads = 1
[bed]
width = 30
grains = 600
[intruder]
shape = "S3"
length_x = 6
length_y = 6
depth = 5
travel = 20
[output]
theta_bins = 12   # coarse: the surface disks alias with fine bins
progress_every = 0
""", "fig9-toy")
base.set(f"bed.cache={out / 'beds'}")
print(base.get("intruder.shape"), base.get("bed.grains"), "grains, mu =", base.get("material.mu"))

# %% [markdown]
# The runs: one per velocity, with a progress line from the callback (the GIL
# is released while the engine steps; Ctrl-C stops a run with a checkpoint).

# %%
velocities = [0.5, 1.0, 2.0, 4.0]
runs = {}
for v in velocities:
    t0 = time.time()

    def progress(p, v=v):
        print(f"\r  v = {v}: {p.travel:5.2f} d of {base.get('intruder.travel')} d", end="", flush=True)

    runs[v] = dragdem.run(base.with_overrides(f"intruder.velocity={v}"), output=out / f"v{v}", force=True,
                          progress=progress, callback_every=2)
    m = runs[v].summary["means"]["F_D"]
    print(f"\r  v = {v}: F_D = {m['mean']:.4g} ± {m['stderr']:.2g}  ({time.time() - t0:.1f} s)")

# %% [markdown]
# Each run's profile_theta.csv is a DataFrame: drag_fraction is F_D,theta / F_D
# per angular bin (it scales with the bin width).

# %%
fig, (ax_d, ax_l) = plt.subplots(1, 2, figsize=(11, 4.2), dpi=120)
colours = plt.cm.viridis(np.linspace(0, 0.9, len(velocities)))
for c, v in zip(colours, velocities):
    p = runs[v].profile
    fd = runs[v].summary["means"]["F_D"]["mean"]
    ax_d.plot(p["theta"] / np.pi, p["drag_fraction"], "o-", ms=3, color=c, label=f"v = {v}")
    ax_l.plot(p["theta"] / np.pi, p["lift"] / fd, "o-", ms=3, color=c, label=f"v = {v}")
for ax, what in [(ax_d, r"$F_{D,\theta} / F_D$"), (ax_l, r"$F_{L,\theta} / F_D$")]:
    ax.axhline(0, color="0.7", lw=0.8)
    ax.set_xlabel(r"$\theta / \pi$")
    ax.set_ylabel(what)
    ax.set_xlim(-1, 1)
ax_d.set_title("(a) drag by contact angle (S3, toy scale)")
ax_l.set_title("(b) lift by contact angle")
ax_d.legend(frameon=False)
fig.tight_layout()
png = out / "fig9_toy.png"
fig.savefig(png)
print("wrote", png)
