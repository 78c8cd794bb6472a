"""Fig. 24: box temperature T_M(m) of the 2D Bird process: constant for tau = 0.01,
r = 0.99, ~ m^-0.8 for tau = 100, r = 0.5; N = 10000, tau_c = 0.05, l = 0.22, M = 3200.

The quick size (N = 500, M = 160) judges only the homogeneous rows (not the paper's N);
the full size judges the clustered slope too (readings of T_M: see Fig. 23)."""
from __future__ import annotations

from .fig23_box_temperature_1d import temperature_check

TITLE = "Box temperature T_M(m), Bird 2D (Fig. 24)"


def run(size, out):
    if size == "quick":
        return temperature_check("fig24_box_temperature_2d", TITLE, 2, 500, 0.05, 0.22, 160, 0.8,
                                 size, out, 200.0, 30.0, fit_why="N = 500 is not the paper's N = 10000")
    return temperature_check("fig24_box_temperature_2d", TITLE, 2, 10000, 0.05, 0.22, 3200, 0.8,
                             size, out, 300.0, 1500.0)
