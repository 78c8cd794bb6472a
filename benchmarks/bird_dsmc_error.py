"""The error of the hard-sphere DSMC (Bird kernel ``hard_sphere``) against kinetic theory.

    python3 benchmarks/bird_dsmc_error.py [--quick]

A homogeneous gas of inelastic hard disks (d = 2, r = 0.7, free cooling from a Maxwellian
at T0 = 1, density n = 1) is run for two collision times; in chunks of 10 steps the
collision frequency and the dissipated power are set against the Boltzmann values at the
chunk's temperature T (derived in the README section this writes):

    nu = n sigma_T <|g|> = n sigma_T sqrt(pi T)   (2D: sigma_T = 2 sigma, |g| Rayleigh, <|g|> = sqrt(pi T))
    W  = (nu / 2) (1 - r^2) <(g.e)^2 |g|> / <|g|> / 4 = (1 - r^2) nu T / 2

(per particle; a collision involves two particles; the impact parameter is uniform, so
<cos^2> = 2/3, and <|g|^3>/<|g|> = 6 T). Three parameters set the scheme's error: the
particles per cell ppc = n l^d, the cell side over the mean free path l/lambda (lambda =
1 / (n sigma_T)) and the step over the collision time dt nu(T0). The measured ratios
(collision frequency / nu, W / (1 - r^2) nu T / 2) minus 1 are written, with block standard
errors over the chunks of 8 replicas (seeds 1..8), to ``bird_dsmc_error.json`` and drawn in
``bird_dsmc_error.png``.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, __file__.rsplit("/benchmarks/", 1)[0])

from granukin.langevin.bird import Bird, cells_per_side  # noqa: E402
from granukin.langevin.plotting import save, subplots  # noqa: E402

R, D, T0 = 0.7, 2, 1.0
HERE = Path(__file__).parent


def point(ppc: float, l_over_lambda: float, dt_nu: float, N: int, replicas: int) -> dict:
    """Ratios (measured / theory - 1) of the collision frequency and W at one point."""
    L = math.sqrt(N)                                   # density 1
    l_asked = math.sqrt(ppc)
    cells = cells_per_side("hard_sphere", D, N, L, l_asked)
    l = L / cells                                      # the side the kernel uses
    sigma_T = l_over_lambda / l                        # lambda = 1 / (n sigma_T) = l / (l/lambda)
    nu0 = sigma_T * math.sqrt(math.pi * T0)
    dt = dt_nu / nu0
    chunk_steps = 10
    chunks = max(1, int(round(2.0 / (nu0 * dt * chunk_steps))))   # two collision times
    rate, loss = [], []
    for seed in range(1, replicas + 1):
        sim = Bird(d=D, N=N, L=L, tau=math.inf, T_F=1.0, thermostat="none", T0=T0, r=R, dt=dt,
                   tau_c=dt, l=l, kernel="hard_sphere", sigma=sigma_T / 2, rng=seed)
        for _ in range(chunks):
            T_start = float(np.sum(sim.v * sim.v)) / (N * D)
            c = sim.advance(chunk_steps)
            T_end = float(np.sum(sim.v * sim.v)) / (N * D)
            T = 0.5 * (T_start + T_end)
            nu = sigma_T * math.sqrt(math.pi * T)
            rate.append(2.0 * c.collisions / (N * c.time) / nu - 1.0)
            loss.append(c.dissipated / (N * c.time) / ((1 - R * R) * nu * T / 2) - 1.0)
    rate, loss = np.array(rate), np.array(loss)
    return {"ppc": N / cells ** D, "l_over_lambda": l_over_lambda, "dt_nu": dt_nu, "N": N,
            "replicas": replicas, "rate_error": float(rate.mean()), "rate_se": _stderr(rate),
            "loss_error": float(loss.mean()), "loss_se": _stderr(loss)}


def _stderr(x: np.ndarray) -> float:
    """Standard error of the mean of the chunks' ratios (nearly independent: each chunk
    holds hundreds of collisions of mostly different pairs)."""
    return float(x.std(ddof=1) / math.sqrt(x.size))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="N = 4000, 4 replicas (about a minute)")
    args = ap.parse_args(argv)
    N, replicas = (4000, 4) if args.quick else (20000, 8)
    grid = [(ppc, ll, 0.02) for ppc in (0.5, 1, 2, 5, 20) for ll in (0.1, 0.3, 1.0)]
    grid += [(20, 0.1, dt) for dt in (0.1, 0.3, 1.0)]
    rows = []
    for ppc, ll, dt in grid:
        rows.append(point(ppc, ll, dt, N, replicas))
        r = rows[-1]
        print(f"ppc {r['ppc']:6.2f}  l/lambda {ll:4.2f}  dt nu {dt:4.2f}:  collision rate {r['rate_error']:+.4f} "
              f"± {r['rate_se']:.4f}   W {r['loss_error']:+.4f} ± {r['loss_se']:.4f}", flush=True)
    (HERE / "bird_dsmc_error.json").write_text(json.dumps(rows, indent=1))
    fig, (ax, bx) = subplots(1, 2, figsize=(10, 4))
    for ll, style in ((0.1, "o-"), (0.3, "s-"), (1.0, "^-")):
        sel = [r for r in rows if r["l_over_lambda"] == ll and r["dt_nu"] == 0.02]
        ax.errorbar([r["ppc"] for r in sel], [r["loss_error"] for r in sel], yerr=[r["loss_se"] for r in sel],
                    fmt=style, ms=4, capsize=2, label=f"W, l/lambda = {ll}")
        ax.errorbar([r["ppc"] for r in sel], [r["rate_error"] for r in sel], yerr=[r["rate_se"] for r in sel],
                    fmt=style[0] + ":", ms=3, capsize=2, mfc="none", label=f"collision rate, l/lambda = {ll}")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.axhspan(-0.01, 0.01, color="0.9")
    ax.set_xscale("log")
    ax.set_xlabel("particles per cell")
    ax.set_ylabel("measured / kinetic theory - 1")
    ax.set_title(f"hard-sphere DSMC, 2D, r = {R}, dt nu = 0.02", fontsize=9)
    ax.legend(fontsize=7)
    sel = [r for r in rows if r["ppc"] >= 10 and r["l_over_lambda"] == 0.1]
    bx.errorbar([r["dt_nu"] for r in sel], [r["loss_error"] for r in sel], yerr=[r["loss_se"] for r in sel],
                fmt="o-", ms=4, capsize=2, label="W")
    bx.errorbar([r["dt_nu"] for r in sel], [r["rate_error"] for r in sel], yerr=[r["rate_se"] for r in sel],
                fmt="s:", ms=4, capsize=2, mfc="none", label="collision rate")
    bx.axhline(0.0, color="k", lw=0.8)
    bx.axhspan(-0.01, 0.01, color="0.9")
    bx.set_xscale("log")
    bx.set_xlabel("dt nu(T0)")
    bx.set_title("ppc = 20, l/lambda = 0.1", fontsize=9)
    bx.legend(fontsize=8)
    print(f"figure: {save(fig, HERE / 'bird_dsmc_error.png')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
