"""Fig. 12: C(R) of the 1D Bird process, clustered (tau = 100, r = 0.5: d2 = 0.55) and
homogeneous (tau = 0.01, r = 0.99: d2 = 1); N = 2000, tau_c = 0.5, l = 0.4.

C(R) counts the pairs i != j. d2 is the slope over the one-decade window above l that is
closest to a line (the paper states no range), judged with 4 x (block stderr (+) fit-range
systematic), and the power-law form over that window by its curvature (paper_checks._d2);
where the form is rejected d2 is not judged (it depends on the window). The clustered
numbers are judged at the paper's N only (the quick size runs a smaller N).
In the homogeneous regime the positions barely move during a run (D = T_F tau = 0.01), so
its blocks sample nearly one configuration: the scatter of d2 over independent uniform
configurations of the same N, L and window (seed 0) is a measured systematic there.
"""
from __future__ import annotations

import math

import numpy as np

from granukin.langevin import spatial as S
from granukin.langevin.bird import Bird
from granukin.langevin.plotting import save, subplots

from . import Check
from ._d2 import d2_fit, d2_row, form_row, pair_rows

TITLE = "C(R) and d2 of the Bird process in 1D (Fig. 12)"

REGIMES = (("clustered", 100.0, 0.5), ("homogeneous", 0.01, 0.99))


def bird_scene(d, N, tau, r, tau_c, l, burn_in, duration, samples, observe, seed=1, dt=0.01):
    """The scene of one Bird run of section III (T_F = 1, N/L^d = 1)."""
    return {"model": "bird", "seed": seed,
            "params": {"d": d, "N": N, "tau": tau, "r": r, "dt": dt, "tau_c": tau_c, "l": l},
            "time": {"burn_in": burn_in, "duration": duration, "sample_every": duration / samples},
            "observe": observe}


def uniform_sd(d, N, R, fit_range, configurations=64, seed=0):
    """Standard deviation of d2 over independent uniform configurations (N points on the
    torus of side N^(1/d)), fitted over ``fit_range``."""
    L = float(N) ** (1.0 / d)
    rng = np.random.default_rng(seed)
    d2 = [S.fit_d2(R, S.correlation_integral(rng.uniform(0, L, (N, d)) if d > 1 else rng.uniform(0, L, N),
                                             L, R), fit_range)[0] for _ in range(configurations)]
    return float(np.std(d2, ddof=1))


def correlation_check(name, title, d, N, tau_c, l, paper_d2, size, out, burn_in, duration, R_max,
                      paper_N):
    """Run both regimes, fit d2 over the range detected above l, plot C(R). The clustered
    numbers are judged at the paper's N only; the homogeneous d2 = d at any N."""
    check = Check(name, title, size)
    why_not = None if N == paper_N else f"N = {N} is not the paper's N = {paper_N}"
    fig, ax = subplots(figsize=(6, 4.2))
    R = S.log_grid(0.01, R_max, 30)
    for (regime, tau, r), d2_paper in zip(REGIMES, paper_d2):
        sim = Bird(d=d, N=N, L=float(N) ** (1.0 / d), tau=tau, r=r, dt=0.01, tau_c=tau_c, l=l,
                   rng=np.random.SeedSequence(1))
        fit = d2_fit(R, pair_rows(sim, R, burn_in, duration, 50), R_floor=l)
        skip = why_not if regime == "clustered" else None
        if regime == "homogeneous" and math.isfinite(fit["d2"]):
            sd = uniform_sd(d, N, R, fit["fit_range"])
            fit = {**fit, "stderr": math.hypot(fit["stderr"], sd)}
            note = f"stderr (+) sd {sd:.2g} of d2 over 64 uniform configurations"
        else:
            note = ""
        check.rows.append(form_row(f"C ~ R^d2, {regime} (tau={tau}, r={r})", fit, why_not=skip))
        check.rows.append(d2_row(f"d2 {regime} (tau={tau}, r={r})", fit, d2_paper, why_not=skip, note=note))
        ax.loglog(R, fit["C"], "o", ms=3, label=f"tau={tau}, r={r}: d2={fit['d2']:.2f}")
        lo, hi = fit["fit_range"]
        sel = (R >= lo) & (R <= hi)
        if sel.sum() >= 2:
            p = np.polyfit(np.log(R[sel]), np.log(fit["C"][sel]), 1)
            ax.loglog(R[sel], np.exp(np.polyval(p, np.log(R[sel]))), "k-", lw=0.8)
    ax.axvline(l, ls=":", c="gray")
    ax.set_xlabel("R")
    ax.set_ylabel("C(R)")
    ax.set_title(f"Bird {d}D, N={N}, tau_c={tau_c}, l={l} [{size}]", fontsize=9)
    ax.legend(fontsize=8)
    check.figure = save(fig, out / f"{name}.png")
    check.notes = ("d2 is the slope over the one-decade window above l that is closest to a "
                   "line; the paper does not state its range")
    return check


def run(size, out):
    if size == "quick":
        return correlation_check("fig12_correlation_1d", TITLE, 1, 500, 0.5, 0.4, (0.55, 1.0), size, out,
                                 burn_in=100.0, duration=50.0, R_max=125.0, paper_N=2000)
    return correlation_check("fig12_correlation_1d", TITLE, 1, 2000, 0.5, 0.4, (0.55, 1.0), size, out,
                             burn_in=500.0, duration=1000.0, R_max=500.0, paper_N=2000)
