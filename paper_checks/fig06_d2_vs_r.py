"""Fig. 6: the correlation dimension d2 against r for tau = 0.01, 2, 100, 1000 (ring,
N = 200). Claims: d2 = 1 (homogeneous) at tau = 0.01; d2 falls below 1 as tau grows and r
falls (fractal clusters).

The judged d2 come from 16 independent replicas at each judged point (tau = 0.01, every
r; tau = 1000, the smallest r): fitted on the replicas' mean C(R) (pairs i != j) over the
detected scaling window, its stderr from the replicas' slopes, and the form C ~ R^d2 tested
on the window's curvature (the two half-window slopes per replica, their difference in
replica standard errors, Student t with 15 dof, :mod:`granukin.paper_checks._d2`); the
tolerance combines the stderr with the fit-range systematic (half the difference of the
half-window slopes). "Below 1" agrees where 1 - d2 exceeds 4 x (stderr (+) systematic),
disagrees where d2 - 1 does, and is undecided between. The curves drawn are the grid's (one
run a point, shared with Figs. 2, 3, 7).
"""
from __future__ import annotations

import numpy as np

from granukin.langevin.plotting import save, subplots

from . import P_MIN, Check, Row
from ._d2 import d2_row, form_row
from ._ring import SIZES, TAUS, d2_replicas, grid, tolerance

TITLE = "Fig. 6: correlation dimension d2 against r, four tau (ring, N = 200)"


def run(size, out):
    g = grid(size, str(out))
    rs = SIZES[size]["r"]
    check = Check("fig06_d2_vs_r", TITLE, size)
    homogeneous = d2_replicas(size, str(out), TAUS[0], tuple(rs))
    for r in rs:
        fit = homogeneous[r]
        check.rows.append(form_row(f"C(R) ~ R^d2 (tau={TAUS[0]}, r={r})", fit))
        check.rows.append(d2_row(f"d2(tau={TAUS[0]}, r={r})", fit, 1.0))
    r_min = min(rs)
    fit = d2_replicas(size, str(out), TAUS[-1], (r_min,))[r_min]
    check.rows.append(form_row(f"C(R) ~ R^d2 (tau={TAUS[-1]}, r={r_min})", fit))
    err, sys = fit["stderr"], fit["systematic"]
    tol = tolerance(err, sys)
    below = 1 - fit["d2"]
    agrees = True if below > tol else (False if -below > tol else None)
    if fit["p"] <= P_MIN:
        agrees = None
    lo, hi = fit["fit_range"]
    check.rows.append(Row(f"d2(tau={TAUS[-1]}, r={r_min})", fit["d2"], err, "< 1 (fractal)", agrees,
                          f"below 1 by {below:.2g} against {tol:.2g}: 4 x (stderr (+) fit-range systematic "
                          f"{sys:.2g}); fit R in [{lo:.2g}, {hi:.2g}]"))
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
