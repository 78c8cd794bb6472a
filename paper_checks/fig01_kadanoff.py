"""Fig. 1: in the Du-Li-Kadanoff model the kinetic energy per particle E = <v^2>/2 (eq.
kad_ec) and the dissipated power per particle W (eq. kad_ed) decay exponentially with N
(density N/L = 100, r = 0.99): no thermodynamic limit.

Measured: the slopes of ln E and ln W against N by weighted least squares (weights from the
block standard errors), which must be negative by more than 4 standard errors.
"""
from __future__ import annotations

import numpy as np

from granukin import scenes
from granukin.langevin.plotting import save, subplots

from . import Check, Row
from ._ring import weighted_slope

TITLE = "Fig. 1: E and W against N in the Du-Li-Kadanoff model (N/L = 100, r = 0.99)"
SIZES = {"quick": dict(N=(5, 10, 20, 40), duration=20.0),
         "full": dict(N=(5, 10, 20, 30, 40, 50, 60, 70, 80, 90), duration=400.0)}


def run(size, out):
    s = SIZES[size]
    Ns = np.array(s["N"], dtype=float)
    E, W = [], []
    for N in s["N"]:
        o = scenes.run({"model": "kadanoff", "seed": N,
                        "params": {"N": N, "L": N / 100.0, "r": 0.99, "T_wall": 1.0},
                        "time": {"burn_in": 2.0, "duration": s["duration"], "sample_every": s["duration"] / 500},
                        "observe": {"T_g": True, "W": True}})["observables"]
        E.append((0.5 * o["T_g"]["value"], 0.5 * o["T_g"]["stderr"]))
        W.append((o["W"]["value"], o["W"]["stderr"]))
    E, W = np.array(E), np.array(W)
    check = Check("fig01_kadanoff", TITLE, size)
    for name, arr in (("E", E), ("W", W)):
        b, eb = weighted_slope(Ns, np.log(arr[:, 0]), arr[:, 1] / arr[:, 0])   # Var ln y = (e/y)^2
        check.rows.append(Row(f"d ln {name} / dN", b, eb, "< 0 (exponential decay)", b < -4 * eb,
                              "negative by 4 stderr"))
    check.figure = _plot(Ns, E, W, out / "fig01_kadanoff.png")
    return check


def _plot(Ns, E, W, path):
    fig, ax = subplots(figsize=(5, 4))
    ax.errorbar(Ns, E[:, 0], E[:, 1], fmt="o-", ms=4, label="E (kinetic energy per particle)")
    ax.errorbar(Ns, W[:, 0], W[:, 1], fmt="s-", ms=4, label="W (dissipated power per particle)")
    ax.set_yscale("log")
    ax.set_xlabel("N")
    ax.legend(fontsize=8)
    ax.set_title("Du-Li-Kadanoff, N/L = 100, r = 0.99", fontsize=9)
    return save(fig, path)
