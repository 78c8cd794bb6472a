"""Fig. 8: the rescaled velocity pdf P(v/sigma), Gaussian at tau = 0.01, r = 0.99 and with
slower-than-Gaussian tails at tau = 100, r = 0.7 (ring, N = 200), beside the paper's dashed
local-equilibrium curve, eq. (numerica) with alpha = 0.14, beta = 0.5, in the paper's form
and as the normalised mixture (granukin.boxes.local_equilibrium; judged in
sec4_local_equilibrium).

Measured: the flatness <v^4>/<v^2>^2 (3 for a Gaussian), from the velocities at every sample,
with a standard error from 16 blocks of the run.
"""
from __future__ import annotations

import math

import numpy as np

from granukin.boxes import local_equilibrium as le
from granukin.langevin import Ring
from granukin.langevin.plotting import save, subplots
from granukin.langevin.stats import block_means, mean_stderr

from . import Check, Row

TITLE = "Fig. 8: rescaled velocity pdf, Gaussian and non-Gaussian regimes (ring, N = 200)"
CASES = {"homogeneous": dict(tau=0.01, r=0.99, dt=0.001, every=100),
         "clustered": dict(tau=100.0, r=0.7, dt=0.01, every=100)}


def run(size, out):
    samples = 2000 if size == "quick" else 100_000
    check = Check("fig08_velocity_pdf", TITLE, size)
    pdfs = {}
    for name, p in CASES.items():
        sim = Ring(N=200, tau=p["tau"], r=p["r"], dt=p["dt"], tc=1e-5, rng=8)
        sim.advance(int(200 / p["dt"]))
        m = np.empty((samples, 2))
        vs = []
        for k in range(samples):
            sim.advance(p["every"])
            v2 = sim.v ** 2
            m[k] = v2.mean(), (v2 * v2).mean()
            vs.append(sim.v / math.sqrt(v2.mean()))
        blocks = block_means(m, 16)
        flat_blocks = blocks[:, 1] / blocks[:, 0] ** 2
        F = m[:, 1].mean() / m[:, 0].mean() ** 2
        eF = float(mean_stderr(flat_blocks))
        pdfs[name] = np.concatenate(vs)        # each sample rescaled by its own sigma
        if name == "homogeneous":
            check.rows.append(Row("flatness <v^4>/<v^2>^2, homogeneous", F, eF, 3.0, abs(F - 3) < 4 * eF,
                                  "4 stderr (Gaussian: 3)"))
        else:
            check.rows.append(Row("flatness <v^4>/<v^2>^2, clustered", F, eF, "> 3 (fat tails)",
                                  F - 3 > 4 * eF, "above 3 by 4 stderr"))
    check.figure = _plot(pdfs, out / "fig08_velocity_pdf.png")
    return check


def _plot(pdfs, path):
    fig, ax = subplots(figsize=(5.5, 4))
    edges = np.linspace(-6, 6, 61)
    c = 0.5 * (edges[1:] + edges[:-1])
    for (name, u), marker in zip(pdfs.items(), ("x", "+")):
        h = np.histogram(u, edges, density=True)[0]
        ax.plot(c[h > 0], h[h > 0], marker, label=f"{name}: tau = {CASES[name]['tau']}, r = {CASES[name]['r']}")
    ax.plot(c, np.exp(-c ** 2 / 2) / math.sqrt(2 * math.pi), "-.", label="Gaussian")
    f, T = le.inelastic(0.14, 0.5, 400)
    x = np.linspace(-6, 6, 601)
    ax.plot(x, le.rescaled_pdf(x, f, T, "paper"), "k--", lw=1, label="eq. (numerica), the paper's form")
    ax.plot(x, le.rescaled_pdf(x, f, T, "mixture"), "k:", lw=1, label="eq. (numerica), normalised mixture")
    ax.set_yscale("log")
    ax.set_xlabel("v / sigma")
    ax.set_ylabel("P(v / sigma)")
    ax.legend(fontsize=7)
    return save(fig, path)
