"""Section IV, eq. (expo2): the biased model, alpha ~= 0.14 at N = 300, M = 100, by the
three methods (exact law, master equation, Gillespie) on one figure, and the sympy
derivation of the law substituted back into the master equation.

The model's alpha at the paper's point is an exact number (0.1303): the paper's "alpha ~=
0.14" is not judged against it, the row states the difference (0.14 is the paper's fit to
the ring's f_M, Fig. 9, which sec4_fit_ring judges). The claims judged are the paper's
formulas (sympy)."""
from __future__ import annotations

import numpy as np

from granukin import boxes
from granukin.boxes import symbolic
from granukin.langevin.plotting import save, subplots

from . import Check, Row, exact

TITLE = "Biased boxes model: P_m = A e^-alpha m / m, alpha at N=300, M=100 (sec. IV)"


def three_methods(check, ax, rates, N, M, hops, seed, beta=None, form="biased", label=""):
    """Exact (mean-field) law, master-equation stationary solve and Gillespie (per hop) for
    one model, drawn on ``ax``; appends rows for alpha and the Gillespie agreement.
    Returns ``(alpha_exact, alpha_master, gillespie fit)``."""
    law = boxes.stationary(rates, N, M, beta=beta)
    keep = law.P >= 1e-12 * law.P.max()
    a_exact = boxes.fit(law.m[keep], law.P[keep], form).alpha
    P_master = boxes.master_stationary(rates, N, M, beta=beta)[0]
    # Newton leaves an absolute error ~1e-18: fit where that is below 1e-10 relative
    kept = law.P >= 1e-8 * law.P.max()
    a_master = boxes.fit(law.m[kept], P_master[kept], form).alpha
    sim = boxes.simulate(rates, N, M, hops, beta=beta, rng=np.random.default_rng(seed))
    g = boxes.fit(sim.m, sim.f_hop, form, stderr=sim.stderr_hop)
    ok = sim.stderr_hop > 0
    m = law.m
    ax.semilogy(m[keep], law.P[keep], "k-", lw=1.0, label=f"{label}exact (mean field)")
    ax.semilogy(m[keep], P_master[keep], "c--", lw=1.5, label=f"{label}master, stationary")
    ax.errorbar(m[ok], sim.f_hop[ok], yerr=sim.stderr_hop[ok], fmt="o", ms=2.5, capsize=1,
                label=f"{label}Gillespie M={M}, {hops:.0e} hops")
    check.rows.append(Row(f"{label}max |P_master - P_exact|", float(np.abs(P_master - law.P).max()),
                          None, "0 (same law)", bool(np.abs(P_master - law.P).max() < 1e-10), "< 1e-10",
                          claim=False))
    return law, a_exact, a_master, g, sim


def run(size, out):
    N, M = 300, 100
    hops = 2_000_000 if size == "quick" else 200_000_000
    check = Check("sec4_biased", TITLE, size)
    fig, ax = subplots(figsize=(6, 4.2))
    law, a_exact, a_master, g, sim = three_methods(check, ax, "biased", N, M, hops, seed=4)
    # the model's alpha is exact (law and master equation): the paper's ~0.14 is not judged
    # against it, the difference is stated; the simulation is the same model at M = 100
    check.rows.append(exact("alpha, exact law (N=300, M->inf)", a_exact, "~0.14", 0.14,
                            what="model's exact", note="the paper's 0.14 is its fit to the ring (Fig. 9)"))
    check.rows.append(Row("alpha, master equation - exact law", a_master - a_exact, None, "0 (same law)",
                          bool(abs(a_master - a_exact) < 1e-8), "< 1e-8 (Newton's residual)", claim=False))
    check.rows.append(Row("alpha, Gillespie fit (M=100)", g.alpha, g.stderr["alpha"], "~0.14", None,
                          f"the same model at finite M: {(g.alpha - a_exact) / g.stderr['alpha']:.2g} se "
                          f"from the M -> inf law (its O(1/M) difference is not derived), "
                          f"{(0.14 - g.alpha) / g.stderr['alpha']:.2g} se below the paper's 0.14",
                          claim=False))
    check.rows.append(Row("alpha = -ln(1 - P0), exact law", float(-np.log(1 - law.P0)), 0.0,
                          f"{a_exact:.6g} (fit)", bool(abs(-np.log(1 - law.P0) - a_exact) < 1e-9),
                          "P0 = 1 - e^-alpha, < 1e-9", claim=False))
    # Gillespie (finite M = 100) against the mean-field law: agreement up to O(1/M)
    law_fin = boxes.finite_law("biased", 8, 4, average="hop")
    small = boxes.simulate("biased", 8, 4, 400_000 if size == "quick" else 40_000_000,
                           rng=np.random.default_rng(5))
    a = boxes.gillespie.agreement(small, law_fin.P, "hop")
    check.rows.append(Row("Gillespie vs enumerated finite law, N=8, M=4: max |z|", a["max_z"], None,
                          "0", a["passed"], f"< {a['threshold']:.2f} (t_15, p=0.001 Bonferroni over "
                          f"{a['bins']} bins)", claim=False))
    d = symbolic.biased()
    for key, what in (("z_is_one", "fugacity z = 1"), ("A_is_paper", "A = lambda (e^alpha - 1)"),
                      ("implicit_is_paper", "implicit equation for alpha"),
                      ("solves_master", "law solves the master equation")):
        check.rows.append(Row(f"sympy: {what}", float(d[key]), None, "1 (true)", bool(d[key]), "exact"))
    A = N / M * (np.exp(0.14) - 1)
    mm = np.arange(1, law.m[law.P >= 1e-12].max() + 1)
    ax.semilogy(mm, A * np.exp(-0.14 * mm) / mm, "r:", lw=1.2, label="paper: (1/m) e^-0.14 m")
    ax.set_xlabel("m")
    ax.set_ylabel("P_m")
    ax.set_title(f"biased model, N={N}, M={M} [{size}]", fontsize=9)
    ax.legend(fontsize=8)
    check.figure = save(fig, out / "sec4_biased.png")
    check.notes = ("the model's alpha at lambda = 3 is 0.1303 (N -> inf: the paper's implicit "
                   "equation gives the same); the paper's 0.14 is its fit to the ring data. "
                   "The paper's stationary equation under eq. (expo2) has a typo: the diagonal "
                   "term is (2 - P0) m P_m, not P0 m P_m.")
    return check
