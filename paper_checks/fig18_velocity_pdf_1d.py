"""Fig. 18: velocity pdfs of the 1D Bird process, Gaussian (tau = 0.01, r = 0.99) and
non-Gaussian (tau = 100, r = 0.5); N = 2000, tau_c = 0.5, l = 0.4."""
from __future__ import annotations

import math

import numpy as np

from granukin import scenes
from granukin.langevin.plotting import save, subplots

from . import Check, Row
from .fig12_correlation_1d import bird_scene

TITLE = "Velocity pdfs of the Bird process in 1D (Fig. 18)"


def pdf_check(name, title, d, N, tau_c, l, size, out, burn_in, duration):
    """Both regimes: the Sonine coefficient a2 (0 for a Gaussian; exactly -2/(N d + 2) for
    N independent Gaussian velocities) and the rescaled pdf P(v/sigma) on a log scale."""
    check = Check(name, title, size)
    fig, ax = subplots(figsize=(6, 4.2))
    for regime, tau, r in (("Gaussian", 0.01, 0.99), ("non-Gaussian", 100.0, 0.5)):
        res = scenes.run(bird_scene(d, N, tau, r, tau_c, l, burn_in, duration, 200, {
            "a2": True, "velocity_pdf": {"bins": 81, "v_max": 8.0}}))["observables"]
        a2 = res["a2"]
        bias = -2.0 / (N * d + 2)
        if regime == "Gaussian":
            check.rows.append(Row(f"a2 {regime} (tau={tau}, r={r})", a2["value"], a2["stderr"],
                                  0.0, abs(a2["value"] - bias) <= 4 * a2["stderr"],
                                  f"4 se about the finite-N value {bias:.2g}"))
        else:
            check.rows.append(Row(f"a2 {regime} (tau={tau}, r={r})", a2["value"], a2["stderr"],
                                  "> 0 (tails above the Gaussian)", a2["value"] > 4 * a2["stderr"],
                                  "> 4 se"))
        pdf = res["velocity_pdf"]
        sig = math.sqrt(pdf["T"])
        ok = pdf["pdf"] > 0
        ax.semilogy(pdf["v"][ok] / sig, pdf["pdf"][ok] * sig, "o", ms=3, label=f"tau={tau}, r={r}")
    u = np.linspace(-6, 6, 200)
    ax.semilogy(u, np.exp(-u * u / 2) / math.sqrt(2 * math.pi), "k--", label="Gaussian")
    ax.set_xlabel("v / sigma")
    ax.set_ylabel("P(v / sigma)")
    ax.set_ylim(1e-6, 1)
    ax.set_title(f"Bird {d}D, N={N}, tau_c={tau_c}, l={l} [{size}]", fontsize=9)
    ax.legend(fontsize=8)
    check.figure = save(fig, out / f"{name}.png")
    return check


def run(size, out):
    if size == "quick":
        return pdf_check("fig18_velocity_pdf_1d", TITLE, 1, 500, 0.5, 0.4, size, out, 100.0, 100.0)
    return pdf_check("fig18_velocity_pdf_1d", TITLE, 1, 2000, 0.5, 0.4, size, out, 500.0, 2000.0)
