"""Fig. 4: instantaneous density profiles, homogeneous (tau = 0.01, r = 0.99) against
clustered (tau = 100, r = 0.6), N = 200 in 50 bins (4 particles per bin on average).

Measured: the index of dispersion s^2/mean of the bin counts (s^2 with ddof = 1), averaged
over snapshots. For N independent uniform particles in B bins (multinomial counts) its
expectation is exactly 1; it is well above 1 when particles cluster. Snapshots of one run
are strongly correlated (at tau = 0.01, D = T_F tau = 0.01: a particle needs ~800 time
units to cross a bin), so the standard error comes from independent replicas.
"""
from __future__ import annotations

import numpy as np

from granukin.langevin.plotting import save, subplots
from granukin.langevin.stats import mean_stderr

from . import Check, Row
from ._ring import ring

TITLE = "Fig. 4: density profiles, homogeneous and clustered (ring, N = 200)"
CASES = {"homogeneous": dict(tau=0.01, r=0.99, dt=0.001), "clustered": dict(tau=100.0, r=0.6, dt=0.01)}


def run(size, out):
    replicas = 12 if size == "quick" else 48
    duration = 50.0 if size == "quick" else 2000.0
    check = Check("fig04_density_profiles", TITLE, size)
    profiles = {}
    for name, p in CASES.items():
        per_replica = []
        for seed in range(replicas):
            o = ring(200, p["tau"], p["r"], p["dt"], 100.0, duration,
                     {"density_profile": {"bins": 50, "snapshots": 5}}, seed=40 + seed)
            prof = o["density_profile"]
            counts = prof["rho"] * (200.0 / 50)              # particles per bin
            per_replica.append(np.mean(counts.var(axis=1, ddof=1) / counts.mean(axis=1)))
        profiles[name] = (prof["x"], prof["rho"][-1])
        m, e = np.mean(per_replica), float(mean_stderr(per_replica))
        if name == "homogeneous":
            check.rows.append(Row("dispersion s^2/mean, homogeneous", m, e, 1.0, abs(m - 1) < 4 * e,
                                  f"4 stderr over {replicas} replicas (independent particles: 1)"))
        else:
            check.rows.append(Row("dispersion s^2/mean, clustered", m, e, "> 1 (clusters)",
                                  m - 1 > 4 * e, f"above 1 by 4 stderr over {replicas} replicas"))
    check.figure = _plot(profiles, out / "fig04_density_profiles.png")
    return check


def _plot(profiles, path):
    fig, axes = subplots(2, 1, figsize=(6, 5), sharex=True)
    for ax, (name, (x, rho)) in zip(axes, profiles.items()):
        ax.step(x, rho * 4, where="mid")
        ax.axhline(4, ls="--", color="k", lw=1)
        ax.set_ylabel("particles per bin")
        ax.set_title(f"{name}: tau = {CASES[name]['tau']}, r = {CASES[name]['r']}", fontsize=9)
    axes[1].set_xlabel("x")
    return save(fig, path)
