"""Fig. 22: f_M(m) of the 2D Bird process: Poisson (lambda = 3.125) for tau = 0.01, r = 0.99
and m^-0.5 exp(-0.097 m) for tau = 100, r = 0.5; N = 10000, tau_c = 0.05, l = 0.22, M = 3200.

The quick size (N = 500, M = 160: the same lambda and box side) judges neither the form nor
the exponents (not the paper's N), the full size both. Neither judges the homogeneous law:
its blocks (30/16 and 1500/16 time units) are not 4 times longer than the time a particle
takes to diffuse across the longer box side (250 and 200 time units: sides L/10 = 2.24 and
L/50 = 2, D = T_F tau = 0.01); that needs 1.3e4 time units or independent replicas."""
from __future__ import annotations

from .fig21_density_pdf_1d import density_check

TITLE = "Density distribution f_M(m), Bird 2D (Fig. 22)"


def run(size, out):
    if size == "quick":
        return density_check("fig22_density_pdf_2d", TITLE, 2, 500, 0.05, 0.22, 160, (0.5, 0.097),
                             size, out, 200.0, 30.0, fit_why="N = 500 is not the paper's N = 10000")
    return density_check("fig22_density_pdf_2d", TITLE, 2, 10000, 0.05, 0.22, 3200, (0.5, 0.097),
                         size, out, 300.0, 1500.0)
