"""Fig. 5: the correlation integral C(R) of the ring, N = 200, tau = 100: clustered
(r = 0.6, d2 = 0.59) and near elastic (r = 0.99, d2 = 1).

C(R) is computed as the paper's eq. (co_fun) defines it, the N pairs i = j included
(C = 1/N + (1 - 1/N) C_pairs; ``include_self``): the constant 1/N flattens log C at small R,
and d2 fitted on the pairs i != j alone (DESIGN.md's definition) is higher (0.66 against
0.60 here); that value is printed too, not judged against the paper's number. d2 is the slope
of ln C against ln R over the detected scaling window (langevin.spatial.fit_d2), with
tolerance 4 x (block stderr (+) fit-range systematic). The runs use the TC model (tc = 1e-5)
where the paper discarded collapsing runs: d2 moves by less than 0.005 for tc from 1e-7 to
1e-3, and by 0.01 from dt = 0.01 to 0.003 (measured at the quick size).
"""
from __future__ import annotations

import numpy as np

from granukin.langevin.plotting import save, subplots
from granukin.langevin.spatial import fit_d2

from . import Check, Row
from ._ring import CORRELATION, d2_with_systematic, ring, tolerance

TITLE = "Fig. 5: correlation integral C(R) and d2 (ring, N = 200, tau = 100)"
CASES = (("clustered", 0.6, 0.59), ("near elastic", 0.99, 1.0))


def run(size, out):
    duration = 2000.0 if size == "quick" else 40000.0
    check = Check("fig05_correlation_1d", TITLE, size)
    curves = {}
    for name, r, paper in CASES:
        o = ring(200, 100.0, r, 0.01, 500.0, duration,
                 {"correlation_integral": {**CORRELATION, "include_self": True}}, seed=5)
        ci = o["correlation_integral"]
        d2, err, sys = d2_with_systematic(ci)
        tol = tolerance(err, sys)
        curves[name] = (r, ci)
        window = f"fit R in [{ci['fit_range'][0]:.2g}, {ci['fit_range'][1]:.2g}]"
        check.rows.append(Row(f"d2 {name} (r = {r}), eq. (co_fun)", d2, err, paper, abs(d2 - paper) < tol,
                              f"+-{tol:.2g}: 4 x (stderr (+) systematic {sys:.2g}); {window}"))
        pairs = (np.asarray(ci["C"]) - 1 / 200) / (1 - 1 / 200)      # the pairs i != j alone
        check.rows.append(Row(f"d2 {name} (r = {r}), pairs i != j", fit_d2(ci["R"], pairs)[0], None,
                              paper, None, "DESIGN.md's C(R): another quantity than the paper's"))
    check.figure = _plot(curves, out / "fig05_correlation_1d.png")
    return check


def _plot(curves, path):
    fig, ax = subplots(figsize=(5.5, 4))
    for name, (r, ci) in curves.items():
        ax.errorbar(ci["R"], ci["C"], ci["stderr"], fmt="o", ms=3, label=f"r = {r}: d2 = {ci['d2']:.2f}")
        ax.plot(ci["R"], ci["fit"], "k-", lw=0.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("R")
    ax.set_ylabel("C(R)")
    ax.set_title("Fig. 5 (ring, N = 200, tau = 100)", fontsize=9)
    ax.legend(fontsize=8)
    return save(fig, path)
