"""Fig. 25: rescaled velocity pdfs of the 2D Bird process and their tails: (a) N = 10000,
tau = 0.01, r = 0.99, Gaussian; (b) N = 3000, tau = 5, r = 0.5 (tau_c = 0.5, l = 0.63),
exp(-v^(3/2)/1.25); (c) N = 10000, tau = 100, r = 0.2, exp(-v/0.7); (a), (c): tau_c = 0.05,
l = 0.22.

Each tail is fitted by weighted least squares, log P = c - |v/sigma|^k / b over |v| >= 1.5
sigma (weights (P/se)^2), for k = 2, 1.5, 1; the paper's form is judged by its chi-square,
and its b by judge(): the fit's standard error and a fit-range systematic, half the
difference of b fitted on the two halves of the tail window (in |v|). At quick size
(N = 800, 30 time units) the tails beyond 3 sigma are too thin to judge: shown, not judged.
Seeds: bird_scene's (fig12)."""
from __future__ import annotations

import math

import numpy as np
from scipy import stats

from granukin import scenes
from granukin.langevin.plotting import save, subplots

from . import Check, Row, goodness_of_fit, judge
from .fig12_correlation_1d import bird_scene

TITLE = "Velocity tails of the Bird process in 2D (Fig. 25)"

CASES = (("a", 0.01, 0.99, 0.05, 0.22, 2.0, None), ("b", 5.0, 0.5, 0.5, 0.63, 1.5, 1.25),
         ("c", 100.0, 0.2, 0.05, 0.22, 1.0, 0.7))


def tail_fit(u, pdf, se, k, u_min, u_max=np.inf):
    """Weighted fit of log P = c - |u|^k / b over u_min <= |u| < u_max: ``(b, its standard
    error, chi2, dof)``."""
    sel = (np.abs(u) >= u_min) & (np.abs(u) < u_max) & (pdf > 0) & (se > 0)
    x = np.abs(u[sel]) ** k
    y = np.log(pdf[sel])
    w = (pdf[sel] / se[sel]) ** 2
    A = np.c_[np.ones(x.size), -x]
    cov = np.linalg.inv((A * w[:, None]).T @ A)
    coef = cov @ (A * w[:, None]).T @ y
    chi2 = float(np.sum(w * (A @ coef - y) ** 2))
    return 1.0 / coef[1], math.sqrt(cov[1, 1]) / coef[1] ** 2, chi2, int(x.size - 2)


def run(size, out):
    check = Check("fig25_velocity_tails_2d", TITLE, size)
    fig, ax = subplots(figsize=(6, 4.2))
    for name, tau, r, tau_c, l, k_paper, b_paper in CASES:
        N = {"quick": 800, "full": 3000 if name == "b" else 10000}[size]
        burn, dur = (100.0, 30.0) if size == "quick" else (300.0, 1000.0)
        pdf = scenes.run(bird_scene(2, N, tau, r, tau_c, l, burn, dur, 200, {
            "velocity_pdf": {"bins": 81, "v_max": 8.0}}))["observables"]["velocity_pdf"]
        sig = math.sqrt(pdf["T"])
        u, p, se = pdf["v"] / sig, pdf["pdf"] * sig, pdf["stderr"] * sig
        fits = {k: tail_fit(u, p, se, k, 1.5) for k in (2.0, 1.5, 1.0)}
        best = min(fits, key=lambda k: fits[k][2] / max(fits[k][3], 1))
        why = "quick size: the tail beyond 3 sigma is not resolved" if size == "quick" else None
        check.rows.append(Row(f"({name}) best tail exponent of 2, 1.5, 1 (tau={tau}, r={r})", best, None,
                              k_paper, None, "smallest chi2/dof, |v| >= 1.5 sigma", claim=False))
        b, se_b, chi2, dof = fits[k_paper]
        form = goodness_of_fit(f"({name}) form exp(-|v/sigma|^{k_paper:g}/b), |v| >= 1.5 sigma", chi2, dof,
                               f"exp(-|v|^{k_paper:g}/b)", why_not=why)
        check.rows.append(form)
        if b_paper is not None:
            top = float(np.max(np.abs(u[(p > 0) & (se > 0)])))
            mid = 0.5 * (1.5 + top)
            halves = [tail_fit(u, p, se, k_paper, lo, hi)[0] for lo, hi in ((1.5, mid), (mid, np.inf))]
            check.rows.append(judge(f"({name}) b of exp(-|v/sigma|^{k_paper:g}/b)", b, se_b, b_paper,
                                    systematic=abs(halves[0] - halves[1]) / 2,
                                    systematic_is="fit-range systematic (the tail's two halves)",
                                    why_not=why, form_p=float(stats.chi2.sf(chi2, dof)) if dof > 0 else None))
        ok = p > 0
        ax.semilogy(u[ok], p[ok], "o", ms=3, label=f"({name}) tau={tau}, r={r}")
    uu = np.linspace(-6, 6, 200)
    ax.semilogy(uu, np.exp(-uu ** 2 / 2) / math.sqrt(2 * math.pi), "k--", lw=0.8, label="Gaussian")
    ax.set_ylim(1e-6, 1)
    ax.set_xlabel("v / sigma")
    ax.set_ylabel("P(v / sigma)")
    ax.set_title(f"Bird 2D [{size}]", fontsize=9)
    ax.legend(fontsize=8)
    check.figure = save(fig, out / "fig25_velocity_tails_2d.png")
    return check
