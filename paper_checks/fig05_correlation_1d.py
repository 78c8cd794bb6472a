"""Fig. 5: the correlation integral C(R) of the ring, N = 200, tau = 100: clustered
(r = 0.6, d2 = 0.59) and near elastic (r = 0.99, d2 = 1).

d2 is the slope of ln C against ln R over the detected scaling window (langevin.spatial.fit_d2),
with tolerance 4 x (block stderr (+) fit-range systematic). The paper's 0.59 is judged only at
full size: a quick run resolves that d2 < 1, not its second digit. The runs use the TC model
(tc = 1e-5) where the paper discarded collapsing runs; neither the paper's fit range nor its
run length is stated.
"""
from __future__ import annotations

from scenes.output import pyplot, save

from . import Check, Row
from ._ring import CORRELATION, d2_with_systematic, ring, tolerance

TITLE = "Fig. 5: correlation integral C(R) and d2 (ring, N = 200, tau = 100)"
CASES = (("clustered", 0.6, 0.59), ("near elastic", 0.99, 1.0))


def run(size, out):
    duration = 2000.0 if size == "quick" else 40000.0
    check = Check("fig05_correlation_1d", TITLE, size)
    curves = {}
    for name, r, paper in CASES:
        o = ring(200, 100.0, r, 0.01, 500.0, duration, {"correlation_integral": CORRELATION}, seed=5)
        ci = o["correlation_integral"]
        d2, err, sys = d2_with_systematic(ci)
        tol = tolerance(err, sys)
        curves[name] = (r, ci)
        window = f"fit R in [{ci['fit_range'][0]:.2g}, {ci['fit_range'][1]:.2g}]"
        if name == "clustered" and size == "quick":
            check.rows.append(Row(f"d2 {name} (r = {r})", d2, err, "< 1", 1 - d2 > tol,
                                  f"below 1 by {tol:.2g}: 4 x (stderr (+) systematic {sys:.2g}); {window}"))
            check.rows.append(Row(f"d2 {name} (r = {r}) against the paper", d2, err, paper, None,
                                  "judged at full size only"))
        else:
            check.rows.append(Row(f"d2 {name} (r = {r})", d2, err, paper, abs(d2 - paper) < tol,
                                  f"+-{tol:.2g}: 4 x (stderr (+) systematic {sys:.2g}); {window}"))
    check.figure = _plot(curves, out / "fig05_correlation_1d.png")
    return check


def _plot(curves, path):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 4))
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
