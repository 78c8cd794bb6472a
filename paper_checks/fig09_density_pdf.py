"""Fig. 9: the box-occupancy distribution f_M(m), N = 300, M = 100 (ring). Homogeneous
(tau = 0.01, r = 0.99): independent particles, Poisson with lambda = 3 (exactly: binomial,
since N is fixed). Clustered (tau = 100, r = 0.7): f_M ~ (1/m) exp(-c m) with c = 0.14.

c is the weighted slope of -ln(m f_M) against m over 3 <= m <= 20, its tolerance 4 x
(standard error (+) the fit-range systematic, half the difference of the slopes over the
two halves of that range); the form exp(-c m)/m ("fits very well") is judged by the
chi-square of that fit.
"""
from __future__ import annotations

import numpy as np

from granukin.langevin.plotting import save, subplots

from . import Check, Row, goodness_of_fit, judge
from ._ring import box_runs, line_fit, slope_with_systematic

TITLE = "Fig. 9: box occupancy f_M(m), homogeneous and clustered (ring, N = 300, M = 100)"


def run(size, out):
    b = box_runs(size)
    check = Check("fig09_density_pdf", TITLE, size)
    h = b["homogeneous"]
    k = slice(0, 9)
    z = np.abs(h["f"][k] - h["binomial"][k]) / h["f_err"][k]
    check.rows.append(Row("max_m<=8 |f_M - binomial| / stderr, homogeneous", z.max(), None, 0.0,
                          z.max() < 4, "< 4 at each of the 9 occupancies (replica stderr)"))
    c = b["clustered"]
    m, f, e = c["m"], c["f"], c["f_err"]
    sel = (m >= 3) & (m <= 20) & (f > 0) & (e > 0)
    x, y, s = m[sel].astype(float), np.log(m[sel] * f[sel]), e[sel] / f[sel]
    slope, err, sys = slope_with_systematic(x, y, s)
    _, _, chi_sq, dof = line_fit(x, y, s)
    check.rows.append(goodness_of_fit("form exp(-c m)/m, clustered, 3 <= m <= 20", chi_sq, dof, "fits very well",
                                      note="block errors, taken independent across m"))
    check.rows.append(judge("c in f_M ~ exp(-c m)/m, clustered", -slope, err, 0.14, systematic=sys))
    check.figure = _plot(b, -slope, out / "fig09_density_pdf.png")
    return check


def _plot(b, c, path):
    fig, ax = subplots(figsize=(5.5, 4))
    h, cl = b["homogeneous"], b["clustered"]
    ax.errorbar(h["m"], h["f"], h["f_err"], fmt="x", label="tau = 0.01, r = 0.99")
    ax.plot(h["m"], h["binomial"], "-", lw=1, label="Poisson/binomial, lambda = 3")
    ok = cl["f"] > 0
    ax.errorbar(cl["m"][ok], cl["f"][ok], cl["f_err"][ok], fmt="+", label="tau = 100, r = 0.7")
    mm = np.arange(1, cl["m"].max() + 1)
    norm = np.sum(cl["f"][(cl["m"] >= 3) & (cl["m"] <= 20)]) / np.sum(
        np.exp(-0.14 * mm[(mm >= 3) & (mm <= 20)]) / mm[(mm >= 3) & (mm <= 20)])
    ax.plot(mm, norm * np.exp(-0.14 * mm) / mm, "--", label=f"exp(-0.14 m)/m (paper); fit c = {c:.3f}")
    ax.set_yscale("log")
    ax.set_xlabel("m")
    ax.set_ylabel("f_M(m)")
    ax.set_ylim(1e-5, 1)
    ax.legend(fontsize=7)
    return save(fig, path)
