"""Fig. 20: velocity pdfs restricted to particles with m = 1 and m = 5 others within R
(l << R << L), 2D Bird process, N = 10000, tau_c = 0.05, l = 0.22, tau = 100, r = 0.5:
closer to a Gaussian than the pdf of all particles (local equilibrium)."""
from __future__ import annotations

import math

import numpy as np

from granukin import scenes
from granukin.langevin.plotting import save, subplots

from . import Check, Row
from .fig12_correlation_1d import bird_scene

TITLE = "Velocity pdfs at fixed local density, Bird 2D (Fig. 20)"


def run(size, out):
    N, burn, dur = (600, 150.0, 30.0) if size == "quick" else (10000, 300.0, 300.0)
    R = 1.0
    res = scenes.run(bird_scene(2, N, 100.0, 0.5, 0.05, 0.22, burn, dur, 100, {
        "a2": True, "velocity_pdf": {"bins": 61, "v_max": 6.0},
        "velocity_pdf_at_density": {"R": R, "m": [1, 5], "bins": 61, "v_max": 6.0}}))["observables"]
    check = Check("fig20_velocity_pdf_at_density", TITLE, size)
    vp = res["velocity_pdf"]
    # for an isotropic law <v_x^4>/(3 <v_x^2>^2) - 1 equals the Sonine a2 of |v|
    a2_all, se = res["a2"]["value"], res["a2"]["stderr"]
    check.rows.append(Row("a2, all particles", a2_all, se, "> 0 (non-Gaussian)",
                          a2_all > 4 * se, "> 4 se"))
    rp = res["velocity_pdf_at_density"]
    fig, ax = subplots(figsize=(6, 4.2))
    for m in (1, 5):
        a2 = rp[f"a2_m{m}"]
        check.rows.append(Row(f"a2 per component, m = {m} within R = {R}", a2, None,
                              "< a2 of all particles", a2 < a2_all,
                              f"{rp[f'samples_m{m}']} velocity components"))
        sig = math.sqrt(rp[f"T_m{m}"])
        p = rp[f"pdf_m{m}"]
        ok = p > 0
        ax.semilogy(rp["v"][ok] / sig, p[ok] * sig, "o+"[m == 5], ms=4, label=f"m = {m}")
    sig = math.sqrt(vp["T"])
    ok = vp["pdf"] > 0
    ax.semilogy(vp["v"][ok] / sig, vp["pdf"][ok] * sig, "x", ms=3, label="all particles")
    u = np.linspace(-6, 6, 200)
    ax.semilogy(u, np.exp(-u * u / 2) / math.sqrt(2 * math.pi), "k--", lw=0.8, label="Gaussian")
    ax.set_ylim(1e-5, 1)
    ax.set_xlabel("v / sigma")
    ax.set_ylabel("P(v / sigma)")
    ax.set_title(f"Bird 2D, N={N}, tau=100, r=0.5, R={R} [{size}]", fontsize=9)
    ax.legend(fontsize=8)
    check.figure = save(fig, out / "fig20_velocity_pdf_at_density.png")
    check.notes = "sigma: the rms velocity of each set; R = 1 between l = 0.22 and L"
    return check
