"""Section IV, generalised model: W ~ mu m^beta gives P_m = A e^{-alpha m}/m^beta; the
parameters of the fits of Figs. 21 and 22 (m^-1.95 e^-0.26 m at N=500, M=12000 in 1D;
m^-0.5 e^-0.097 m at N=10000, M=3200 in 2D) against the model at the same N, M, beta.
All three methods on one figure per case.

The Gillespie alpha (a system of M boxes) is judged against the model's exact law (M -> inf
at the same lambda = N/M) within 4 x (its standard error (+) a measured finite-M
systematic): the change of the Gillespie alpha when N and M are halved (an O(1/M) bias at M
is about that change; the law's alpha depends on lambda and beta only). Its form is judged
by the chi-square of the weighted fit."""
from __future__ import annotations

import numpy as np

from granukin import boxes
from granukin.boxes import fit
from granukin.langevin.plotting import save, subplots

from . import Check, Row, goodness_of_fit, judge
from .sec4_biased import three_methods

TITLE = "Power boxes model: P_m = A e^-alpha m / m^beta vs the fits of Figs. 21-22 (sec. IV)"

CASES = (("Fig. 21 (1D)", 500, 12000, 1.95, 0.26), ("Fig. 22 (2D)", 10000, 3200, 0.5, 0.097))


def run(size, out):
    check = Check("sec4_power", TITLE, size)
    fig, axes = subplots(1, 2, figsize=(10, 4.2))
    for ax, (name, N, M, beta, alpha_paper) in zip(axes, CASES):
        if size == "quick" and N > 3000:  # the master equation's dense Jacobian: keep quick small
            N, M = N // 10, M // 10
        hops = 1_000_000 if size == "quick" else 100_000_000
        law, a_exact, a_master, g, sim = three_methods(check, ax, "power", N, M, hops, seed=8,
                                                       beta=beta, form="power", label="")
        keep = law.P >= 1e-12 * law.P.max()
        f = fit(law.m[keep], law.P[keep], "power")
        check.rows.append(Row(f"{name}: beta of the exact law's fit", f.beta, 0.0, beta,
                              bool(abs(f.beta - beta) < 1e-8), "form e^-alpha m/m^beta, < 1e-8"))
        check.rows.append(Row(f"{name}: alpha of the model at N={N}, M={M}", a_exact, 0.0, alpha_paper,
                              None, "paper's alpha is a fit to particle data, not a model prediction",
                              claim=False))
        half = boxes.simulate("power", N // 2, M // 2, hops, beta=beta, rng=np.random.default_rng(9))
        g_half = fit(half.m, half.f_hop, "power", stderr=half.stderr_hop)
        check.rows.append(judge(f"{name}: alpha, Gillespie (power fit, beta free)", g.alpha, g.stderr["alpha"],
                                f"{a_exact:.4g} (exact)", target=a_exact, systematic=abs(g.alpha - g_half.alpha),
                                systematic_is="finite-M systematic |alpha(M) - alpha(M/2)|",
                                note=f"alpha(M/2) = {g_half.alpha:.4g} +- {g_half.stderr['alpha']:.2g}"))
        check.rows.append(goodness_of_fit(f"{name}: Gillespie f_M, form e^-alpha m/m^beta", g.chi2, g.dof,
                                          "e^-alpha m/m^beta", note=f"M = {M}, {hops:.0e} hops"))
        ax.set_title(f"{name}: power model beta={beta}, N={N}, M={M} [{size}]", fontsize=8)
        ax.set_xlabel("m")
        ax.set_ylabel("P_m")
        ax.legend(fontsize=7)
    check.figure = save(fig, out / "sec4_power.png")
    check.notes = ("at the figures' lambda = N/M and beta the model's alpha (3.19 for Fig. 21, "
                   "0.200 for Fig. 22 at full size) is not the paper's fitted alpha: the model gives "
                   "the functional form, alpha is set by lambda and beta.")
    return check
