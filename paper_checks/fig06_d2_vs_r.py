"""Fig. 6: the correlation dimension d2 against r for tau = 0.01, 2, 100, 1000 (ring,
N = 200). Claims: d2 = 1 (homogeneous) at tau = 0.01; d2 falls below 1 as tau grows and r
falls (fractal clusters).

d2 is fitted over the detected scaling window of C(R); its tolerance combines the block
standard error with the fit-range systematic (half the difference of the slopes on the two
halves of the window).
"""
from __future__ import annotations

import numpy as np

from granukin.langevin.plotting import save, subplots

from . import Check, Row
from ._ring import SIZES, TAUS, grid, tolerance

TITLE = "Fig. 6: correlation dimension d2 against r, four tau (ring, N = 200)"


def run(size, out):
    g = grid(size, str(out))
    rs = SIZES[size]["r"]
    check = Check("fig06_d2_vs_r", TITLE, size)
    for r in rs:
        d2, err, sys = g[0.01, r]["d2"]
        tol = tolerance(err, sys)
        check.rows.append(Row(f"d2(tau=0.01, r={r})", d2, err, 1.0, abs(d2 - 1) < tol,
                              f"+-{tol:.2g}: 4 x (stderr (+) fit-range systematic {sys:.2g})"))
    r_min = min(rs)
    d2, err, sys = g[TAUS[-1], r_min]["d2"]
    tol = tolerance(err, sys)
    check.rows.append(Row(f"d2(tau={TAUS[-1]}, r={r_min})", d2, err, "< 1 (fractal)", 1 - d2 > tol,
                          f"below 1 by {tol:.2g}: 4 x (stderr (+) systematic)"))
    check.figure = _plot(g, rs, out / "fig06_d2_vs_r.png")
    return check


def _plot(g, rs, path):
    fig, ax = subplots(figsize=(5, 4))
    for tau in TAUS:
        y = np.array([g[tau, r]["d2"] for r in rs])
        ax.errorbar(rs, y[:, 0], np.hypot(y[:, 1], y[:, 2]), marker="o", ms=3, capsize=2,
                    label=f"tau = {tau}")
    ax.set_xlabel("r")
    ax.set_ylabel("d2")
    ax.legend(fontsize=7)
    ax.set_title("Fig. 6 (ring, N = 200); bars: stderr (+) fit-range systematic", fontsize=8)
    return save(fig, path)
