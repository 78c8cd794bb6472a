"""Conclusions: the diffusion coefficients of the non-Gaussian regime (Figs. 16, 17) show "a
weak (and apparently non-monotonic) dependency on the restitution coefficient r". Figs. 16
and 17 list D as side rows; this check judges both words for the 1D Bird process of Fig. 16
(tau = 100, tau_c = 0.5, l = 0.4, N/L = 1, dt = 0.01).

D(r) is measured as sec3_diffusion measures the MSD: displacements relative to the centre of
mass, D = slope / 2 of the MSD against t over lags [T/30, T/10] of a run of T time units;
stderr: the scatter over 16 groups of particles; systematic: half the difference of the
slopes over the lower and upper halves of the window. T_g from the same samples (16 time
blocks). A D is a diffusion coefficient only where the MSD is linear in the window: the
exponent nu of ln MSD against ln t there (sec3_diffusion's estimate, group stderr (+)
half-window systematic) must be resolved within 0.25 (4 x its errors below 0.25) and
agree with 1; where any r fails this, no D row is judged (at the quick size nu ~ 0.9-1.3:
the clustered MSD is still crossing over).

Claim rows. Non-monotonic: an interior r whose D exceeds (a maximum) or falls below (a
minimum) both end points of the r range by more than 4 x (combined stderr (+) systematic)
agrees; every consecutive difference of one sign by more than that (monotonic on the grid)
disagrees; anything else is not judged. Weak: the relative range (max - min) / mean of D
over r against that of T_g (the quantity the paper shows falling strongly with r, Fig. 16),
read as "weak" when D's is the smaller; judged at 4 x the stderr of the difference.

Sizes: quick N = 500, all particles, r = 0.2, 0.5, 0.8, 0.95, burn-in 200, 3000 time units
sampled every 0.5; full N = 4000 (Fig. 16), 500 particles, r = 0.1, 0.2, ..., 0.9, 0.95,
0.99, burn-in 500, 40000 time units sampled every 1 (each r a piece of its own, on every core
and kept on disk: paper_checks/pieces.py). Seeds: the k-th r runs with
rng = numpy.random.SeedSequence([2400, k]).

Quick size (window t = 100-300): nu = 1.05, 1.14, 1.12, 0.91 at r = 0.2, 0.5, 0.8, 0.95
(group stderr ~0.01, half-window systematic 0.10-0.13: tolerances 0.40-0.53), so neither
row is judged. As listed: D = 1.12, 1.20, 1.24, 0.55 (stderr 0.01-0.03, systematic
0.06-0.10), the interior maximum at r = 0.8 only 0.9 errors above both ends; relative range
0.67 +- 0.12 against T_g's 1.08 +- 0.02 (T_g = 0.063, 0.065, 0.091, 0.168).
A longer probe (N = 500, T = 12000, sampled every 1, seeds as at r = 0.5 and 0.95; 48 s of
CPU) finds the MSD subdiffusive over lags 400-1200: nu = 0.62 and 0.57 (stderr 0.009,
systematic 0.11 and 0.10), D = 0.51 and 0.26; still not judged (tolerance 0.44), so the
full size decides both this check and sec3_diffusion.
"""
from __future__ import annotations

import math

import numpy as np

from granukin.langevin import Bird
from granukin.langevin.observables import msd_curve
from granukin.langevin.plotting import save, subplots
from granukin.langevin.stats import block_means, mean_stderr

from . import Check, K, Row
from .pieces import pieces

TITLE = "D weak and non-monotonic in r: Bird 1D (tau = 100, tau_c = 0.5, l = 0.4; Fig. 16)"
SIZES = {"quick": dict(N=500, particles=500, rs=(0.2, 0.5, 0.8, 0.95), burn_in=200.0, duration=3000.0,
                       every=0.5),
         "full": dict(N=4000, particles=500, rs=(0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99),
                      burn_in=500.0, duration=40000.0, every=1.0)}
GROUPS = 16
SEED = 2400
#: nu must be resolved within this (as sec3_diffusion's RESOLUTION) for D to be a diffusion coefficient
RESOLUTION = 0.25


def run_r(N, particles, r, burn_in, duration, every, seed):
    """Positions relative to the centre of mass (samples, particles) and T_g at each sample."""
    sim = Bird(d=1, N=N, L=float(N), tau=100.0, T_F=1.0, r=r, dt=0.01, tau_c=0.5, l=0.4, rng=seed)
    steps = int(round(every / sim.dt))
    sim.advance(int(round(burn_in / sim.dt)))
    idx = np.linspace(0, N - 1, particles).round().astype(int)
    n = int(round(duration / every))
    xs, T = np.empty((n, idx.size)), np.empty(n)
    for k in range(n):
        sim.advance(steps)
        x = sim.x.reshape(-1)
        xs[k] = x[idx] - x.mean()
        T[k] = float(np.mean(sim.v * sim.v))
    return xs, T


def _fit(t, y, lo, hi, log):
    sel = (t >= lo) & (t <= hi)
    if log:
        return float(np.polyfit(np.log(t[sel]), np.log(y[sel]), 1)[0])
    return float(np.polyfit(t[sel], y[sel], 1)[0]) / 2


def measure(xs, T, every, duration):
    """{"D", "nu": (value, stderr, systematic), "T_g": (value, stderr)}."""
    lo, hi = duration / 30, duration / 10
    mid = math.sqrt(lo * hi)
    max_lag = int(round(hi / every)) + 1
    t = np.arange(max_lag) * every
    per = np.array([msd_curve(xs[:, g], max_lag) / g.size for g in np.array_split(np.arange(xs.shape[1]), GROUPS)])
    msd = per.mean(axis=0)
    out = {}
    for name, log in (("D", False), ("nu", True)):
        value = _fit(t, msd, lo, hi, log)
        se = float(mean_stderr([_fit(t, m, lo, hi, log) for m in per]))
        sys = abs(_fit(t, msd, lo, mid, log) - _fit(t, msd, mid, hi, log)) / 2
        out[name] = (value, se, sys)
    out["T_g"] = (float(T.mean()), float(mean_stderr(block_means(T, 16))))
    out["window"] = (lo, hi)
    return out


def _excess(D, i, j):
    """D[i] - D[j] and its tolerance's unit (stderr (+) systematic of both)."""
    (a, sa, ya), (b, sb, yb) = D[i], D[j]
    return a - b, math.sqrt(sa * sa + ya * ya + sb * sb + yb * yb)


def monotonicity_row(rs, D, why_not):
    n = len(rs)
    best = None
    for i in range(1, n - 1):
        for sign, kind in ((1, "maximum"), (-1, "minimum")):
            ends = [_excess(D, i, j) for j in (0, n - 1)]
            z = min(sign * e / u for e, u in ends)
            if best is None or z > best[0]:
                best = (z, kind, i)
    z, kind, i = best
    steps = [_excess(D, k + 1, k) for k in range(n - 1)]
    monotonic = (all(e > K * u for e, u in steps) or all(-e > K * u for e, u in steps))
    agrees = True if z > K else False if monotonic else None
    text = (f"the strongest interior {kind}, at r = {rs[i]:g}, lies {z:.2g} combined errors beyond both "
            f"end points; non-monotonic if > {K}, monotonic if every step has one sign by > {K}")
    if agrees is None and why_not is None:
        why_not = f"neither an interior extremum nor a monotonic trend resolved at {K} errors"
    if why_not is not None:
        agrees, text = None, f"{why_not} ({text})"
    return Row("interior extremum of D(r), in errors", z, None, "non-monotonic", agrees, text)


def weakness_row(D, T, why_not):
    def rel(q):
        v = np.array([x[0] for x in q])
        e = np.array([math.hypot(*x[1:]) for x in q])
        i, j, m = int(np.argmax(v)), int(np.argmin(v)), float(v.mean())
        return (v[i] - v[j]) / m, math.hypot(e[i], e[j]) / abs(m)
    (rd, ed), (rt, et) = rel(D), rel(T)
    diff, se = rt - rd, math.hypot(ed, et)
    agrees = True if diff > K * se else False if -diff > K * se else None
    text = (f"relative range of D {rd:.3g} +- {ed:.2g} against T_g's {rt:.3g} +- {et:.2g}; "
            f"weak if D's is smaller by > {K} x {se:.2g}")
    if agrees is None and why_not is None:
        why_not = f"the two relative ranges are within {K} errors"
    if why_not is not None:
        agrees, text = None, f"{why_not} ({text})"
    return Row("rel. range T_g - rel. range D", diff, se, "> 0 (D weak in r)", agrees, text)


def one_r(N, particles, r, burn_in, duration, every, k):
    """:func:`measure` of the k-th r's run (seed SeedSequence([SEED, k])): one piece."""
    return measure(*run_r(N, particles, r, burn_in, duration, every, np.random.SeedSequence([SEED, k])),
                   every, duration)


def run(size, out):
    s = SIZES[size]
    check = Check("sec3_diffusion_r", TITLE, size)
    rs = s["rs"]
    res = pieces("sec3_diffusion_r", size, out, one_r,
                 [(s["N"], s["particles"], r, s["burn_in"], s["duration"], s["every"], k) for k, r in enumerate(rs)])
    lo, hi = res[0]["window"]
    bad = []
    for r, m in zip(rs, res):
        nu, se, sys = m["nu"]
        tol = K * math.hypot(se, sys)
        if not (tol < RESOLUTION and abs(nu - 1) <= tol):
            bad.append(f"r = {r:g}: nu = {nu:.2f} +- {tol:.2g}")
        check.rows.append(Row(f"nu at r={r:g}, t in [{lo:g}, {hi:g}]", nu, se, 1.0, None,
                              f"listing; half-window systematic {sys:.2g}", claim=False))
    why = None if not bad else ("the MSD is not linear in the window (" + "; ".join(bad) +
                                "): D is not yet a diffusion coefficient at this size")
    for r, m in zip(rs, res):
        check.rows.append(Row(f"D at r={r:g}", m["D"][0], m["D"][1], None, None,
                              f"listing; half-window systematic {m['D'][2]:.2g}", claim=False))
    for r, m in zip(rs, res):
        check.rows.append(Row(f"T_g at r={r:g}", *m["T_g"], None, None, "listing", claim=False))
    D = [m["D"] for m in res]
    check.rows.append(monotonicity_row(rs, D, why))
    check.rows.append(weakness_row(D, [(*m["T_g"], 0.0) for m in res], why))
    check.figure = _plot(rs, res, out / "sec3_diffusion_r.png")
    return check


def _plot(rs, res, path):
    fig, axes = subplots(1, 3, figsize=(11, 3.4))
    for ax, name in zip(axes, ("D", "nu", "T_g")):
        v = np.array([m[name][0] for m in res])
        e = np.array([math.hypot(*m[name][1:]) for m in res])
        ax.errorbar(rs, v, K * e, fmt="o-", ms=4, capsize=2)
        ax.set_xlabel("r")
        ax.set_title(name + (" (relative to the centre of mass)" if name == "D" else ""), fontsize=9)
    axes[1].axhline(1.0, ls=":", c="k")
    fig.suptitle("Bird 1D, tau = 100, tau_c = 0.5, l = 0.4 (bars: 4 x (stderr (+) systematic))", fontsize=9)
    return save(fig, path)
