"""Fig. 17: T_g, d2, chi and D against r for the 2D Bird process (N = 3000, tau_c = 0.5,
l = 0.63, tau = 100)."""
from __future__ import annotations

from .fig16_r_dependence_1d import r_dependence

TITLE = "T_g, d2, chi and D against r, Bird 2D (Fig. 17)"


def run(size, out):
    if size == "quick":
        return r_dependence("fig17_r_dependence_2d", TITLE, 2, 500, 0.63, [0.2, 0.5, 0.8, 0.95],
                            size, out, 100.0, 40.0, 5.0)
    return r_dependence("fig17_r_dependence_2d", TITLE, 2, 3000, 0.63,
                        [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99],
                        size, out, 300.0, 600.0, 10.0)
