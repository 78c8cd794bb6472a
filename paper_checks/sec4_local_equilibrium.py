"""Section IV, eq. (numerica): velocity pdf from local equilibrium, f_M ~ e^{-alpha m}/m and
T_M ~ m^-beta (alpha = 0.14, beta = 0.5): the normalised mixture against the paper's form,
both rescaled by their standard deviation as in Fig. 8; and the mixture built from the
measured f_M(m) and T_M(m) (about zero) of the clustered ring (N = 300, M = 100, tau = 100,
r = 0.7, the run of Figs. 9, 10) against that run's measured velocity pdf, both as
histograms on the same bins: how much of the pdf's excess flatness local equilibrium
(Gaussian velocities of variance T_M(m) in a box holding m) accounts for."""
from __future__ import annotations

import numpy as np
from scipy.special import ndtr

from granukin.boxes import local_equilibrium as le
from granukin.langevin.plotting import save, subplots

from . import Check, Row
from ._ring import box_runs

TITLE = "Local-equilibrium velocity pdf, eq. (numerica) (sec. IV)"


def run(size, out):
    check = Check("sec4_local_equilibrium", TITLE, size)
    f, T = le.inelastic(0.14, 0.5, 400 if size == "quick" else 4000)
    x = np.linspace(-8, 8, 1601 if size == "quick" else 16001)
    fig, ax = subplots(figsize=(6, 4.2))
    for form, style in (("mixture", "b-"), ("paper", "r--")):
        p = le.rescaled_pdf(x, f, T, form)
        norm = float(np.trapezoid(p, x))
        var = float(np.trapezoid(p * x * x, x))
        kurt = float(np.trapezoid(p * x ** 4, x) / var ** 2)
        check.rows.append(Row(f"{form}: integral of P(v/sigma)", norm, None, "1", bool(abs(norm - 1) < 1e-6),
                              "< 1e-6 (trapezoid on [-8, 8])"))
        check.rows.append(Row(f"{form}: kurtosis <x^4>/<x^2>^2", kurt, None, "> 3 (non-Gaussian)",
                              bool(kurt > 3), "Gaussian gives 3"))
        ax.semilogy(x, p, style, label=f"{form}")
    ax.semilogy(x, np.exp(-x ** 2 / 2) / np.sqrt(2 * np.pi), "k:", label="Gaussian")
    ax.set_ylim(1e-6, 1)
    ax.set_xlabel("v / sigma")
    ax.set_ylabel("P(v / sigma)")
    ax.set_title(f"eq. (numerica): alpha=0.14, beta=0.5 [{size}]", fontsize=9)
    ax.legend(fontsize=8)
    check.figure = save(fig, out / "sec4_local_equilibrium.png")
    _measured(check, size, out)
    check.notes = ("the paper's form drops the T_M(m)^-1/2 of each Gaussian; the measured rows use "
                   "the ring's own f_M and T_M about zero (sec4_local_equilibrium_ring.png)")
    return check


def _flatness(v, p):
    """<v^4>/<v^2>^2 of a histogram (bin centres v, densities p)."""
    return float(np.sum(p * v ** 4) * np.sum(p) / np.sum(p * v * v) ** 2)


def _measured(check, size, out):
    """The mixture of Gaussians of variance T_M(m) weighted by m f_M(m)/lambda (measured,
    m with a T_M), integrated over the bins of the measured velocity histogram."""
    c = box_runs(size)["clustered"]
    vp = c["velocity_pdf"]
    v, p = vp["v"], vp["pdf"]
    h = v[1] - v[0]
    m = c["Tm"].astype(int)
    T = c["T_zero"]
    f = c["f"][m] if m.max() < c["f"].size else np.pad(c["f"], (0, m.max() + 1 - c["f"].size))[m]
    w = m * f
    w = w / w.sum()
    edges = np.r_[v - h / 2, v[-1] + h / 2]
    sd = np.sqrt(T)[:, None]
    mix = (w[:, None] * (ndtr(edges[None, 1:] / sd) - ndtr(edges[None, :-1] / sd))).sum(axis=0) / h
    F_meas, F_mix = _flatness(v, p), _flatness(v, mix)
    check.rows.append(Row("ring: flatness of the measured pdf (histogram)", F_meas, None, "> 3", None,
                          "for information: tau = 100, r = 0.7, N = 300", claim=False))
    check.rows.append(Row("ring: flatness of the mixture from measured f_M, T_M", F_mix, None, "> 3",
                          bool(F_mix > 3), "> 3: local equilibrium makes the pdf non-Gaussian"))
    check.rows.append(Row("ring: excess flatness explained, (F_mix - 3)/(F_meas - 3)",
                          (F_mix - 3) / (F_meas - 3), None, "~1 (paper: qualitative)", None,
                          "for information: < 1 means the velocities within a box are themselves "
                          "non-Gaussian", claim=False))
    fig, ax = subplots(figsize=(6, 4.2))
    ok = p > 0
    ax.errorbar(v[ok], p[ok], vp["stderr"][ok], fmt="o", ms=3, label="ring, measured")
    ax.semilogy(v, mix, "b-", label="mixture of Gaussians, measured f_M and T_M (about zero)")
    ax.semilogy(v, vp["gaussian"], "k:", label="Gaussian of the same T")
    ax.set_yscale("log")
    ax.set_xlabel("v")
    ax.set_ylabel("P(v)")
    ax.set_title(f"local equilibrium, ring N=300, M=100, tau=100, r=0.7 [{size}]", fontsize=9)
    ax.legend(fontsize=8)
    save(fig, out / "sec4_local_equilibrium_ring.png")
