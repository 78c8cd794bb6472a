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

import math

import numpy as np
from matplotlib.ticker import NullFormatter
from scipy.stats import chi2

from granukin.langevin.plotting import save, subplots

from . import Check, Row, goodness_of_fit, judge
from ._ring import box_runs, line_fit, slope_with_systematic

TITLE = "Fig. 10: box temperature T_M(m), homogeneous and clustered (ring, N = 300, M = 100)"


def _beta(m, T, e, lo, hi):
    """``(beta, stderr, fit-range systematic, chi2, dof)`` of T ~ m^-beta over lo <= m <= hi."""
    sel = (m >= lo) & (m <= hi) & np.isfinite(T) & (T > 0) & (e > 0)
    x, y, s = np.log(m[sel].astype(float)), np.log(T[sel]), e[sel] / T[sel]
    slope, err, sys = slope_with_systematic(x, y, s)
    _, _, chi_sq, dof = line_fit(x, y, s)
    return -slope, err, sys, chi_sq, dof


def run(size, out):
    b = box_runs(size)
    check = Check("fig10_box_temperature", TITLE, size)
    h = b["homogeneous"]
    s, err, sys, _, _ = _beta(h["Tm"], h["T"], h["T_err"], 2, 8)
    check.rows.append(judge("slope of ln T_M(m), homogeneous (unbiased)", -s, err, 0.0, systematic=sys,
                            note="replica stderr"))
    c = b["clustered"]
    m = c["Tm"]
    beta, err, sys, chi_sq, dof = _beta(m, c["T_zero"], c["T_zero_err"], 3, 15)
    # the box-mean reading: the paper's printed T_M (stderr: "T_err") and its unbiased m/(m-1) version
    others = []
    for label, T, e in (("as printed", c["T_paper"], c["T_err"]),
                        ("unbiased", c["T"], c["T_err"] * m / np.maximum(m - 1, 1))):
        beta_b, err_b, sys_b, chi_b, dof_b = _beta(m, T, e, 3, 15)
        others.append((label, beta_b, err_b, sys_b, float(chi2.sf(chi_b, dof_b))))
    reading = ("matches only with T_M about zero (eq. numerica's variance); about the box mean "
               + "; ".join(f"{lab}, beta = {bb:.3g} +- {eb:.2g}, form p = {pb:.2g}" for lab, bb, eb, _, pb in others))
    check.rows.append(goodness_of_fit("form m^-beta, clustered, T_M about zero, 3 <= m <= 15", chi_sq, dof,
                                      "m^-0.5 fitted", note="block errors, taken independent across m"))
    check.rows.append(judge("beta, clustered (T_M about zero)", beta, err, 0.5, systematic=sys, note=reading))
    for label, beta_b, err_b, sys_b, p_b in others:
        check.rows.append(Row(f"beta, clustered (about the box mean, {label})", beta_b, err_b, 0.5, None,
                              f"the other reading of <v>_m: {abs(beta_b - 0.5) / math.hypot(err_b, sys_b):.2g} "
                              f"x (stderr (+) systematic {sys_b:.2g}) from 0.5; the power form: p = {p_b:.2g}",
                              claim=False))
    check.figure = _plot(b, beta, others[0][1], out / "fig10_box_temperature.png")
    return check


def _plot(b, beta, beta_box, path):
    """Both readings of the clustered T_M(m), each labelled with its own fitted beta, and the
    paper's m^-0.5 through the about-zero points (the reading that matches)."""
    fig, ax = subplots(figsize=(5.5, 4))
    h, c = b["homogeneous"], b["clustered"]
    ax.errorbar(h["Tm"], h["T"], h["T_err"], fmt="x", label="tau = 0.01, r = 0.99 (unbiased)")
    ok = (c["Tm"] >= 2) & np.isfinite(c["T_paper"]) & (c["T_paper"] > 0) & (c["T_zero"] > 0)
    ax.errorbar(c["Tm"][ok], c["T_paper"][ok], c["T_err"][ok], fmt="+",
                label=f"tau = 100, r = 0.7, about the box mean (as printed): beta = {beta_box:.2f}")
    ax.errorbar(c["Tm"][ok], c["T_zero"][ok], c["T_zero_err"][ok], fmt="o", ms=3, mfc="none",
                label=f"tau = 100, r = 0.7, about zero: beta = {beta:.2f}")
    m = c["Tm"][ok].astype(float)
    k = (m >= 3) & (m <= 15)
    ax.plot(m, np.exp(np.mean(np.log(c["T_zero"][ok][k]) + 0.5 * np.log(m[k]))) * m ** -0.5, "--",
            label="m^-0.5 (paper), through the about-zero points")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.xaxis.set_minor_formatter(NullFormatter())   # (the minor labels overlapped)
    ax.set_xlabel("m")
    ax.set_ylabel("T_M(m)")
    ax.legend(fontsize=7)
    return save(fig, path)
