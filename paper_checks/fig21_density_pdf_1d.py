"""Fig. 21: f_M(m) of the 1D Bird process: Poisson (lambda = N/M = 0.04) for tau = 0.01,
r = 0.99 and m^-1.95 exp(-0.26 m) for tau = 100, r = 0.5; N = 500, tau_c = 0.5, l = 0.4,
M = 12000."""
from __future__ import annotations

import math

import numpy as np

import scenes
from scenes.output import pyplot, save

from . import Check, Row
from .fig12_correlation_1d import bird_scene

TITLE = "Density distribution f_M(m), Bird 1D (Fig. 21)"


def fit_power_exp(m, f, w):
    """Weighted least squares of log f = c - beta log m - alpha m over m >= 1 with f > 0;
    returns (beta, alpha) and their standard errors."""
    sel = (m >= 1) & (f > 0) & np.isfinite(w) & (w > 0)
    A = np.c_[np.ones(sel.sum()), -np.log(m[sel]), -m[sel]]
    W = np.sqrt(w[sel])
    coef, *_ = np.linalg.lstsq(A * W[:, None], np.log(f[sel]) * W, rcond=None)
    cov = np.linalg.inv((A * w[sel][:, None]).T @ A)
    return coef[1:], np.sqrt(np.diag(cov))[1:]


def box_runs(d, N, tau_c, l, M, burn_in, duration, what):
    """The two regimes' observables: the box observable ``what`` and T_g."""
    out = {}
    for regime, tau, r in (("homogeneous", 0.01, 0.99), ("clustered", 100.0, 0.5)):
        out[regime] = (tau, r, scenes.run(bird_scene(d, N, tau, r, tau_c, l, burn_in, duration, 200,
                                                     {what: {"M": M}, "T_g": True}))["observables"])
    return out


def density_check(name, title, d, N, tau_c, l, M, paper_fit, size, out, burn_in, duration,
                  verdict=True):
    """Homogeneous: f_M against the binomial law, in standard errors (a verdict only when
    the run is longer than the time to diffuse across a box many times, else the blocks
    are not independent); clustered: the fit m^-beta exp(-alpha m) and the excess tail."""
    plt = pyplot()

    check = Check(name, title, size)
    runs = box_runs(d, N, tau_c, l, M, burn_in, duration, "density_pdf")
    fig, ax = plt.subplots(figsize=(6, 4.2))
    tau, r, f = runs["homogeneous"]
    f = f["density_pdf"]
    # homogeneous: the deviation from the binomial law of independent particles, in se
    ok = f["stderr"] > 0
    z = np.abs(f["f"][ok] - f["binomial"][ok]) / f["stderr"][ok]
    check.rows.append(Row(f"max |f - binomial|/se, tau={tau}, r={r}", float(z.max()), None,
                          "0 (Poisson)", bool(z.max() < 4.5) if verdict else None,
                          f"< 4.5 (Bonferroni over {ok.sum()} values of m at p ~ 1e-4)"))
    ax.semilogy(f["m"], np.where(f["f"] > 0, f["f"], np.nan), "o", ms=3, label=f"tau={tau}, r={r}")
    ax.semilogy(f["m"], f["poisson"], "k--", lw=0.8, label=f"Poisson lambda={N / M:.3g}")
    tau, r, f = runs["clustered"]
    f = f["density_pdf"]
    # weights of log f: (f / se)^2
    w = np.where(f["stderr"] > 0, (f["f"] / np.where(f["stderr"] > 0, f["stderr"], 1.0)) ** 2, 0.0)
    (beta, alpha), (sb, sa) = fit_power_exp(f["m"].astype(float), f["f"], w)
    check.rows.append(Row(f"beta of m^-beta e^-alpha m, tau={tau}, r={r}", float(beta), float(sb),
                          paper_fit[0], None, "fit of the paper, no error given"))
    check.rows.append(Row(f"alpha of m^-beta e^-alpha m, tau={tau}, r={r}", float(alpha), float(sa),
                          paper_fit[1], None, "fit of the paper, no error given"))
    m5 = max(3, int(math.ceil(3 * N / M)))
    tail = float(f["f"][f["m"] >= m5].sum())
    ref = float(f["binomial"][f["m"] >= m5].sum())
    check.rows.append(Row(f"P(m >= {m5}) clustered / homogeneous law", tail / max(ref, 1e-300), None,
                          ">> 1 (clusters)", tail > 10 * ref, "> 10"))
    ax.semilogy(f["m"], np.where(f["f"] > 0, f["f"], np.nan), "s", ms=3, label=f"tau={tau}, r={r}")
    m = np.arange(1, f["m"].max() + 1)
    sel = (f["m"] >= 1) & (f["f"] > 0)
    c = np.exp(np.mean(np.log(f["f"][sel]) + beta * np.log(f["m"][sel]) + alpha * f["m"][sel]))
    ax.semilogy(m, c * m ** -beta * np.exp(-alpha * m), "k-", lw=0.8,
                label=f"m^-{beta:.2f} exp(-{alpha:.3f} m)")
    if not verdict:
        check.notes = ("no verdict on the homogeneous law at this size: the run is shorter than "
                       "the time particles take to diffuse across a box (D = T_F tau = 0.01)")
    ax.set_xlabel("m")
    ax.set_ylabel("f_M(m)")
    ax.set_title(f"Bird {d}D, N={N}, M={M}, tau_c={tau_c}, l={l} [{size}]", fontsize=9)
    ax.legend(fontsize=8)
    check.figure = save(fig, out / f"{name}.png")
    return check


def run(size, out):
    if size == "quick":
        return density_check("fig21_density_pdf_1d", TITLE, 1, 500, 0.5, 0.4, 12000, (1.95, 0.26),
                             size, out, 100.0, 200.0)
    return density_check("fig21_density_pdf_1d", TITLE, 1, 500, 0.5, 0.4, 12000, (1.95, 0.26),
                         size, out, 500.0, 5000.0)
