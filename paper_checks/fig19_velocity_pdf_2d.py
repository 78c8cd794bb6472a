"""Fig. 19: velocity pdfs of the 2D Bird process, Gaussian (tau = 0.01, r = 0.99) and
non-Gaussian (tau = 100, r = 0.5); N = 10000, tau_c = 0.05, l = 0.22."""
from __future__ import annotations

from .fig18_velocity_pdf_1d import pdf_check

TITLE = "Velocity pdfs of the Bird process in 2D (Fig. 19)"


def run(size, out):
    if size == "quick":
        return pdf_check("fig19_velocity_pdf_2d", TITLE, 2, 1000, 0.05, 0.22, size, out, 30.0, 20.0)
    return pdf_check("fig19_velocity_pdf_2d", TITLE, 2, 10000, 0.05, 0.22, size, out, 200.0, 300.0)
