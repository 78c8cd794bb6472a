"""Fig. 23: box temperature T_M(m) of the 1D Bird process: constant for tau = 0.01,
r = 0.99, ~ m^-0.8 for tau = 100, r = 0.5; N = 500, tau_c = 0.5, l = 0.4, M = 12000.

Two readings of T_M. The paper's formula (section II) is (1/m) sum_j (v_j - <v>_m)^2 with
<v>_m "the average velocity (typically close to zero when m >> 1) in the box"; section IV
then builds the global velocity pdf, eq. (numerica), as a mixture of zero-mean Gaussians
of variance T_M(m), which needs the variance about zero, (1/m) sum_j v_j^2 (the box mean
is not small here: a cluster moves as a whole). Measured over 5e4 time units (2026-12-14):
about zero, T_M ~ m^-0.72 (+- 0.01, m = 1..7), the paper's m^-0.8; about the box mean,
T_M m/(m-1) flat (0.008 at every m: the boxes, w = 0.042, are ten times narrower than l, so
they sample the inside of a cluster). The same reading about zero gives the ring's Fig. 10
too: beta = 0.507 +- 0.013 (fit-range systematic 0.013) over m = 3..15 against the paper's
0.5, where the box mean gives 0.43 (ring N = 300, M = 100, tau = 100, r = 0.7, 4000 time
units). The verdict is on the reading about zero (full size; the quick run stops before the
clustered state is stationary); the box-mean reading is printed beside it, not judged.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.stats import chi2

from granukin.langevin.plotting import save, subplots

from . import Check, K, Row, goodness_of_fit, judge
from ._ring import line_fit, slope_with_systematic
from .fig21_density_pdf_1d import MIN_BOXES, QUICK_TRANSIENT, box_runs

TITLE = "Box temperature T_M(m), Bird 1D (Fig. 23)"


def log_slope(m, T, se):
    """``(slope, stderr, systematic, chi2, dof)`` of log T against log m (weights from se),
    the systematic half the difference of the slopes over the lower and upper halves of m;
    NaN where fewer than 3 points."""
    sel = np.isfinite(T) & np.isfinite(se) & (se > 0) & (T > 0)
    if sel.sum() < 3:
        return float("nan"), float("nan"), float("nan"), float("nan"), 0
    x, y, e = np.log(m[sel]), np.log(T[sel]), se[sel] / T[sel]
    return (*slope_with_systematic(x, y, e), *line_fit(x, y, e)[2:])


def temperature_check(name, title, d, N, tau_c, l, M, gamma_paper, size, out, burn_in, duration,
                      samples=200, fit_why=None):
    """Homogeneous: T_M(m) = T_g at every m with both estimators (unbiased: about zero,
    and about the box mean times m/(m-1)); clustered: the slope of log T_M against log m
    (-gamma) about zero, judged with 4 x (stderr (+) fit-range systematic), and about the
    box mean, not judged. m enters a fit when its boxes were seen >= MIN_BOXES times.
    ``fit_why``: why this size does not judge the clustered slope (None: it does)."""
    check = Check(name, title, size)
    runs = box_runs(d, N, tau_c, l, M, burn_in, duration, samples)
    fig, ax = subplots(figsize=(6, 4.2))
    check.notes = (f"m with boxes seen >= {MIN_BOXES} times; about zero: (1/m) sum v^2 (eq. "
                   f"numerica's variance); about the box mean: the paper's printed formula, "
                   f"unbiased by m/(m-1)")
    for regime, (tau, r, obs) in runs.items():
        box = obs["box_temperature"]
        m = box["m"].astype(float)
        enough = box["boxes"] >= MIN_BOXES
        T0, se0 = box["T_zero"][enough], box["stderr_zero"][enough]
        two = enough & (m >= 2)
        Tb = box["T_unbiased"][two]
        seb = box["stderr"][two] * m[two] / (m[two] - 1)
        if regime == "homogeneous":
            Tg = obs["T_g"]
            for label, T, se in (("about zero", T0, se0), ("box mean, x m/(m-1)", Tb, seb)):
                ok = np.isfinite(se) & (se > 0)
                z = np.abs(T[ok] - Tg["value"]) / np.hypot(se[ok], Tg["stderr"])
                check.rows.append(Row(f"max |T_M - T_g|/se ({label}), tau={tau}, r={r}",
                                      float(z.max()) if z.size else float("nan"), None,
                                      "0 (T_M = T_g: constant)", bool(z.max() < 4) if z.size else None,
                                      f"< 4 over {z.size} values of m" if z.size else "no m seen enough"))
        else:
            s, err, sys, chi_sq, dof = log_slope(m[enough], T0, se0)
            sb, errb, sysb, chib, dofb = log_slope(m[two], Tb, seb)
            pb = float(chi2.sf(chib, dofb)) if dofb >= 1 else float("nan")
            span = f"m = 1..{int(m[enough][-1])}"
            check.rows.append(goodness_of_fit(f"form m^-gamma, T_M about zero, {span}, tau={tau}, r={r}",
                                              chi_sq, dof, f"~ m^-{gamma_paper}", why_not=fit_why,
                                              note="block errors, taken independent across m"))
            p = float(chi2.sf(chi_sq, dof)) if dof >= 1 else None
            reading = (f"matches only with T_M about zero (eq. numerica's variance); about the box mean "
                       f"(the formula as printed, x m/(m-1)) the slope is {sb:.2g} +- {errb:.2g}, "
                       f"{abs(sb + gamma_paper) / math.hypot(errb, sysb):.2g} x (stderr (+) systematic "
                       f"{sysb:.2g}) from -{gamma_paper}, form p = {pb:.2g}")
            check.rows.append(judge(f"slope of log T_M about zero, {span}, tau={tau}, r={r}", s, err,
                                    -gamma_paper, systematic=sys, why_not=fit_why, form_p=p,
                                    note=reading if fit_why is None else ""))
            check.rows.append(Row(f"slope of log T_M about the box mean x m/(m-1), tau={tau}, r={r}",
                                  sb, errb, -gamma_paper, None,
                                  f"the paper's formula read literally (fit-range systematic "
                                  f"{sysb:.2g}, form p = {pb:.2g}); eq. (numerica) needs the variance "
                                  f"about zero", claim=False))
            if math.isfinite(s):
                c = np.exp(np.mean(np.log(T0) + gamma_paper * np.log(m[enough])))
                ax.plot(m[enough], c * m[enough] ** -gamma_paper, "k--", lw=0.8,
                        label=f"paper m^-{gamma_paper}")
            if math.isfinite(sb) and abs(sb + gamma_paper) > K * math.hypot(errb, sysb):
                check.notes += (f". Finding: about the box mean T_M(m) is not m^-{gamma_paper} "
                                f"(slope {sb:.2f} +- {errb:.2g}, systematic {sysb:.2g}): the boxes "
                                f"sample the inside of clusters, whose spread does not depend on m")
        ax.errorbar(m[enough], T0, se0, fmt="o", ms=3, label=f"tau={tau}, r={r}: about zero")
        ax.errorbar(m[two], Tb, seb, fmt="x", ms=4, label=f"tau={tau}, r={r}: about box mean x m/(m-1)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("m")
    ax.set_ylabel("T_M(m)")
    ax.set_title(f"Bird {d}D, N={N}, M={M}, tau_c={tau_c}, l={l} [{size}]", fontsize=9)
    ax.legend(fontsize=7)
    check.figure = save(fig, out / f"{name}.png")
    return check


def run(size, out):
    if size == "quick":
        return temperature_check("fig23_box_temperature_1d", TITLE, 1, 500, 0.5, 0.4, 12000, 0.8,
                                 size, out, 100.0, 200.0, samples=200, fit_why=QUICK_TRANSIENT)
    return temperature_check("fig23_box_temperature_1d", TITLE, 1, 500, 0.5, 0.4, 12000, 0.8,
                             size, out, 500.0, 5000.0, samples=5000)
