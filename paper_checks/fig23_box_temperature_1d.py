"""Fig. 23: box temperature T_M(m) of the 1D Bird process: constant for tau = 0.01,
r = 0.99, ~ m^-0.8 for tau = 100, r = 0.5; N = 500, tau_c = 0.5, l = 0.4, M = 12000."""
from __future__ import annotations

import numpy as np

from scenes.output import pyplot, save

from . import Check, Row
from .fig21_density_pdf_1d import box_runs

TITLE = "Box temperature T_M(m), Bird 1D (Fig. 23)"


def slope(m, T, se):
    """Weighted least-squares slope of log T against log m, and its standard error."""
    sel = np.isfinite(T) & np.isfinite(se) & (se > 0) & (T > 0)
    if sel.sum() < 2:
        return float("nan"), float("nan")
    x, y, w = np.log(m[sel]), np.log(T[sel]), (T[sel] / se[sel]) ** 2
    A = np.c_[np.ones(x.size), x]
    cov = np.linalg.inv((A * w[:, None]).T @ A)
    coef = cov @ (A * w[:, None]).T @ y
    return float(coef[1]), float(np.sqrt(cov[1, 1]))


def temperature_check(name, title, d, N, tau_c, l, M, gamma_paper, size, out, burn_in, duration,
                      verdict=True):
    """T_M(m) m/(m-1) for m >= 2 (the paper's (1/m) sum (v - <v>_m)^2 is biased by (m-1)/m
    even for independent velocities): equal to T_g in the homogeneous regime, and the slope
    of log T against log m (-gamma) in the clustered one."""
    plt = pyplot()

    check = Check(name, title, size)
    runs = box_runs(d, N, tau_c, l, M, burn_in, duration, "box_temperature")
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for regime, (tau, r, obs) in runs.items():
        res = obs["box_temperature"]
        m = res["m"].astype(float)
        sel = (m >= 2) & (res["boxes"] >= 50)
        T = res["T_unbiased"][sel]
        se = res["stderr"][sel] * m[sel] / (m[sel] - 1)
        s, ss = slope(m[sel], T, se)
        if regime == "homogeneous":
            Tg = obs["T_g"]
            z = np.abs(T - Tg["value"]) / np.hypot(se, Tg["stderr"])
            check.rows.append(Row(f"max |T_M m/(m-1) - T_g|/se, tau={tau}, r={r}", float(z.max()), None,
                                  "0 (T_M = T_g: constant)", bool(z.max() < 4) if verdict else None,
                                  f"< 4 over {z.size} values of m"))
        else:
            check.rows.append(Row(f"slope of log T_M vs log m, tau={tau}, r={r}", s, ss, -gamma_paper,
                                  None, "fit of the paper, no error given"))
        ax.errorbar(m[sel], T, se, fmt="o", ms=3, label=f"tau={tau}, r={r}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("m")
    ax.set_ylabel("T_M(m) m/(m-1)")
    ax.set_title(f"Bird {d}D, N={N}, M={M}, tau_c={tau_c}, l={l} [{size}]", fontsize=9)
    ax.legend(fontsize=8)
    check.figure = save(fig, out / f"{name}.png")
    check.notes = "boxes with m >= 2 seen at least 50 times"
    return check


def run(size, out):
    if size == "quick":
        return temperature_check("fig23_box_temperature_1d", TITLE, 1, 500, 0.5, 0.4, 12000, 0.8,
                                 size, out, 100.0, 200.0)
    return temperature_check("fig23_box_temperature_1d", TITLE, 1, 500, 0.5, 0.4, 12000, 0.8,
                             size, out, 500.0, 5000.0)
