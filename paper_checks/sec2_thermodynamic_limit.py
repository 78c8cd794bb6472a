"""Abstract and section II: the driven ring has a genuine thermodynamic limit. At density 1
(L = N), tau = 100, r = 0.7 (the clustered regime of Figs. 5 and 8), T_g, the correlation
dimension d2 and the flatness <v^4>/<v^2>^2 of the velocity pdf converge as N grows.

Sizes: full N = 100, 200, 400, 800, 1600, 3200 (burn-in 2000, 20000 time units, 4000
samples); quick N = 100, 200, 400, 800 (burn-in 300, 2500 time units, 1000 samples). dt =
0.01, TC model on (tc = 1e-5), as in Figs. 5 and 8. Seeds: the k-th N (k = 0, 1, ...) runs
with rng = numpy.random.SeedSequence(2200 + k).

Measured at each N, from the same samples: T_g = <v^2>; the flatness as the ratio of the
sample means of <v^4> and <v^2>^2 (16 blocks give its standard error); d2 of C(R) on the
pairs i != j over one fixed window, R in [1, 10] (above the mean spacing, below L/10 at the
smallest N), so that every N fits the same quantity (paper_checks._d2: block stderr and
the half-window systematic).

Verdicts (claim rows): the difference of each quantity between the two largest N is zero
within 4 x (stderr (+) systematic); the systematic of T_g and of the flatness is the
drift of the run, half the difference of the means over its first and second halves, each
N's drifts combined; for d2 the fit-range systematics combined. Such a row decides only
where it can resolve a change: where its tolerance exceeds 10 % of T_g or of d2, or a
quarter of the flatness's excess over 3, the row is not judged (at the quick size the
flatness is not judged: its tolerance, 0.36, is over half its excess, 0.65). Side rows: each N's value, and a weighted fit q(N) = q_inf + a/N over all N
(its chi-square shown, not judged: the paper states no form of the approach).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.stats import chi2

from granukin.langevin import Ring
from granukin.langevin import spatial as S
from granukin.langevin.driver import simulate
from granukin.langevin.observables import Observer
from granukin.langevin.plotting import save, subplots
from granukin.langevin.stats import block_means, mean_stderr
from granukin.scenes.progress import silent

from . import Check, Row, judge
from ._d2 import d2_fit

TITLE = "Thermodynamic limit of the ring: T_g, d2, flatness against N (tau = 100, r = 0.7)"
SIZES = {"quick": dict(N=(100, 200, 400, 800), burn_in=300.0, duration=2500.0, samples=1000),
         "full": dict(N=(100, 200, 400, 800, 1600, 3200), burn_in=2000.0, duration=20000.0, samples=4000)}
FIT_RANGE = (1.0, 10.0)
R_GRID = S.log_grid(0.05, 20.0, 27)
# a difference row decides only if its tolerance resolves a change of 10 % of T_g or d2, or
# of a quarter of the flatness's excess over the Gaussian 3
RESOLUTION = {"T_g": (0.10, 0.0, "10 % of T_g"), "d2": (0.10, 0.0, "10 % of d2"),
              "flatness": (0.25, 3.0, "a quarter of the flatness's excess over 3")}
SEED = 2200


class Moments(Observer):
    """<v^2> and <v^4> over the particles at each sample."""

    def __init__(self):
        self.rows = []

    def observe(self, sim, chunk):
        v2 = sim.v * sim.v
        self.rows.append((v2.mean(), (v2 * v2).mean()))


def _drift(series):
    """Half the difference of the means of the first and second halves of a series."""
    h = len(series) // 2
    return abs(float(np.mean(series[:h])) - float(np.mean(series[h:]))) / 2


def measure_at(N, seed, burn_in, duration, samples):
    """{quantity: (value, stderr, systematic)} at one N, and C(R)."""
    sim = Ring(N=N, L=float(N), tau=100.0, r=0.7, dt=0.01, tc=1e-5, rng=np.random.SeedSequence(seed))
    ci, mom = S.CorrelationIntegral(sim.L, R_GRID), Moments()
    simulate(sim, [ci, mom], burn_in=burn_in, duration=duration, sample_every=duration / samples,
             progress=silent(), results=lambda: None)
    m = np.array(mom.rows)
    blocks = block_means(m, 16)
    T = float(m[:, 0].mean())
    F = float(m[:, 1].mean() / T ** 2)
    h = len(m) // 2
    F_halves = [m[:h, 1].mean() / m[:h, 0].mean() ** 2, m[h:, 1].mean() / m[h:, 0].mean() ** 2]
    fit = d2_fit(R_GRID, np.array(ci.rows), fit_range=FIT_RANGE)
    return {"T_g": (T, float(mean_stderr(blocks[:, 0])), _drift(m[:, 0])),
            "flatness": (F, float(mean_stderr(blocks[:, 1] / blocks[:, 0] ** 2)), abs(F_halves[0] - F_halves[1]) / 2),
            "d2": (fit["d2"], fit["stderr"], fit["systematic"])}, fit["C"]


def inverse_n_fit(Ns, q, e):
    """Weighted fit q = q_inf + a/N: (q_inf, its stderr, a, chi2, dof)."""
    x = 1.0 / np.asarray(Ns, dtype=float)
    w = 1.0 / np.asarray(e, dtype=float) ** 2
    A = np.vstack([np.ones_like(x), x]).T
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    coef = cov @ (A.T @ (w * np.asarray(q)))
    chi_sq = float(np.sum(w * (np.asarray(q) - A @ coef) ** 2))
    return float(coef[0]), float(math.sqrt(cov[0, 0])), float(coef[1]), chi_sq, len(x) - 2


def run(size, out):
    s = SIZES[size]
    check = Check("sec2_thermodynamic_limit", TITLE, size)
    table, curves = {}, {}
    for k, N in enumerate(s["N"]):
        table[N], curves[N] = measure_at(N, SEED + k, s["burn_in"], s["duration"], s["samples"])
    Ns = list(s["N"])
    for q in ("T_g", "d2", "flatness"):
        for N in Ns:
            v, se, sys = table[N][q]
            check.rows.append(Row(f"{q} at N = {N}", v, se, None, None,
                                  f"listing; systematic {sys:.2g}", claim=False))
        (a, sa, ya), (b, sb, yb) = table[Ns[-2]][q], table[Ns[-1]][q]
        se, sys = math.hypot(sa, sb), math.hypot(ya, yb)
        tol = 4 * math.hypot(se, sys)
        why = None
        frac, base, words = RESOLUTION[q]
        if not tol < frac * abs(b - base):
            why = f"tolerance {tol:.2g} above {words}: this size cannot resolve a change"
        check.rows.append(judge(f"{q}(N={Ns[-1]}) - {q}(N={Ns[-2]})", b - a, se, 0.0, systematic=sys,
                                systematic_is="drift" if q != "d2" else "fit-range systematic",
                                why_not=why, note="N-independent at large N"))
        vals = np.array([table[N][q] for N in Ns])
        q_inf, e_inf, slope, chi_sq, dof = inverse_n_fit(Ns, vals[:, 0], np.hypot(vals[:, 1], vals[:, 2]))
        p = float(chi2.sf(chi_sq, dof)) if dof > 0 else float("nan")
        check.rows.append(Row(f"{q}_inf of q_inf + a/N", q_inf, e_inf, None, None,
                              f"a = {slope:.3g}, chi2 = {chi_sq:.3g} over {dof} dof (p = {p:.2g}), "
                              "errors stderr (+) systematic", claim=False))
    check.figure = _plot(table, curves, Ns, out / "sec2_thermodynamic_limit.png")
    return check


def _plot(table, curves, Ns, path):
    fig, axes = subplots(1, 4, figsize=(13, 3.3))
    for ax, q in zip(axes[:3], ("T_g", "d2", "flatness")):
        v = np.array([table[N][q] for N in Ns])
        ax.errorbar(Ns, v[:, 0], np.hypot(v[:, 1], v[:, 2]), fmt="o-", ms=4, capsize=2)
        ax.set_xscale("log")
        ax.set_xticks(Ns, [str(N) for N in Ns])
        ax.set_xticks([], minor=True)
        ax.set_xlabel("N")
        ax.set_title(q, fontsize=9)
    for N in Ns:
        C = curves[N]
        axes[3].loglog(R_GRID[C > 0], C[C > 0], ".-", ms=3, label=f"N = {N}")
    for R in FIT_RANGE:
        axes[3].axvline(R, ls=":", c="k", lw=0.8)
    axes[3].set_xlabel("R")
    axes[3].set_title("C(R), pairs i != j; d2 window dotted", fontsize=9)
    axes[3].legend(fontsize=6)
    fig.suptitle("ring, L = N, tau = 100, r = 0.7 (bars: stderr (+) systematic)", fontsize=9)
    return save(fig, path)
