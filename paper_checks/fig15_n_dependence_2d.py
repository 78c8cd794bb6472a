"""Fig. 15: T_g, d2 and chi against N for the 2D Bird process (tau_c = 0.5, l = 0.63,
tau = 100, r = 0.5)."""
from __future__ import annotations

from .fig14_n_dependence_1d import n_dependence

TITLE = "T_g, d2 and chi against N, Bird 2D (Fig. 15)"


def run(size, out):
    if size == "quick":
        return n_dependence("fig15_n_dependence_2d", TITLE, 2, [500, 1000, 2000], 0.63, size, out,
                            burn_in=60.0, duration=40.0, R_max=6.0, verdict=False)
    return n_dependence("fig15_n_dependence_2d", TITLE, 2, [500, 1000, 2000, 5000, 10000], 0.63,
                        size, out, burn_in=300.0, duration=300.0, R_max=10.0)
