"""Section IV, eq. (numerica): velocity pdf from local equilibrium, f_M ~ e^{-alpha m}/m and
T_M ~ m^-beta (alpha = 0.14, beta = 0.5): the normalised mixture against the paper's form,
both rescaled by their standard deviation as in Fig. 8."""
from __future__ import annotations

import numpy as np

from boxes import local_equilibrium as le
from scenes.output import pyplot, save

from . import Check, Row

TITLE = "Local-equilibrium velocity pdf, eq. (numerica) (sec. IV)"


def run(size, out):
    plt = pyplot()

    check = Check("sec4_local_equilibrium", TITLE, size)
    f, T = le.inelastic(0.14, 0.5, 400 if size == "quick" else 4000)
    x = np.linspace(-8, 8, 1601 if size == "quick" else 16001)
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for form, style in (("mixture", "b-"), ("paper", "r--")):
        p = le.rescaled_pdf(x, f, T, form)
        norm = float(np.trapezoid(p, x))
        var = float(np.trapezoid(p * x * x, x))
        kurt = float(np.trapezoid(p * x ** 4, x) / var ** 2)
        check.rows.append(Row(f"{form}: integral of P(v/sigma)", norm, None, "1", bool(abs(norm - 1) < 1e-6),
                              "< 1e-6 (trapezoid on [-8, 8])"))
        check.rows.append(Row(f"{form}: kurtosis <x^4>/<x^2>^2", kurt, None, "> 3 (non-Gaussian)",
                              bool(kurt > 3), "Gaussian gives 3"))
        ax.semilogy(x, p, style, label=f"{form}")
    ax.semilogy(x, np.exp(-x ** 2 / 2) / np.sqrt(2 * np.pi), "k:", label="Gaussian")
    ax.set_ylim(1e-6, 1)
    ax.set_xlabel("v / sigma")
    ax.set_ylabel("P(v / sigma)")
    ax.set_title(f"eq. (numerica): alpha=0.14, beta=0.5 [{size}]", fontsize=9)
    ax.legend(fontsize=8)
    check.figure = save(fig, out / "sec4_local_equilibrium.png")
    check.notes = ("the paper's form drops the T_M(m)^-1/2 of each Gaussian; comparison with the "
                   "measured pdf of Fig. 8 waits for the ring's velocity_pdf and T_M(m)")
    return check
