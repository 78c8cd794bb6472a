"""Fig. 10: the box temperature T_M(m) against the occupancy m (ring, N = 300, M = 100):
constant in the homogeneous regime (tau = 0.01, r = 0.99), a power law m^-beta with
beta = 0.5 in the clustered one (tau = 100, r = 0.7).

The paper's T_M(m) = (1/m) sum_j (v_j - <v>_m)^2 has two readings: <v>_m the box's own
mean (biased by (m - 1)/m, which matters at small m) or the mean over all boxes holding m,
zero by symmetry ("typically close to zero"): the variance of the zero-mean Gaussians that
eq. (numerica) mixes. beta is judged about zero, over 3 <= m <= 15, with tolerance 4 x
(stderr (+) fit-range systematic); the box-mean reading (as printed, and unbiased) is shown
beside it, not judged: the same reading gives the paper's exponents in Figs. 23 and 24 too,
where the box-mean one is flat. The homogeneous claim (slope 0) is tested on the unbiased
box variance of independent replicas.
"""
from __future__ import annotations

import numpy as np

from granukin.langevin.plotting import save, subplots

from . import Check, Row
from ._ring import box_runs, slope_with_systematic, tolerance

TITLE = "Fig. 10: box temperature T_M(m), homogeneous and clustered (ring, N = 300, M = 100)"


def _beta(m, T, e, lo, hi):
    sel = (m >= lo) & (m <= hi) & np.isfinite(T) & (T > 0) & (e > 0)
    s, err, sys = slope_with_systematic(np.log(m[sel].astype(float)), np.log(T[sel]), e[sel] / T[sel])
    return -s, err, sys


def run(size, out):
    b = box_runs(size)
    check = Check("fig10_box_temperature", TITLE, size)
    h = b["homogeneous"]
    s, err, sys = _beta(h["Tm"], h["T"], h["T_err"], 2, 8)
    tol = tolerance(err, sys)
    check.rows.append(Row("slope of ln T_M(m), homogeneous (unbiased)", -s, err, 0.0, abs(s) < tol,
                          f"+-{tol:.2g}: 4 x (replica stderr (+) systematic)"))
    c = b["clustered"]
    beta, err, sys = _beta(c["Tm"], c["T_zero"], c["T_zero_err"], 3, 15)
    tol = tolerance(err, sys)
    check.rows.append(Row("beta, clustered (T_M about zero)", beta, err, 0.5, abs(beta - 0.5) < tol,
                          f"+-{tol:.2g}: 4 x (stderr (+) fit-range systematic {sys:.2g})"))
    for label, T in (("about the box mean, as printed", c["T_paper"]), ("about the box mean, unbiased", c["T"])):
        beta_b, err_b, _ = _beta(c["Tm"], T, c["T_err"], 3, 15)
        check.rows.append(Row(f"beta, clustered ({label})", beta_b, err_b, 0.5, None,
                              "the other reading of <v>_m (module docstring)"))
    check.figure = _plot(b, beta, out / "fig10_box_temperature.png")
    return check


def _plot(b, beta, path):
    fig, ax = subplots(figsize=(5.5, 4))
    h, c = b["homogeneous"], b["clustered"]
    ax.errorbar(h["Tm"], h["T"], h["T_err"], fmt="x", label="tau = 0.01, r = 0.99 (unbiased)")
    ok = (c["Tm"] >= 2) & np.isfinite(c["T_paper"]) & (c["T_paper"] > 0)
    ax.errorbar(c["Tm"][ok], c["T_paper"][ok], c["T_err"][ok], fmt="+", label="tau = 100, r = 0.7 (paper's T_M)")
    m = c["Tm"][ok].astype(float)
    k = (m >= 3) & (m <= 15)
    ax.plot(m, np.exp(np.mean(np.log(c["T_paper"][ok][k]) + 0.5 * np.log(m[k]))) * m ** -0.5, "--",
            label=f"m^-0.5 (paper); fit beta = {beta:.2f}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("m")
    ax.set_ylabel("T_M(m)")
    ax.legend(fontsize=7)
    return save(fig, path)
