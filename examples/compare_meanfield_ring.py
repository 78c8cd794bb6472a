"""Mean-field particles against their Fokker-Planck stationary law, and the mean-field
temperature against the driven ring's T_g(tau) (paper section V against section II).

What is compared, at r = 0.7 and a few bath times tau (0.1, 1, 10, 100; T_F = 1):

1. the driven ring of section II (:class:`granukin.langevin.ring.Ring`, N = 200 rods, density 1,
   TC model tc = 1e-5), which gives T_g, the collision rate chi (collisions per rod per unit
   time, a collision counting for both partners) and the dissipated power W;
2. the mean-field model of section V, eq. (angelo1), with the linear force g = -gamma u
   whose gamma is fixed by the ring's measured chi (derivation below): its particles
   (:class:`granukin.meanfield.Stepper`, :func:`granukin.meanfield.simulate`, N = 2000 quick) and its
   stationary law (:func:`granukin.meanfield.solve`, the self-consistent solution of the stationary
   Fokker-Planck equation, angelo5).

The matching force (derivation). Section V's eq. (gdichi) ties g to the collision rate:
g(u) = -(2 chi_ij q/N) u (with the sign that dissipates, DESIGN.md "signs around eq.
(gdichi)"; q = 1 - r, chi_ij the rate of collisions of the pair). Its N-dependence is that
of a pair rate: in the convention of :mod:`granukin.meanfield`, force (1/N) sum_j g(v_i - v_j), a
linear g = -gamma u acts on v_i as -gamma (v_i - <v>), so gamma is a rate per particle, and
the paper fixes its value only dimensionally. We fix it by the energy balance, which is
what sets T_g. A 1D collision maps the relative velocity u to -r u and dissipates
(1 - r^2) u^2/4; there are N chi/2 collisions per unit time, so per rod

    W = (chi/2) (1 - r^2)/4 <u^2>_coll,

<u^2>_coll the mean of u^2 over collisions. The mean field has no space: partners are
uncorrelated (molecular chaos), the pair velocities Gaussian of variance 2T, and in 1D a
pair meets at a rate proportional to |u|, so <u^2>_coll = <|u|^3>/<|u|> = 4T and
W = chi (1 - r^2) T/2. The mean-field force dissipates gamma T per particle (N -> infinity).
Equal dissipation at equal T gives

    gamma = chi (1 - r^2)/2   (= chi q (2 - q)/2, ~ chi q as r -> 1),

and the mean-field temperature is then T_MF = T_F/(1 + gamma tau) (the exact Gaussian law
for linear g: 2(T_F - T)/tau = 2 gamma T). For comparison the script also prints
T_F/(1 + 2 chi q tau), eq. (gdichi) read with gamma = 2 chi q (the pair's 1/N dropped):
2 chi q = 0.6 chi against chi (1 - r^2)/2 = 0.255 chi at r = 0.7, a stronger dissipation. Matching gamma to the measured W/T instead would
be circular: with W = (T_F - T)/tau it returns the ring's own T_g whatever the physics.

What agreement is expected.
* Particles against the stationary law: exact up to the scheme's biases. For linear g the
  particles' stationary variance at step h and size N is known in closed form
  (:func:`granukin.meanfield.linear_stationary_variance`), so the particles must agree with it within
  a few block standard errors, and the law from ``solve`` is T_F/(1 + gamma tau) to the
  solver's tolerance; their difference is the O(1/N) and O(h^2) bias, printed.
* Mean field against the ring: not expected to agree except where the ring is homogeneous.
  The mean field ignores spatial and velocity correlations: in the ring colliding rods are
  neighbours whose velocities are correlated, and in the clustered regime (tau >> tau_c)
  most collisions happen inside clusters between rods of nearly equal velocity, so the real
  dissipation per collision is far below the chaos value and T_MF (too much dissipation for
  the measured chi) falls below the ring's T_g. The script prints the measured
  kappa = <u^2>_coll/(4 T_g) = 2 W/(chi (1 - r^2) T_g), the fraction of the chaos
  dissipation the ring actually has: kappa = 1 would mean T_MF = T_g.

Paper: section V (eqs. angelo1-angelo5, gdichi, stima), section II (Fig. 2: T_g against r
at several tau). Seeds: ring rng = 100 + i, particles rng = 200 + i for the i-th tau
(``--seed`` shifts both). Run time, measured on a shared 2-core machine (numba kernels
cached): --quick 23 s; full size (10x the ring's durations, N = 10^4 particles, 1000
samples) 41 s.

Measured at full size (tau = 0.1, 1, 10, 100): ring T_g = 0.9676(33), 0.7852(26),
0.3728(26), 0.1175(13); mean-field law 0.9644(3), 0.7428(13), 0.2643(34), 0.0428(9), i.e.
-0.3 %, -5.4 %, -29 %, -64 %; kappa = 0.850(10), 0.797(7), 0.609(12), 0.336(8); particles
against the scheme's exact variance -0.03, +0.89, -0.73, -2.58 stderr. The chaos estimate holds
only where the bath keeps the gas near T_F; already at tau = 0.1 the colliding pairs carry
85 % of the chaos value of u^2 (neighbouring rods' velocities are correlated in 1D).

    python examples/compare_meanfield_ring.py --quick -o out/
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

import granukin.meanfield as mf
from granukin.langevin import Ring, measure
from granukin.langevin.plotting import save, subplots

R, T_F, N_RING, TC = 0.7, 1.0, 200, 1e-5
TAUS = (0.1, 1.0, 10.0, 100.0)
SIZES = {"quick": dict(scale=1.0, N_mf=2000, samples=300),
         "full": dict(scale=10.0, N_mf=10000, samples=1000)}
RESULT: dict = {}    # the last run of main(), for the tests


def ring_dt(tau: float) -> float:
    return min(0.01, tau / 20)


def measure_ring(tau: float, scale: float, seed: int) -> dict:
    """T_g, chi and W of the ring at this tau (burn-in 5 tau, at least 20; duration 20 tau,
    at least 200, times ``scale``)."""
    sim = Ring(N=N_RING, L=float(N_RING), tau=tau, T_F=T_F, r=R, dt=ring_dt(tau), tc=TC, rng=seed)
    duration = scale * max(200.0, 20.0 * tau)
    res = measure.run(sim, ["T_g", "collision_rate", "W"], burn_in=max(20.0, 5.0 * tau),
                      duration=duration, sample_every=duration / 1000)
    return {"T_g": res["T_g"], "chi": res["collision_rate"], "W": res["W"]}


def matching_gamma(chi: float, r: float) -> float:
    """gamma of g = -gamma u dissipating what chi collisions would under molecular chaos."""
    return chi * (1.0 - r * r) / 2.0


def measure_particles(gamma: float, tau: float, n: int, samples: int, seed: int) -> dict:
    """Stationary <v^2> of the mean-field particles for g = -gamma u (block errors), from the
    bath's Gaussian after 5 relaxation times 1/(1/tau + gamma), sampled every half of one."""
    rate = 1.0 / tau + gamma                       # relaxation rate of the deviations
    h = min(0.01, tau / 20, 0.05 / gamma)
    every = h * max(1, round(0.5 / (rate * h)))
    sim = mf.Particles(N=n, tau=tau, T_F=T_F, dt=h, g="linear", gamma=gamma, rng=seed)
    out = dict(measure.run(sim, ["T_g"], burn_in=max(every, 5.0 / rate), duration=samples * every,
                           sample_every=every)["T_g"])
    out["h"] = h
    out["scheme"] = mf.linear_stationary_variance(gamma, h, tau, T_F, n)
    return out


def run(size: str, seed: int) -> list[dict]:
    s = SIZES[size]
    rows = []
    for i, tau in enumerate(TAUS):
        ring = measure_ring(tau, s["scale"], seed + 100 + i)
        T, chi, W = (ring[k]["value"] for k in ("T_g", "chi", "W"))
        sT, schi, sW = (ring[k]["stderr"] for k in ("T_g", "chi", "W"))
        gamma = matching_gamma(chi, R)
        s_gamma = matching_gamma(schi, R)
        vmax = 10.0 * math.sqrt(T_F)
        law = mf.solve(mf.Grid(v_max=vmax, cells=800), mf.make("linear", gamma=gamma), tau=tau, T_F=T_F)
        exact = T_F / (1.0 + gamma * tau)
        s_law = T_F * tau / (1.0 + gamma * tau) ** 2 * s_gamma     # from chi's error
        part = measure_particles(gamma, tau, s["N_mf"], s["samples"], seed + 200 + i)
        kappa = 2.0 * W / (chi * (1.0 - R * R) * T)
        s_kappa = kappa * math.sqrt((sW / W) ** 2 + (schi / chi) ** 2 + (sT / T) ** 2)
        gamma_paper = 2.0 * chi * (1.0 - R)            # eq. (gdichi) read as gamma = 2 chi q
        rows.append({"tau": tau, "T_paper": T_F / (1.0 + gamma_paper * tau), "T_ring": T, "se_ring": sT, "chi": chi, "se_chi": schi,
                     "W": W, "se_W": sW, "gamma": gamma, "se_gamma": s_gamma,
                     "T_law": law.T_g, "T_exact": exact, "se_law": s_law, "residual": law.residual,
                     "T_part": part["value"], "se_part": part["stderr"], "h": part["h"],
                     "T_scheme": part["scheme"], "kappa": kappa, "se_kappa": s_kappa})
    return rows


def figure(rows, size, out: Path) -> Path:
    tau = np.array([r["tau"] for r in rows])
    fig, (ax, bx) = subplots(1, 2, figsize=(10, 4.2))
    ax.errorbar(tau, [r["T_ring"] for r in rows], yerr=[r["se_ring"] for r in rows], fmt="o-",
                ms=5, capsize=2, label=f"ring N={N_RING}, r={R}")
    ax.errorbar(tau, [r["T_law"] for r in rows], yerr=[r["se_law"] for r in rows], fmt="s--",
                ms=5, capsize=2, mfc="none", label="mean-field law, gamma = chi (1-r^2)/2")
    ax.plot(tau, [r["T_paper"] for r in rows], "k:", lw=1, label="T_F/(1 + 2 chi q tau), q = 1-r")
    ax.errorbar(tau, [r["T_part"] for r in rows], yerr=[r["se_part"] for r in rows], fmt="x",
                ms=7, capsize=2, label="mean-field particles")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("tau")
    ax.set_ylabel("T_g / T_F")
    ax.set_title(f"T_g(tau): ring against the mean field of its own chi [{size}]", fontsize=9)
    ax.legend(fontsize=8)
    bx.errorbar(tau, [r["kappa"] for r in rows], yerr=[r["se_kappa"] for r in rows], fmt="o-",
                ms=5, capsize=2, label="ring: <u^2>_coll / (4 T_g)")
    bx.axhline(1.0, color="k", lw=1, ls="--", label="molecular chaos (mean field)")
    bx.set_xscale("log")
    bx.set_xlabel("tau")
    bx.set_ylabel("kappa = 2 W / (chi (1 - r^2) T_g)")
    bx.legend(fontsize=8)
    return save(fig, out / "compare_meanfield_ring.png")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small size (about 25 s)")
    ap.add_argument("-o", "--out", default=".", help="folder for the figure (default: .)")
    ap.add_argument("--seed", type=int, default=0, help="added to the stated seeds (default 0)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    size = "quick" if args.quick else "full"
    t0 = time.perf_counter()
    rows = run(size, args.seed)
    print(f"r = {R}, T_F = {T_F}; ring N = {N_RING}, L = {N_RING}, tc = {TC:g}, seeds "
          f"{args.seed + 100}..; particles N = {SIZES[size]['N_mf']}, seeds {args.seed + 200}..")
    for r in rows:
        print(f"tau = {r['tau']:g}: ring T_g = {r['T_ring']:.5f} ± {r['se_ring']:.5f}, "
              f"chi = {r['chi']:.4f} ± {r['se_chi']:.4f}, W = {r['W']:.5f} ± {r['se_W']:.5f}; "
              f"gamma = {r['gamma']:.5f} ± {r['se_gamma']:.5f}")
        print(f"    mean-field law T_g = {r['T_law']:.5f} ± {r['se_law']:.5f} (from chi's error; "
              f"T_F/(1 + gamma tau) - law = {r['T_exact'] - r['T_law']:+.1e})")
        print(f"    particles T_g = {r['T_part']:.5f} ± {r['se_part']:.5f} (h = {r['h']:.4g}); "
              f"scheme's exact {r['T_scheme']:.5f}: particles - scheme "
              f"{(r['T_part'] - r['T_scheme']) / r['se_part']:+.2f} stderr; "
              f"scheme - law {r['T_scheme'] - r['T_law']:+.5f} (h, 1/N bias)")
        d = r["T_law"] - r["T_ring"]
        print(f"    mean field - ring: {d:+.5f} ± {math.hypot(r['se_law'], r['se_ring']):.5f} "
              f"({d / r['T_ring']:+.1%}); with gamma = 2 chi q: T = {r['T_paper']:.5f}; kappa = <u^2>_coll/(4 T_g) = {r['kappa']:.4f} ± {r['se_kappa']:.4f}")
    print(f"figure: {figure(rows, size, out)}")
    wall = time.perf_counter() - t0
    print(f"run time {wall:.1f} s")
    RESULT.clear()
    RESULT.update(rows=rows, wall=wall, size=size)
    return 0


if __name__ == "__main__":
    sys.exit(main())
