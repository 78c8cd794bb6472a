"""The correlation dimension d2 with errors from blocks of the run, and a test of its law.

The points of C(R) are cumulative, so they are strongly correlated and a chi-square of the
line through log C against log R with their per-point errors means nothing. The form
C ~ R^d2 over the fit window is tested on its curvature instead: the slopes over the lower
and the upper half (in log R) of the window, computed in each of the run's 16 blocks; their
difference over its block standard error is Student-t with 15 degrees of freedom under the
law. Half the difference of the two slopes on the mean C is the fit-range systematic shown.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.stats import t as student_t

from granukin.langevin import spatial as S
from granukin.langevin.driver import simulate
from granukin.langevin.stats import block_means, mean_stderr
from granukin.scenes.progress import silent

from . import P_MIN, Row, goodness_of_fit, judge

N_BLOCKS = 16


def pair_rows(sim, R, burn_in, duration, samples):
    """Run ``sim`` and return C(R) of the pairs i != j at each of ``samples`` samples,
    shape (samples, R.size)."""
    obs = S.CorrelationIntegral(sim.L, R)
    simulate(sim, [obs], burn_in=burn_in, duration=duration, sample_every=duration / samples,
             progress=silent(), results=lambda: None)
    return np.array(obs.rows)


def _slope(lr, C, sel):
    return float(np.polyfit(lr[sel], np.log(C[sel]), 1)[0])


def d2_fit(R, rows, *, include_self_N=None, R_floor=0.0, fit_range=None):
    """d2 of the mean C(R) of ``rows`` (samples x R, pairs i != j), over ``fit_range`` or
    the window :func:`granukin.langevin.spatial.fit_d2` detects above ``R_floor``; with
    ``include_self_N = N`` the paper's eq. (co_fun) reading, C = 1/N + (1 - 1/N) C_pairs.

    Returns a dict: ``d2``, ``stderr`` (of the block slopes), ``fit_range``,
    ``systematic`` (half the difference of the half-window slopes), ``t`` and ``p`` of that
    difference in block standard errors (Student t, blocks - 1 dof), ``C`` and ``C_stderr``.
    """
    R = np.asarray(R, dtype=float)
    rows = np.asarray(rows, dtype=float)
    if include_self_N is not None:
        rows = 1.0 / include_self_N + (1.0 - 1.0 / include_self_N) * rows
    C = rows.mean(axis=0)
    blocks = block_means(rows, N_BLOCKS)
    d2, (lo, hi) = S.fit_d2(R, C, fit_range, R_floor=R_floor)
    out = {"d2": d2, "fit_range": (lo, hi), "C": C, "C_stderr": mean_stderr(blocks),
           "stderr": float("nan"), "systematic": float("nan"), "t": float("nan"), "p": float("nan")}
    if not math.isfinite(d2):
        return out
    lr = np.log(R)
    win = (R >= lo * (1 - 1e-9)) & (R <= hi * (1 + 1e-9)) & np.all(blocks > 0, axis=0)
    mid = math.sqrt(lo * hi)
    lower, upper = win & (R <= mid * (1 + 1e-9)), win & (R >= mid * (1 - 1e-9))
    out["stderr"] = float(mean_stderr([_slope(lr, b, win) for b in blocks]))
    if lower.sum() >= 2 and upper.sum() >= 2:
        diff = _slope(lr, C, lower) - _slope(lr, C, upper)
        se = float(mean_stderr([_slope(lr, b, lower) - _slope(lr, b, upper) for b in blocks]))
        out["systematic"] = abs(diff) / 2
        if se > 0:
            out["t"] = diff / se
            out["p"] = float(2 * student_t.sf(abs(diff) / se, len(blocks) - 1))
    return out


def form_row(quantity, fit, *, why_not=None) -> Row:
    """The curvature test of C ~ R^d2 over the fit window, as a row (agrees when p > P_MIN)."""
    lo, hi = fit["fit_range"]
    if not math.isfinite(fit["p"]):
        return goodness_of_fit(quantity, float("nan"), 0, "a power law", why_not=why_not)
    how = (f"half-window slopes differ by {2 * fit['systematic']:.2g}, t = {fit['t']:.2g} block errors, "
           f"p = {fit['p']:.2g}; the form holds if p > {P_MIN:.2g}; R in [{lo:.2g}, {hi:.2g}]")
    agrees = None if why_not is not None else fit["p"] > P_MIN
    return Row(quantity, abs(fit["t"]), None, "a power law", agrees,
               how if why_not is None else f"{why_not} ({how})")


def d2_row(quantity, fit, paper, *, why_not=None, note="") -> Row:
    """d2 against the paper's value: 4 x (block stderr (+) fit-range systematic)."""
    lo, hi = fit["fit_range"]
    window = f"fit R in [{lo:.2g}, {hi:.2g}]"
    return judge(quantity, fit["d2"], fit["stderr"], paper, systematic=fit["systematic"], why_not=why_not,
                 form_p=fit["p"], note=window + (f"; {note}" if note else ""))
