"""Fig. 14: T_g, d2 and chi against N for the 1D Bird process (tau_c = 0.5, l = 0.4,
tau = 100, r = 0.5): a good thermodynamic limit, the values settle as N grows."""
from __future__ import annotations

import math

from granukin.langevin.plotting import save, subplots

from . import Check, Row
from ._sweep import run_axis
from .fig12_correlation_1d import bird_scene

TITLE = "T_g, d2 and chi against N, Bird 1D (Fig. 14)"


def n_dependence(name, title, d, Ns, l, size, out, burn_in, duration, R_max, verdict=True):
    """Run each N (as a sweep); the check: the two largest N agree within 4 combined standard errors
    (the claim rows; with ``verdict=False`` this size judges none of them). tau_c* is
    compared with the imposed tau_c = 0.5 in a side row (tau_c* >= tau_c: ours, which the
    paper's reasoning supports and its sentence contradicts). d2 is fitted over the same
    stated range R in [l, 8 l] at every N."""
    check = Check(name, title, size)
    rows = {"T_g": [], "d2": [], "collision_rate": [], "tau_c_measured": []}
    scene = bird_scene(d, Ns[0], 100.0, 0.5, 0.5, l, burn_in, duration, 100, {
        "T_g": True, "collision_rate": True, "tau_c_measured": True,
        "correlation_integral": {"R_min": 0.01, "R_max": R_max, "points": 30,
                                 "fit_min": l, "fit_max": 8 * l}})
    for res in run_axis(name, size, out, scene, "N", Ns):
        ci = res["correlation_integral"]
        rows["d2"].append((ci["d2"], ci["d2_stderr"]))
        for k in ("T_g", "collision_rate", "tau_c_measured"):
            rows[k].append((res[k]["value"], res[k]["stderr"]))
    for k, vals in rows.items():
        for N, (v, se) in zip(Ns, vals):
            check.rows.append(Row(f"{k} at N={N}", v, se, None, None, "listing", claim=False))
        (a, sa), (b, sb) = vals[-2], vals[-1]
        tol = 4 * math.hypot(sa, sb)
        check.rows.append(Row(f"{k}: N={Ns[-1]} minus N={Ns[-2]}", b - a, math.hypot(sa, sb),
                              "0 (N-independent)", abs(b - a) <= tol if verdict else None,
                              f"+-{tol:.2g} (4 se)" if verdict else
                              f"these N and run lengths are too small (+-{tol:.2g}: 4 se)"))
    v, se = rows["tau_c_measured"][-1]
    check.rows.append(Row(f"tau_c* - tau_c at N={Ns[-1]}", v - 0.5, se, ">= 0 (ours)", v - 0.5 >= -4 * se,
                          "not below 0 by 4 se; the paper's sentence says tau_c > tau_c*, its reasoning "
                          "supports tau_c* >= tau_c (DESIGN.md)", claim=False))
    if not verdict:
        check.notes = ("no verdict on N-independence at this size: at these N and run lengths "
                       "the differences (finite size, settling of the clusters) still reach ~4 se; "
                       "see the full size")
    fig, axes = subplots(1, 3, figsize=(10, 3.2))
    for ax, k in zip(axes, ("T_g", "d2", "collision_rate")):
        ax.errorbar(Ns, [x[0] for x in rows[k]], [x[1] for x in rows[k]], fmt="o-", ms=4)
        ax.set_xscale("log")
        ax.set_xlabel("N")
        ax.set_title(k, fontsize=9)
    fig.suptitle(f"Bird {d}D, tau=100, r=0.5, tau_c=0.5, l={l} [{size}]", fontsize=9)
    check.figure = save(fig, out / f"{name}.png")
    return check


def run(size, out):
    if size == "quick":
        return n_dependence("fig14_n_dependence_1d", TITLE, 1, [400, 800, 1600], 0.4, size, out,
                            burn_in=150.0, duration=150.0, R_max=10.0, verdict=False)
    return n_dependence("fig14_n_dependence_1d", TITLE, 1, [250, 500, 1000, 2000, 4000, 8000], 0.4,
                        size, out, burn_in=500.0, duration=1000.0, R_max=100.0)
