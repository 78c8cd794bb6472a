"""Conclusions: the velocity correlation function <v(t) v(t + s)> of the Bird process
"appeared not to be a trivial exponential but likely a superposition of different
exponentials (therefore still integrable in time)". Measured on the clustered 1D run of
sec3_diffusion (the same cached velocities: d = 1, tau = 100, r = 0.7, tau_c = 0.5, l = 0.4,
N/L = 1, dt = 0.01, sampled every 0.5; quick N = 500, all particles, 6000 time units; full
N = 4000, 1000 particles, 40000 time units; seed rng = 16).

C(s) = <v(t) v(t + s)> over particles and time origins, at the lags :data:`LAGS` (0 to 90,
about geometric; C(90) is about 2 % of C(0)). The lags are strongly correlated (one run's
cluster history moves the whole curve), so the errors are a covariance, estimated from
:data:`BLOCKS` contiguous time blocks of the run (each block's C(s) over all particles;
blocks of 190 time units at the quick size against a correlation time of ~20). The spread
over groups of particles (as sec3_diffusion's stderr) misses the particles' common motion:
its error at s = 90 is four times smaller than the blocks', so it is shown, not used.

Fits: C(s) = sum_k A_k exp(-s / t_k), n = 1 .. :data:`N_MAX` terms (A_k >= 0), by generalised
least squares with the block covariance of the mean, the smallest chi-square of 40 starts.
Their goodness of fit: the covariance is estimated from B blocks, so chi2 (B - q) / (q (B -
1)) is read as Hotelling's F(q, B - q), q = lags - 2 n (a form holds if p > P_MIN, four
standard errors' significance).

The GLS fit of a rejected form can lie below every point (the lags' common mode, one
block's higher or lower C at every s, is cheap in the covariance's metric): the figure
shows the rejected fits as they are; the fit that holds runs through the points.

Claim rows. "Not a trivial exponential": the single exponential's p <= P_MIN agrees.
"A superposition of exponentials": a positive superposition has ln C(s) convex, its local
decay rate -d ln C / ds never rising with s; a rate rising between consecutive lag
intervals by more than 4 jackknife errors (over the blocks, lags where C > 10 errors)
disagrees; some n <= N_MAX whose fit holds agrees; neither is not judged (a superposition of
more terms, or a continuous one, is not excluded). Side rows: each fit's chi2, times and
amplitudes, the local decay rates, and the fits' p under the particle-group covariance.

Quick size: one exponential p = 1.4e-26 (rejected: agrees), two 1.6e-14, three 3.4e-6,
four p = 0.86 (times 0.16, 1.75, 8.3, 34; amplitudes 0.0086, 0.0032, 0.032, 0.034 of C(0) =
0.077): agrees; the local decay rate falls from 0.32 (s < 0.5) to 0.033 (s ~ 33), each step
down by 5 or more jackknife errors. Under the group covariance the four-term fit has p = 0.12.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares
from scipy.stats import f as f_dist

from granukin.langevin.observables import _autocorrelation
from granukin.langevin.plotting import save, subplots

from . import P_MIN, Check, K, Row
from .sec3_diffusion import EVERY, trajectories

TITLE = "Velocity autocorrelation a sum of exponentials: Bird 1D clustered (tau = 100, r = 0.7)"
#: lags in units of the sampling interval 0.5: s = 0 ... 90
LAGS = np.array([0, 1, 2, 4, 6, 10, 16, 24, 36, 55, 80, 120, 180])
BLOCKS = 32
GROUPS = 32
N_MAX = 4
STARTS = 40


def vacf_rows(v, lags, pieces, axis):
    """C(s) at ``lags`` for each piece of ``v`` (samples, particles): time blocks (axis 0)
    or particle groups (axis 1); shape (pieces, lags)."""
    m = int(lags[-1]) + 1
    cut = np.linspace(0, v.shape[axis], pieces + 1).astype(int)
    out = []
    for a, b in zip(cut[:-1], cut[1:]):
        part = v[a:b] if axis == 0 else v[:, a:b]
        out.append(_autocorrelation(part, m)[lags] / part.shape[1])
    return np.array(out)


def model(p, s):
    return sum(p[2 * k] * np.exp(-s / p[2 * k + 1]) for k in range(len(p) // 2))


def gls_fit(s, c, cov, n, seed=0):
    """The n-exponential fit minimising (model - c)^T cov^-1 (model - c): (params, chi2)."""
    white = np.linalg.cholesky(np.linalg.inv(cov)).T
    rng = np.random.default_rng(seed)
    best = None
    for _ in range(STARTS):
        p0 = []
        for _k in range(n):
            p0 += [c[0] / n, float(np.exp(rng.uniform(math.log(0.1), math.log(100.0))))]
        r = least_squares(lambda p: white @ (model(p, s) - c), p0, bounds=([0.0, 1e-3] * n, [np.inf, 1e4] * n))
        if best is None or r.cost < best.cost:
            best = r
    return best.x, 2 * float(best.cost)


def hotelling_p(chi_sq, q, pieces):
    """p of chi2 with q dof and a covariance estimated from ``pieces`` rows (Hotelling's F)."""
    if q < 1 or pieces - q < 1:
        return float("nan")
    return float(f_dist.sf(chi_sq * (pieces - q) / (q * (pieces - 1)), q, pieces - q))


def decay_rates(s, rows):
    """Local decay rates -d ln C / ds between consecutive lags where C > 10 block errors:
    (midpoints, rates, jackknife stderr)."""
    c = rows.mean(axis=0)
    se = rows.std(axis=0, ddof=1) / math.sqrt(rows.shape[0])
    keep = int(np.argmax(~(c > 10 * se))) if np.any(~(c > 10 * se)) else c.size
    s, rows = s[:keep], rows[:, :keep]

    def rates(r):
        m = r.mean(axis=0)
        return -np.diff(np.log(m)) / np.diff(s)
    k = rates(rows)
    n = rows.shape[0]
    jack = np.array([rates(np.delete(rows, i, axis=0)) for i in range(n)])
    err = np.sqrt((n - 1) / n * ((jack - jack.mean(axis=0)) ** 2).sum(axis=0))
    return np.sqrt(s[1:] * np.maximum(s[:-1], EVERY / 2)), k, err, jack


def run(size, out):
    check = Check("sec3_vacf", TITLE, size)
    _, v = trajectories(size)
    s = LAGS * EVERY
    blocks = vacf_rows(v, LAGS, BLOCKS, 0)
    groups = vacf_rows(v, LAGS, GROUPS, 1)
    c = blocks.mean(axis=0)
    cov_b = np.cov(blocks.T) / BLOCKS
    cov_g = np.cov(groups.T) / GROUPS
    fits = {}
    for n in range(1, N_MAX + 1):
        p, chi_sq = gls_fit(s, c, cov_b, n)
        q = s.size - 2 * n
        fits[n] = (p, chi_sq, q, hotelling_p(chi_sq, q, BLOCKS))
        order = np.argsort(p[1::2])
        terms = ", ".join(f"{p[2 * k]:.3g} exp(-s/{p[2 * k + 1]:.3g})" for k in order)
        check.rows.append(Row(f"{n} exponential(s): chi2/dof", chi_sq / q, None, None, None,
                              f"listing; p = {fits[n][3]:.2g} (Hotelling F({q}, {BLOCKS - q})); {terms}",
                              claim=False))
        pg, chi_g = gls_fit(s, c, cov_g, n)
        check.rows.append(Row(f"{n} exponential(s), group covariance: chi2/dof", chi_g / q, None, None, None,
                              f"listing; p = {hotelling_p(chi_g, q, GROUPS):.2g}: the group spread misses "
                              "the common motion, not used", claim=False))
    p1 = fits[1][3]
    check.rows.append(Row("one exponential: p", p1, None, f"<= {P_MIN:.2g} (not a trivial exponential)",
                          p1 <= P_MIN, f"GLS chi2 = {fits[1][1]:.3g} over {fits[1][2]} dof, block covariance"))
    mid, k, err, jack = decay_rates(s, blocks)
    rises = np.diff(k)
    # the rise's error from the jackknife of the differences themselves (rates are correlated)
    n_b = jack.shape[0]
    d_jack = np.diff(jack, axis=1)
    rise_err = np.sqrt((n_b - 1) / n_b * ((d_jack - d_jack.mean(axis=0)) ** 2).sum(axis=0))
    for m_, k_, e_ in zip(mid, k, err):
        check.rows.append(Row(f"decay rate -dlnC/ds at s ~ {m_:.3g}", k_, e_, None, None,
                              "listing (jackknife over blocks)", claim=False))
    worst = int(np.argmax(rises / rise_err))
    z = float(rises[worst] / rise_err[worst])
    holds = [n for n in fits if fits[n][3] > P_MIN]
    if z > K:
        agrees, text = False, f"the decay rate rises by {z:.2g} errors after s ~ {mid[worst]:.3g}: ln C not convex"
    elif holds:
        agrees, text = True, (f"{holds[0]} exponentials fit (p = {fits[holds[0]][3]:.2g} > {P_MIN:.2g}); "
                              f"the decay rate's largest step up is {z:.2g} errors (negative: it only falls)")
    else:
        agrees, text = None, (f"no sum of up to {N_MAX} exponentials fits, and ln C is convex within "
                              f"{K} errors (largest rise {z:.2g}): more terms or a continuous superposition "
                              "are not excluded")
    check.rows.append(Row("smallest n of exponentials that fits", float(holds[0]) if holds else float("nan"),
                          None, "a superposition", agrees, text))
    check.figure = _plot(s, c, np.sqrt(np.diag(cov_b)), fits, mid, k, err, out / "sec3_vacf.png")
    return check


def _plot(s, c, e, fits, mid, k, err, path):
    fig, (a1, a2) = subplots(1, 2, figsize=(10, 3.8))
    a1.errorbar(s, c, K * e, fmt="o", ms=3, capsize=2, label="C(s), 4 block errors")
    u = np.linspace(0, s[-1], 400)
    for n, (p, _, _, pv) in fits.items():
        a1.plot(u, model(p, u), lw=0.9, label=f"{n} exp: p = {pv:.1g}")
    a1.set_yscale("log")
    a1.set_ylim(max(c[c > 0].min() / 3, 1e-5), c[0] * 1.5)
    a1.set_xlabel("s")
    a1.set_ylabel("<v(t) v(t+s)>")
    a1.legend(fontsize=7)
    a2.errorbar(mid, k, K * err, fmt="o-", ms=3, capsize=2)
    a2.set_xscale("log")
    a2.set_yscale("log")
    a2.set_xlabel("s")
    a2.set_ylabel("local decay rate -d ln C / ds")
    a2.set_title("a positive sum of exponentials: never rising", fontsize=9)
    fig.suptitle("Bird 1D, tau = 100, r = 0.7, tau_c = 0.5, l = 0.4", fontsize=9)
    return save(fig, path)
