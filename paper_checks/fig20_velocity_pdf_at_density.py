"""Fig. 20: velocity pdfs restricted to particles with m = 1 and m = 5 others within R
(l << R << L), 2D Bird process, N = 10000, tau_c = 0.05, l = 0.22, tau = 100, r = 0.5:
closer to a Gaussian than the pdf of all particles (local equilibrium).

The flatness a2 = <v^4>/(3 <v^2>^2) - 1 per component is measured in each of 16 blocks of
the run, for all particles and for each m from the same samples, so the difference a2(all) -
a2(m) has a block standard error. The claim holds where the difference exceeds 4 of its
standard errors, fails where it is below -4 of them, and this size cannot decide in between."""
from __future__ import annotations

import math

import numpy as np

from granukin.langevin import spatial as S
from granukin.langevin.bird import Bird
from granukin.langevin.driver import simulate
from granukin.langevin.observables import Observer, VelocityPdf
from granukin.langevin.plotting import save, subplots
from granukin.langevin.spatial.measures import as_points, neighbour_counts
from granukin.langevin.stats import block_means, mean_stderr

from . import Check, K, Row

TITLE = "Velocity pdfs at fixed local density, Bird 2D (Fig. 20)"


class Moments(Observer):
    """Per sample, for all particles and for those with exactly m others within R: the
    number of velocity components and the sums of v^2 and v^4."""

    def __init__(self, L, R, ms):
        self.L, self.R, self.ms = L, R, list(ms)
        self.rows = []

    def observe(self, sim, chunk):
        counts = neighbour_counts(sim.x, self.L, self.R)
        v = as_points(sim.v)
        row = []
        for sel in [v.reshape(-1)] + [v[counts == m].reshape(-1) for m in self.ms]:
            q = sel * sel
            row += [sel.size, float(q.sum()), float(q @ q)]
        self.rows.append(row)

    def a2_blocks(self, n_blocks=16):
        """a2 per block (rows) for all particles and each m (columns)."""
        b = block_means(np.array(self.rows, dtype=float), n_blocks).reshape(n_blocks, -1, 3)
        n, v2, v4 = b[..., 0], b[..., 1], b[..., 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            return v4 / n / (3 * (v2 / n) ** 2) - 1


def run(size, out):
    N, burn, dur = (600, 150.0, 30.0) if size == "quick" else (10000, 300.0, 300.0)
    R = 1.0
    L = float(N) ** 0.5
    sim = Bird(d=2, N=N, L=L, tau=100.0, r=0.5, dt=0.01, tau_c=0.05, l=0.22, rng=np.random.SeedSequence(1))
    samples = 100
    moments = Moments(L, R, (1, 5))
    at_density = S.VelocityPdfAtDensity(L, R, [1, 5], 61, 6.0, samples)
    pdf_all = VelocityPdf(61, 6.0)
    simulate(sim, [moments, at_density, pdf_all], burn_in=burn, duration=dur, sample_every=dur / samples,
             results=lambda: None)
    rp, vp = at_density.result(), pdf_all.result()
    blocks = moments.a2_blocks()
    a2 = blocks.mean(axis=0)
    se = mean_stderr(blocks)
    check = Check("fig20_velocity_pdf_at_density", TITLE, size)
    check.rows.append(Row("a2 per component, all particles", a2[0], se[0], "> 0 (non-Gaussian)",
                          _above(a2[0], se[0]), f"> {K} se ({a2[0] / se[0]:.2g} se)"))
    for i, m in enumerate((1, 5), start=1):
        diff = blocks[:, 0] - blocks[:, i]
        d, d_se = float(diff.mean()), float(mean_stderr(diff))
        check.rows.append(Row(f"a2 per component, m = {m} within R = {R}", a2[i], se[i], "< a2 of all particles",
                              _above(d, d_se), f"a2(all) - a2(m) = {d:.3g} +- {d_se:.2g} ({d / d_se:.2g} se; "
                              f"> {K} se agrees, < -{K} se disagrees); {rp[f'samples_m{m}']} velocity components"))
    fig, ax = subplots(figsize=(6, 4.2))
    for m in (1, 5):
        sig = math.sqrt(rp[f"T_m{m}"])
        p = rp[f"pdf_m{m}"]
        ok = p > 0
        ax.semilogy(rp["v"][ok] / sig, p[ok] * sig, "o+"[m == 5], ms=4, label=f"m = {m}")
    sig = math.sqrt(vp["T"])
    ok = vp["pdf"] > 0
    ax.semilogy(vp["v"][ok] / sig, vp["pdf"][ok] * sig, "x", ms=3, label="all particles")
    u = np.linspace(-6, 6, 200)
    ax.semilogy(u, np.exp(-u * u / 2) / math.sqrt(2 * math.pi), "k--", lw=0.8, label="Gaussian")
    ax.set_ylim(1e-5, 1)
    ax.set_xlabel("v / sigma")
    ax.set_ylabel("P(v / sigma)")
    ax.set_title(f"Bird 2D, N={N}, tau=100, r=0.5, R={R} [{size}]", fontsize=9)
    ax.legend(fontsize=8)
    check.figure = save(fig, out / "fig20_velocity_pdf_at_density.png")
    check.notes = "sigma: the rms velocity of each set; R = 1 between l = 0.22 and L"
    return check


def _above(x, se):
    """True above K standard errors, False below -K, None (undecided) in between."""
    if not (math.isfinite(x) and math.isfinite(se)):
        return None
    return True if x > K * se else (False if x < -K * se else None)
