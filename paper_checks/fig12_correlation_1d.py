"""Fig. 12: C(R) of the 1D Bird process, clustered (tau = 100, r = 0.5: d2 = 0.55) and
homogeneous (tau = 0.01, r = 0.99: d2 = 1); N = 2000, tau_c = 0.5, l = 0.4."""
from __future__ import annotations

from granukin import scenes
from granukin.langevin.plotting import save, subplots

from . import Check, Row

TITLE = "C(R) and d2 of the Bird process in 1D (Fig. 12)"

REGIMES = (("clustered", 100.0, 0.5), ("homogeneous", 0.01, 0.99))


def bird_scene(d, N, tau, r, tau_c, l, burn_in, duration, samples, observe, seed=1, dt=0.01):
    """The scene of one Bird run of section III (T_F = 1, N/L^d = 1)."""
    return {"model": "bird", "seed": seed,
            "params": {"d": d, "N": N, "tau": tau, "r": r, "dt": dt, "tau_c": tau_c, "l": l},
            "time": {"burn_in": burn_in, "duration": duration, "sample_every": duration / samples},
            "observe": observe}


def correlation_check(name, title, d, N, tau_c, l, paper_d2, size, out, burn_in, duration, R_max):
    """Run both regimes, fit d2 over the range detected above l, plot C(R)."""
    check = Check(name, title, size)
    fig, ax = subplots(figsize=(6, 4.2))
    for (regime, tau, r), d2_paper in zip(REGIMES, paper_d2):
        res = scenes.run(bird_scene(d, N, tau, r, tau_c, l, burn_in, duration, 50, {
            "correlation_integral": {"R_min": 0.01, "R_max": R_max, "points": 30}}))
        ci = res["observables"]["correlation_integral"]
        se = ci["d2_stderr"]
        tol = max(4 * se, 0.15 if regime == "clustered" else 0.05)
        check.rows.append(Row(f"d2 {regime} (tau={tau}, r={r})", ci["d2"], se, d2_paper,
                              abs(ci["d2"] - d2_paper) <= tol,
                              f"+-{tol:.2g} (4 se, or the paper's unstated fit range: the local "
                              f"slope varies by ~0.15 over a decade; fit R in "
                              f"[{ci['fit_range'][0]:.2g}, {ci['fit_range'][1]:.2g}])"))
        ax.loglog(ci["R"], ci["C"], "o", ms=3, label=f"tau={tau}, r={r}: d2={ci['d2']:.2f}")
        ax.loglog(ci["R"], ci["fit"], "k-", lw=0.8)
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
                                 burn_in=100.0, duration=50.0, R_max=125.0)
    return correlation_check("fig12_correlation_1d", TITLE, 1, 2000, 0.5, 0.4, (0.55, 1.0), size, out,
                             burn_in=500.0, duration=1000.0, R_max=500.0)
