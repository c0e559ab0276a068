"""A notebook-style session (run it cell by cell in Jupyter, or as a script): a Kremer-Grest chain
in the thermal LB solvent, its R_g^2 over time and its centre-of-mass MSD, plotted with
matplotlib. `python chain_notebook.py [TAU_LJ]` (default 200 tau_LJ after 100 of equilibration);
writes chain_notebook.png."""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import lbmd

# %% The scene: Ahlrichs & Duenweg 1999's solvent in Lennard-Jones units on 16^3 nodes.
tau_lj = float(sys.argv[1]) if len(sys.argv) > 1 else 200.0
scene = lbmd.Scene()
system = lbmd.System(scene, beads=lbmd.Beads.kremer_grest_chain(20, 16.0, seed=1),
                     coupling=lbmd.FdtFriction(20.0, seed=2))
system.run(10_000)  # 100 tau_LJ

# %% Sample every 0.1 tau_LJ: unwrapped positions, so the centre of mass is continuous.
t, rg2, com = [], [], []
def sample(s):
    x = s.unwrapped_positions
    t.append(s.time)
    rg2.append(((x - x.mean(axis=0)) ** 2).sum(axis=1).mean())
    com.append(x.mean(axis=0))
system.run_with(int(tau_lj / scene.tau), 10, sample)
t, rg2, com = np.array(t) - t[0], np.array(rg2), np.array(com)

# %% The centre of mass's MSD over lags up to a tenth of the run, averaged over time origins.
lags = np.unique(np.logspace(0, np.log10(len(t) // 10), 30).astype(int))
msd = np.array([((com[lag:] - com[:-lag]) ** 2).sum(axis=1).mean() for lag in lags])
dt = t[1] - t[0]

# %% Plot.
fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
a.plot(t, rg2, lw=0.8)
a.axhline(rg2.mean(), color="k", ls="--", label=f"mean {rg2.mean():.2f}")
a.set(xlabel="t (tau_LJ)", ylabel="R_g^2 (sigma^2)", title="Radius of gyration")
a.legend()
b.loglog(lags * dt, msd, "o-", ms=3, label="centre of mass")
b.loglog(lags * dt, 6 * (msd[-1] / (6 * lags[-1] * dt)) * lags * dt, "k--", label="6 D t")
b.set(xlabel="lag (tau_LJ)", ylabel="MSD (sigma^2)", title="Centre-of-mass MSD")
b.legend()
fig.tight_layout()
fig.savefig("chain_notebook.png", dpi=120)
print(f"R_g^2 = {rg2.mean():.3f} sigma^2, D ~ {msd[-1] / (6 * lags[-1] * dt):.4f} sigma^2/tau_LJ; chain_notebook.png")
