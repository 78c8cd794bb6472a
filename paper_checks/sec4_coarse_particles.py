"""Section IV: the coarse-graining of eq. (poisson) applied to f_M(m) measured in the ring
(section II): f_M measured in M_small = R M boxes, convolved R-fold (independent boxes),
against f_M measured directly in M boxes of the same run, in both regimes."""
from __future__ import annotations

import numpy as np

from granukin import boxes, scenes
from granukin.langevin.plotting import save, subplots

from . import Check, Row

TITLE = "Coarse-graining measured f_M(m): ring, homogeneous and clustered (sec. IV)"


def _scene(M, tau, r, N, duration):
    # the clustered ring collapses without the TC model (paper section II); t_c = 1e-5
    tc = 1e-5 if tau > 1 else 0.0
    return {"model": "ring", "seed": 3, "params": {"N": N, "tau": tau, "r": r, "dt": 0.01, "tc": tc},
            "time": {"burn_in": duration / 10, "duration": duration}, "observe": {"density_pdf": {"M": M}}}


def run(size, out):
    N, M, R = 300, 100, 10
    duration = 50.0 if size == "quick" else 5000.0
    check = Check("sec4_coarse_particles", TITLE, size)
    fig, ax = subplots(figsize=(6, 4.2))
    for (tau, r), style in (((0.01, 0.99), "o"), ((100.0, 0.7), "s")):
        small = scenes.run(_scene(R * M, tau, r, N, duration))["observables"]["density_pdf"]
        big = scenes.run(_scene(M, tau, r, N, duration))["observables"]["density_pdf"]
        n = big["f"].size - 1
        cg = boxes.coarse_grain(small["f"], R, n=n)
        tv = float(0.5 * np.abs(cg - big["f"]).sum())
        check.rows.append(Row(f"TV(coarse-grained f_{R * M}, measured f_{M}), tau={tau}, r={r}", tv, None,
                              "~0 if boxes are independent", None, "no paper number: a finding", claim=False))
        ax.semilogy(big["m"], np.where(big["f"] > 0, big["f"], np.nan), style, ms=3,
                    label=f"measured, M={M}, tau={tau}, r={r}")
        ax.semilogy(np.arange(n + 1), np.where(cg > 1e-12, cg, np.nan), "-", lw=1,
                    label=f"f_{R * M} coarse-grained R={R}")
    ax.set_xlabel("m")
    ax.set_ylabel("f_M(m)")
    ax.set_title(f"ring N={N}: coarse-graining measured f_M [{size}]", fontsize=9)
    ax.legend(fontsize=7)
    check.figure = save(fig, out / "sec4_coarse_particles.png")
    check.notes = ("homogeneous: the convolution of the small-box law reproduces the big-box law "
                   "(Poisson); clustered: it does not, boxes are correlated. The quick run is short "
                   "(particles move little at tau = 0.01), so its numbers are indicative only.")
    return check
