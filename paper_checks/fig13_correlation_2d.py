"""Fig. 13: C(R) of the 2D Bird process, clustered (tau = 100, r = 0.5: d2 = 1.45) and
homogeneous (tau = 0.01, r = 0.99: d2 = 2); N = 5000, tau_c = 0.5, l = 0.71."""
from __future__ import annotations

from .fig12_correlation_1d import correlation_check

TITLE = "C(R) and d2 of the Bird process in 2D (Fig. 13)"


def run(size, out):
    if size == "quick":
        return correlation_check("fig13_correlation_2d", TITLE, 2, 1000, 0.5, 0.71, (1.45, 2.0), size, out,
                                 burn_in=60.0, duration=20.0, R_max=8.0, paper_N=5000)
    return correlation_check("fig13_correlation_2d", TITLE, 2, 5000, 0.5, 0.71, (1.45, 2.0), size, out,
                             burn_in=300.0, duration=300.0, R_max=17.0, paper_N=5000)
