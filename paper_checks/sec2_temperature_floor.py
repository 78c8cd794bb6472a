"""Section II: "the measured T_g <= T_F is almost always found greater than 0.1 (and never
drops below 0.03)". The second half is Fig. 2's row (fig02_temperature_vs_r); this check
judges the first over the ring's (tau, r) grid of Figs. 2, 3, 6, 7 (paper_checks._ring.grid:
N = L = 200, T_F = 1, tau = 0.01, 2, 100, 1000; quick r = 1, 0.9, 0.7, 1000 time units a
point; full r = 1, 0.99, 0.95, 0.9, 0.8, 0.7, 0.6, 0.5, 20000 time units; the sweep's seed 7,
each point's seed spawned from it).

Each point is classified by its block standard error: above 0.1 where T_g - 0.1 > 4 se,
below where 0.1 - T_g > 4 se, undecided otherwise. The fraction of points above 0.1 then
lies between (points above)/n and 1 - (points below)/n. "Almost always" is read as at least
:data:`MOST` (nine points in ten) of the grid, the grid standing for "all the simulations
performed" (the paper does not list its points): the claim row agrees when the lower bound
reaches it, disagrees when the upper bound stays below it, and is not judged while
undecided points straddle it. The row names the points below 0.1 (where it fails). Side
rows: the fraction over r < 1 only (r = 1 is equilibrium, T_g = T_F) and T_g at each point
below or near 0.1.

Quick size (12 points): 10 above, 2 below (tau = 1000: T_g = 0.051 +- 0.001 at r = 0.9 and
0.028 +- 0.0007 at r = 0.7; the nearest above, tau = 100, r = 0.7: 0.117 +- 0.003), none
undecided: fraction 0.83 < 0.9, failed; it fails at tau = 1000 for every r < 1 (over r < 1
alone 6 of 8). The full grid adds r = 0.99, 0.95, 0.8, 0.6, 0.5, lower T_g at tau >= 100.
"""
from __future__ import annotations

import numpy as np

from granukin.langevin.plotting import save, subplots

from . import Check, K, Row
from ._ring import SIZES, TAUS, grid

TITLE = "T_g > 0.1 almost always: the fraction of the (tau, r) grid above 0.1 (ring, N = 200)"
FLOOR = 0.1
#: "almost always": at least this fraction of the grid's points
MOST = 0.9


def classify(table, keys):
    """(above, below, undecided) lists of grid keys, each decided at K standard errors."""
    above, below, undecided = [], [], []
    for key in keys:
        T, se = table[key]["T_g"]
        (above if T - FLOOR > K * se else below if FLOOR - T > K * se else undecided).append(key)
    return above, below, undecided


def fraction_row(quantity, table, keys, *, claim):
    above, below, undecided = classify(table, keys)
    n = len(keys)
    lo, hi = len(above) / n, 1 - len(below) / n
    where = ", ".join(f"tau={t:g} r={r:g} ({table[t, r]['T_g'][0]:.3f})" for t, r in sorted(below)) or "none"
    text = (f"fraction in [{lo:.3g}, {hi:.3g}] ({len(above)} above, {len(below)} below, {len(undecided)} "
            f"undecided at {K} se, of {n}); below 0.1: {where}")
    if not claim:
        return Row(quantity, lo, None, None, None, "listing; " + text, claim=False)
    if lo >= MOST:
        agrees = True
    elif hi < MOST:
        agrees = False
    else:
        agrees = None
        text = f"undecided points straddle {MOST:g} ({text})"
    return Row(quantity, lo, None, f">= {MOST:g} ('almost always')", agrees, text)


def run(size, out):
    table = grid(size, str(out))
    rs = SIZES[size]["r"]
    check = Check("sec2_temperature_floor", TITLE, size)
    keys = [(t, r) for t in TAUS for r in rs]
    check.rows.append(fraction_row("fraction of grid points with T_g > 0.1", table, keys, claim=True))
    check.rows.append(fraction_row("the same over r < 1", table, [k for k in keys if k[1] < 1], claim=False))
    for key in keys:
        T, se = table[key]["T_g"]
        if T - FLOOR <= 2 * K * se or T < 2 * FLOOR:
            check.rows.append(Row(f"T_g at tau={key[0]:g}, r={key[1]:g}", T, se, "> 0.1", None,
                                  "listing: a point below or near 0.1", claim=False))
    check.figure = _plot(table, rs, out / "sec2_temperature_floor.png")
    return check


def _plot(table, rs, path):
    fig, ax = subplots(figsize=(6, 4.2))
    for tau in TAUS:
        y = np.array([table[tau, r]["T_g"] for r in rs])
        ax.errorbar(rs, y[:, 0], K * y[:, 1], marker="o", ms=3, capsize=2, label=f"tau = {tau:g}")
    ax.axhline(FLOOR, ls="--", c="k", lw=0.8, label="0.1")
    ax.axhline(0.03, ls=":", c="gray", lw=0.8, label="0.03")
    ax.set_yscale("log")
    ax.set_xlabel("r")
    ax.set_ylabel("T_g (bars: 4 stderr)")
    ax.set_title("ring, N = 200: how often is T_g above 0.1?", fontsize=9)
    ax.legend(fontsize=7)
    return save(fig, path)
