"""Section IV, eq. (expo): the unbiased model's law P_m = A e^{-c m}, A = 1 - e^{-c},
c = ln(1 + 1/lambda), by the three methods on one figure, and the finite system's law."""
from __future__ import annotations

import numpy as np

from granukin import boxes
from granukin.boxes import symbolic
from granukin.langevin.plotting import save, subplots

from . import Check, Row
from .sec4_biased import three_methods

TITLE = "Unbiased boxes model: P_m = A e^-c m, c = ln(1 + 1/lambda) (sec. IV, eq. expo)"


def run(size, out):
    N, M = 300, 100
    lam = N / M
    c = float(np.log(1 + 1 / lam))
    hops = 2_000_000 if size == "quick" else 200_000_000
    check = Check("sec4_unbiased", TITLE, size)
    fig, ax = subplots(figsize=(6, 4.2))
    law, c_exact, c_master, g, sim = three_methods(check, ax, "unbiased", N, M, hops, seed=6,
                                                   form="unbiased")
    check.rows.append(Row("c, exact law", c_exact, 0.0, f"{c:.6g}", bool(abs(c_exact - c) < 1e-9), "< 1e-9"))
    check.rows.append(Row("c, master equation", c_master, 0.0, f"{c:.6g}", bool(abs(c_master - c) < 1e-9),
                          "< 1e-9"))
    check.rows.append(Row("A = P_0, exact law", law.P0, 0.0, f"{1 - np.exp(-c):.6g}",
                          bool(abs(law.P0 - (1 - np.exp(-c))) < 1e-12), "< 1e-12"))
    # Gillespie at finite M against the finite system's exact law (product measure)
    for avg in ("hop", "time"):
        fin = boxes.product_law("unbiased", N, M, average=avg)
        a = boxes.gillespie.agreement(sim, fin.P, avg)
        check.rows.append(Row(f"Gillespie vs finite law (per {avg}): max |z|", a["max_z"], None, "0",
                              a["passed"], f"< {a['threshold']:.2f} (t_15, p=0.001 Bonferroni over "
                              f"{a['bins']} bins)", claim=False))
    fin = boxes.product_law("unbiased", N, M)
    ax.semilogy(fin.m[fin.P > 1e-12], fin.P[fin.P > 1e-12], "g-.", lw=1, label=f"finite law, M={M}")
    d = symbolic.unbiased()
    for key, what in (("c_is_paper", "c = ln(1 + 1/lambda)"), ("A_is_paper", "A = 1 - e^-c"),
                      ("solves_master", "law solves the master equation")):
        check.rows.append(Row(f"sympy: {what}", float(d[key]), None, "1 (true)", bool(d[key]), "exact"))
    ax.set_xlabel("m")
    ax.set_ylabel("P_m")
    ax.set_title(f"unbiased model, N={N}, M={M} [{size}]", fontsize=9)
    ax.legend(fontsize=8)
    check.figure = save(fig, out / "sec4_unbiased.png")
    check.notes = ("Gillespie at M = 100 follows the finite system's law (uniform over "
                   "compositions), which tends to the geometric law as M grows.")
    return check
