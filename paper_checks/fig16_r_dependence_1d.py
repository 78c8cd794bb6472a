"""Fig. 16: T_g, d2, chi and D against r for the 1D Bird process (N = 4000, tau_c = 0.5,
l = 0.4, tau = 100): tau_c* approaches tau_c as r decreases (clustering grows)."""
from __future__ import annotations

import math

from granukin.langevin.plotting import save, subplots

from . import Check, Row
from ._sweep import run_axis
from .fig12_correlation_1d import bird_scene

TITLE = "T_g, d2, chi and D against r, Bird 1D (Fig. 16)"


def r_dependence(name, title, d, N, l, rs, size, out, burn_in, duration, R_max):
    """One run per r (as a sweep). Verdicts on the trends the paper states or shows: from the largest to
    the smallest r, tau_c* - tau_c shrinks, and T_g and d2 fall (each by > 4 combined se).
    d2 over the stated range [l, 8 l]; D from the MSD (reported; long lags need the full size)."""
    check = Check(name, title, size)
    keys = ("T_g", "d2", "collision_rate", "tau_c_measured", "D")
    vals = {k: [] for k in keys}
    scene = bird_scene(d, N, 100.0, rs[0], 0.5, l, burn_in, duration, 200, {
        "T_g": True, "collision_rate": True, "tau_c_measured": True,
        "D": {"particles": 500, "max_lag": 0.5, "fit_from": 0.5},
        "correlation_integral": {"R_min": 0.01, "R_max": R_max, "points": 30,
                                 "fit_min": l, "fit_max": 8 * l}})
    for res in run_axis(name, size, out, scene, "r", rs):
        ci = res["correlation_integral"]
        vals["d2"].append((ci["d2"], ci["d2_stderr"]))
        for k in ("T_g", "collision_rate", "tau_c_measured", "D"):
            vals[k].append((res[k]["value"], res[k]["stderr"]))
    for k in keys:
        for r, (v, se) in zip(rs, vals[k]):
            check.rows.append(Row(f"{k} at r={r}", v, se, None, None, "listing", claim=False))
    lo, hi = 0, len(rs) - 1
    for k, words in (("tau_c_measured", "tau_c* - tau_c smaller at small r"),
                     ("T_g", "T_g lower at small r"), ("d2", "d2 lower at small r")):
        (a, sa), (b, sb) = vals[k][lo], vals[k][hi]
        diff, se = b - a, math.hypot(sa, sb)
        check.rows.append(Row(f"{k}(r={rs[hi]}) - {k}(r={rs[lo]})", diff, se, f"> 0 ({words})",
                              diff > 4 * se, "> 4 se"))
    fig, axes = subplots(1, 4, figsize=(12, 3.2))
    for ax, k in zip(axes, ("T_g", "d2", "collision_rate", "D")):
        ax.errorbar(rs, [v[0] for v in vals[k]], [v[1] for v in vals[k]], fmt="o-", ms=4)
        ax.set_xlabel("r")
        ax.set_title(k, fontsize=9)
    fig.suptitle(f"Bird {d}D, N={N}, tau=100, tau_c=0.5, l={l} [{size}]", fontsize=9)
    check.figure = save(fig, out / f"{name}.png")
    return check


def run(size, out):
    if size == "quick":
        return r_dependence("fig16_r_dependence_1d", TITLE, 1, 500, 0.4, [0.2, 0.5, 0.8, 0.95],
                            size, out, 100.0, 100.0, 10.0)
    return r_dependence("fig16_r_dependence_1d", TITLE, 1, 4000, 0.4,
                        [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99],
                        size, out, 500.0, 2000.0, 20.0)
