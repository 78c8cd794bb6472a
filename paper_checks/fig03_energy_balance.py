"""Fig. 3: the energy balance W = (T_F - T_g)/tau (eq. relazionewt) over the Fig. 2 grid.

For the scheme used (Strang splitting, exact OU map) the exact stationary identity is
W = (T_F - T_g) sinh(dt/tau)/dt; the two differ by (dt/tau)^2/6, below 2e-2 on this grid.
The figure carries x error bars, the error of T_g over tau: at tau = 0.01 the points' x is
(T_F - T_g)/tau ~ 1 with an error of the same order, which alone puts them off the line.
"""
from __future__ import annotations

import math

import numpy as np

from granukin.langevin.plotting import save, subplots

from . import Check, Row
from ._ring import DT, grid

TITLE = "Fig. 3: dissipated power W against (T_F - T_g)/tau (ring, N = 200)"


def run(size, out):
    g = grid(size, str(out))
    check = Check("fig03_energy_balance", TITLE, size)
    worst_identity, worst_balance = 0.0, 0.0
    points = []
    for (tau, r), row in g.items():
        (W, eW), (T, eT), (P, eP) = row["W"], row["T_g"], row["injected_power"]
        if r == 1.0:
            continue
        factor = math.sinh(DT[tau] / tau) / DT[tau]
        exact = (1.0 - T) * factor
        worst_identity = max(worst_identity, abs(W - exact) / math.hypot(eW, eT * factor))
        worst_balance = max(worst_balance, abs(W - P) / math.hypot(eW, eP))
        points.append((tau, (1.0 - T) / tau, W, eW, eT / tau))
    check.rows.append(Row("max |W - (T_F-T_g) sinh(dt/tau)/dt| / stderr", worst_identity, None, "0",
                          worst_identity < 4.0, "< 4 stderr at every point"))
    check.rows.append(Row("max |W - injected power| / stderr", worst_balance, None, "0",
                          worst_balance < 4.0, "< 4 stderr: two independent measurements"))
    check.figure = _plot(points, out / "fig03_energy_balance.png")
    return check


def _plot(points, path):
    fig, ax = subplots(figsize=(5, 4))
    for tau in sorted({p[0] for p in points}):
        sel = np.array([p[1:] for p in points if p[0] == tau])
        # x errors too: at tau = 0.01, T_F - T_g ~ 0.01 carries the whole error of T_g
        ax.errorbar(sel[:, 0], sel[:, 1], yerr=sel[:, 2], xerr=sel[:, 3], fmt="o", ms=4, capsize=1.5,
                    label=f"tau = {tau}")
    lim = np.array([min(p[1] for p in points) * 0.5, max(p[1] for p in points) * 2])
    ax.plot(lim, lim, "k--", lw=1, label="W = (T_F - T_g)/tau")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("(T_F - T_g)/tau")
    ax.set_ylabel("W (collisions)")
    ax.legend(fontsize=7)
    return save(fig, path)
