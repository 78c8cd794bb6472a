"""The 2D Bird process in its Boltzmann limit against the exact Boltzmann law and the
mean-field law of the matching force (paper sections III and V).

What is compared. The ``maxwell`` kernel of :class:`granukin.langevin.bird.Bird` with every particle
a candidate partner (l >= L sqrt(2)/2: no space, molecular chaos as N -> infinity) is the
spatially homogeneous Boltzmann equation of the driven inelastic Maxwell gas (paper eq.
boltzmann). Its velocity-component histogram is set against

1. :func:`granukin.langevin.boltzmann.stationary_pdf`, the exact stationary law of that equation
   (agreement expected within the statistics: chi-square at p > 1e-3; the dt bias,
   -0.27 dt in T, and the 1/N bias are far below the resolution, see
   tests/test_boltzmann.py::test_bird_velocity_histogram_matches_the_reference_pdf, whose
   setup this is);
2. the stationary law of the mean-field model of section V (:func:`granukin.meanfield.solve`) with
   the force g that matches the kernel's energy loss.

The matching force (derivation). A particle collides at rate nu = 2/tau_c (it starts
collisions at rate 1/tau_c and is picked as a partner at rate 1/tau_c), whatever the
relative velocity g = v1 - v2, and v1' = v1 - a (g.s) s, a = (1+r)/2, s a uniform unit
vector: the normal component g.s becomes -r g.s, and one collision dissipates
(1 - r^2)(g.s)^2/4. With molecular chaos <(g.s)^2> = <|g|^2>/d = 2T, so the N/tau_c
collisions per unit time take (1 - r^2) T/(2 tau_c) per particle, and the kinetic energy
d T/2 per particle decays as dT/dt|coll = -(1 - r^2) T/(d tau_c): linear in T, whatever the
shape of the law (the Maxwell property). The mean-field model (one velocity component,
force (1/N) sum_j g(v_i - v_j)) with g(u) = -gamma u gives dT/dt|coll = -2 gamma T
(N -> infinity). They agree for

    gamma = (1 - r^2) / (2 d tau_c),

the only g with this property for every T (a collision rate independent of u means a
momentum transfer linear in u). Note the drift alone would give another gamma: per
collision <dv1> = -a g/d, i.e. gamma_drift = nu a/d = (1 + r)/(d tau_c), which ignores the
heating by the collisions' random directions; the energy balance is what fixes T.

What matches and what does not. Both laws then have the same temperature, exactly:
with the bath, 2 (T_F - T)/tau = 2 gamma T gives T = T_F/(1 + gamma tau) = T_F/(1 + tau
(1 - r^2)/(2 d tau_c)) = T* of the Boltzmann law (the script checks it to the solver's
tolerance). The shape does not: the mean-field equation (angelo2) with a linear g is a
linear Fokker-Planck equation whose stationary law is the Gaussian of T* (a2 = 0), while
the Boltzmann law has overpopulated tails (a2* > 0, tails ~ exp(-c|v|)): collisions are
discrete kicks, not a smooth drift, and this is a different equation, not an approximation
of the same one. Expected: the Bird histogram agrees with the exact law and not with the
Gaussian (its chi-square against the mean-field law grows with the sample).

Paper: section III (eq. boltzmann, the Bird process) and section V (eqs. angelo1-angelo5).
Seeds: Bird rng = 2026 (``--seed``). Run time, measured on a shared 2-core machine (numba
kernels cached): --quick (N = 1000, 100 samples, 1e5 values of v_x) 15 s; full size
(N = 4000, 400 samples, 1.6e6 values) 610 s. The cost grows as N^2: with l covering the
torus, each collision of the kernel lists all N candidates to draw one uniformly.

Measured (seed 2026): --quick T = 0.7285 +- 0.0028, a2 = 0.036 +- 0.005 against T* =
0.72727, a2* = 0.03541, chi2/dof = 0.99 (p = 0.49) against the exact law and 2.97
(p = 2e-8) against the mean-field Gaussian; full T = 0.72656 +- 0.00059, a2 = 0.0343 +-
0.0012, chi2/dof = 1.05 (p = 0.40) and 23.0 (p = 5e-138).

    python examples/compare_bird_boltzmann.py --quick -o out/
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy import stats

import granukin.meanfield as mf
from granukin.langevin import Bird, stationary_pdf
from granukin.langevin.plotting import save, subplots
from granukin.langevin.stats import scalar

D, TAU, TAU_C, R, T_F = 2, 1.0, 0.5, 0.5, 1.0
SIZES = {"quick": dict(N=1000, samples=100), "full": dict(N=4000, samples=400)}
DT = 0.0025          # tau_c / 200
BURN_IN = 3.0        # time units from T0 = T* (the slowest mode relaxes at rate 2.5)
RESULT: dict = {}    # the last run of main(), for the tests
EVERY = 2.0          # time between samples: correlation e^-5 of a tagged velocity


def matching_gamma(d: int, tau_c: float, r: float) -> float:
    """gamma of g = -gamma u with the Maxwell kernel's collisional energy loss (docstring)."""
    return (1.0 - r * r) / (2.0 * d * tau_c)


def chi_square(counts, P):
    """Pearson chi-square of ``counts`` against bin probabilities ``P``: ``(chi2, dof, p)``."""
    expected = P * counts.sum()
    chi2 = float(((counts - expected) ** 2 / expected).sum())
    dof = counts.size - 1
    return chi2, dof, float(stats.chi2.sf(chi2, dof))


def run(size: str, seed: int):
    """Everything the script prints and draws, as a dict."""
    n, samples = SIZES[size]["N"], SIZES[size]["samples"]
    law = stationary_pdf(D, TAU, TAU_C, R, T_F)
    gamma = matching_gamma(D, TAU_C, R)
    grid = mf.Grid(v_max=10.0 * math.sqrt(law.T), cells=1000)
    mfl = mf.solve(grid, mf.make("linear", gamma=gamma), tau=TAU, T_F=T_F)

    sim = Bird(d=D, N=n, L=n ** 0.5, tau=TAU, T_F=T_F, r=R, dt=DT, tau_c=TAU_C,
               l=10 * n ** 0.5, kernel="maxwell", T0=law.T, rng=seed)
    sim.advance(round(BURN_IN / DT))
    vx, T_s, a2_s = [], [], []
    for _ in range(samples):
        sim.advance(round(EVERY / DT))
        v = sim.v.reshape(-1)                    # both components, for T and a2
        m2 = float(np.mean(v * v))
        T_s.append(m2)
        a2_s.append(float(np.mean(v ** 4)) / (3.0 * m2 * m2) - 1.0)
        vx.append(sim.v[:, 0].copy())            # one component: independent counts
    vx = np.concatenate(vx)
    T_b, a2_b = scalar(T_s), scalar(a2_s)

    # 32 bins on +-4 sqrt(T*) and the two tails
    edges = np.concatenate([[-np.inf], np.linspace(-4.0, 4.0, 33) * math.sqrt(law.T), [np.inf]])
    counts = np.histogram(vx, edges)[0].astype(float)
    P_exact = np.diff(law.cdf(edges))
    cdf_mf = np.concatenate([[0.0], np.cumsum(mfl.P) * grid.delta])
    cdf_mf /= cdf_mf[-1]
    cell_edges = -grid.v_max + np.arange(grid.cells + 1) * grid.delta
    P_mf = np.diff(np.interp(edges, cell_edges, cdf_mf, left=0.0, right=1.0))
    return {"size": size, "seed": seed, "N": n, "samples": samples, "values": vx.size,
            "gamma": gamma, "law": law, "mf": mfl, "grid": grid,
            "T_bird": T_b, "a2_bird": a2_b,
            "chi2_exact": chi_square(counts, P_exact), "chi2_mf": chi_square(counts, P_mf),
            "vx": vx}


def figure(res, out: Path) -> Path:
    law, mfl, grid = res["law"], res["mf"], res["grid"]
    sig = math.sqrt(law.T)
    edges = np.linspace(-6.0, 6.0, 61) * sig
    counts = np.histogram(res["vx"], edges)[0]
    width = np.diff(edges)
    pdf = counts / (res["values"] * width)
    err = np.sqrt(counts) / (res["values"] * width)        # independent values: Poisson
    c = 0.5 * (edges[1:] + edges[:-1])
    exact = law.bin_means(edges)
    gauss = np.exp(-c ** 2 / (2 * law.T)) / math.sqrt(2 * math.pi * law.T)
    vv = np.linspace(-6.0, 6.0, 400) * sig
    fig, (ax, bx) = subplots(1, 2, figsize=(10, 4.2))
    ok = counts > 0
    ax.errorbar(c[ok] / sig, pdf[ok], yerr=err[ok], fmt="o", ms=3, capsize=1.5,
                label=f"Bird maxwell, N={res['N']}")
    ax.semilogy(vv / sig, law.pdf(vv), "k-", lw=1, label=f"Boltzmann exact (a2={law.a2:.3f})")
    ax.semilogy(grid.v / sig, mfl.P, "r--", lw=1, label=f"mean field, g=-{res['gamma']:.3f} u")
    ax.set_xlim(-6, 6)
    ax.set_ylim(max(pdf[ok].min() / 3, 1e-7), None)
    ax.set_xlabel("v_x / sqrt(T*)")
    ax.set_ylabel("P(v_x)")
    ax.set_title(f"d=2, tau={TAU}, tau_c={TAU_C}, r={R} [{res['size']}]", fontsize=9)
    ax.legend(fontsize=8)
    ok = ok & (counts >= 10)
    bx.errorbar(c[ok] / sig, pdf[ok] / gauss[ok], yerr=err[ok] / gauss[ok], fmt="o", ms=3,
                capsize=1.5, label="Bird / Gaussian(T*)")
    bx.plot(c / sig, exact / gauss, "k-", lw=1, label="Boltzmann exact / Gaussian(T*)")
    bx.axhline(1.0, color="r", ls="--", lw=1, label="mean field / Gaussian(T*)")
    bx.set_yscale("log")
    bx.set_xlim(-4.5, 4.5)
    bx.set_ylim(0.5, 4.0)
    bx.set_xlabel("v_x / sqrt(T*)")
    bx.set_ylabel("ratio to the Gaussian of T*")
    bx.legend(fontsize=8)
    return save(fig, out / "compare_bird_boltzmann.png")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small size (about 15 s)")
    ap.add_argument("-o", "--out", default=".", help="folder for the figure (default: .)")
    ap.add_argument("--seed", type=int, default=2026, help="rng of the Bird run (default 2026)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    res = run("quick" if args.quick else "full", args.seed)
    law, mfl = res["law"], res["mf"]
    tb, ab = res["T_bird"], res["a2_bird"]
    print(f"2D Bird maxwell kernel, Boltzmann limit: N = {res['N']}, dt = {DT}, tau = {TAU}, "
          f"tau_c = {TAU_C}, r = {R}, {res['samples']} samples, seed {res['seed']}")
    print(f"matching mean-field force: g = -gamma u, gamma = (1 - r^2)/(2 d tau_c) = {res['gamma']:.6f}")
    print(f"{'':22s} {'T':>22s} {'a2':>22s}")
    print(f"{'Bird (simulation)':22s} {tb['value']:13.5f} ± {tb['stderr']:.5f} "
          f"{ab['value']:13.5f} ± {ab['stderr']:.5f}")
    print(f"{'Boltzmann exact':22s} {law.T:13.5f} ± {0:.5f} {law.a2:13.5f} ± {0:.5f}")
    print(f"{'mean-field law':22s} {mfl.T_g:13.5f} ± {mfl.residual:.0e} {mfl.a2:13.5f} ± {mfl.residual:.0e}"
          "   (± solver residual)")
    print(f"Bird - exact: T {(tb['value'] - law.T) / tb['stderr']:+.2f} stderr, "
          f"a2 {(ab['value'] - law.a2) / ab['stderr']:+.2f} stderr; "
          f"mean field - exact: T {mfl.T_g - law.T:+.1e}")
    for name, key in (("exact law", "chi2_exact"), ("mean-field law", "chi2_mf")):
        chi2, dof, p = res[key]
        print(f"v_x histogram ({res['values']} values, {dof + 1} bins) vs {name}: "
              f"chi2/dof = {chi2 / dof:.3f}, p = {p:.3g}")
    print(f"figure: {figure(res, out)}")
    print(f"run time {time.perf_counter() - t0:.1f} s")
    res["wall"] = time.perf_counter() - t0
    RESULT.clear()
    RESULT.update(res)                                # what the tests read
    return 0


if __name__ == "__main__":
    sys.exit(main())
