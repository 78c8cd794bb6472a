"""The clustered ring's box occupancy f_M(m) against the biased balls-in-boxes model
(paper section IV and Fig. 9).

What is compared. The driven ring of section II at the point of Fig. 9 (clustered regime:
N = 300 rods on a ring of length L = 300, density 1, tau = 100, r = 0.7, T_F = 1; the ring
cut into M = 100 boxes, lambda = N/M = 3) is run with :class:`granukin.langevin.ring.Ring` (dt =
0.01, the TC model tc = 1e-5 against inelastic collapse) and its f_M(m), the fraction of
boxes holding m rods, measured with :class:`granukin.langevin.spatial.DensityPdf` (block standard
errors over 16 blocks of samples). It is set against

1. the biased model's law, eq. (expo2), at the same N and M, no free parameter:
   :func:`granukin.boxes.stationary` (mean field, M -> infinity: P_m = A e^{-alpha m}/m,
   alpha = 0.1303 at lambda = 3) and the finite chain at N = 300, M = 100 simulated exactly
   by :func:`granukin.boxes.simulate` (Gillespie, per hop: the paper's one particle per time step);
2. a weighted fit of the ring's f_M by that law's form A e^{-alpha m}/m
   (:func:`granukin.boxes.fit`), over Fig. 9's window 3 <= m <= 20 (where the paper reads
   c = 0.14) and over all m >= 1, with the fit's chi-square per degree of freedom computed
   with the measured standard errors.

What agreement is expected. The biased model is a caricature of clustering (landing on a
box in proportion to its content mimics an inelastic collision with a cluster), not a
derivation from the ring: the paper claims the form e^{-alpha m}/m and alpha ~ 0.14 at this
point, and the model's own alpha (0.1303) is close to it. Expected, and found: the fitted
alpha over 3 <= m <= 20 near 0.14 (within its fit-range systematic; the form is not exact
at the full size's precision, chi2/dof ~ 8 there); over all m >= 1 the 1/m form fails at
small m, so chi2/dof >> 1; the parameter-free law follows the ring within ~15 % for
2 <= m <= 25, but the ring has twice its empty boxes (f_M(0) = 0.24 against 0.12), 0.6 of its
single rods, and a heavier tail (x2 at m ~ 50): not within the errors. The finite-M chain
differs from the mean-field law by O(1/M) (visible only in the far tail).

Not used: :func:`granukin.boxes.finite_law` (the exact finite chain) enumerates the partitions of
N = 300 into at most M = 100 parts, 9.2e15 states; the finite chain is simulated instead.

Measured (seeds 950, 951): --quick alpha(3..20) = 0.1426 +- 0.0022 (fit-range systematic
0.017), chi2/dof 1.67 on 16 dof; alpha(m >= 1) = 0.1110 +- 0.0012, chi2/dof 27.9; full
alpha(3..20) = 0.1417 +- 0.0006 (systematic 0.010), chi2/dof 7.5 on 16 dof; alpha(m >= 1) =
0.1104 +- 0.0003, chi2/dof 194 on 55 dof.

Note on the point: N = 200, M = 80 are Fig. 7's (entropy), not Fig. 9's. Fig. 9's caption and section IV ("in the case N = 300, M = 100 of the
one-dimensional model of Sect. II") give N = 300, M = 100, used here.

Seeds: ring rng = 950, Gillespie rng = 951 (``--seed`` sets the ring's; the chain's is
seed + 1). Run time, measured on a shared 2-core machine (numba kernels cached):
--quick (burn-in 300, 2000 time units, 10^7 hops) 7 s; full size (burn-in 1000, 40000 time
units, 10^8 hops) 28 s.

    python examples/compare_ring_boxes.py --quick -o out/
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from granukin import boxes
from granukin.langevin import Ring, measure
from granukin.langevin.plotting import save, subplots

N, M, TAU, R, DT, TC = 300, 100, 100.0, 0.7, 0.01, 1e-5
SIZES = {"quick": dict(burn_in=300.0, duration=2000.0, hops=10**7),
         "full": dict(burn_in=1000.0, duration=40000.0, hops=10**8)}
SAMPLE_EVERY = 1.0
WINDOW = (3, 20)     # Fig. 9's fit window
RESULT: dict = {}    # the last run of main(), for the tests


def measure_ring(size: str, seed: int) -> dict:
    s = SIZES[size]
    sim = Ring(N=N, L=float(N), tau=TAU, T_F=1.0, r=R, dt=DT, tc=TC, rng=seed)
    return measure.run(sim, {"density_pdf": {"M": M}}, burn_in=s["burn_in"], duration=s["duration"],
                       sample_every=SAMPLE_EVERY)["density_pdf"]


def goodness(f, se, P, m_min=1):
    """chi-square per degree of freedom of ``f`` against a law ``P`` with no free parameter,
    over the bins m >= m_min with a positive standard error: ``(chi2/dof, dof)``."""
    k = min(len(f), len(P))
    m = np.arange(k)
    use = (m >= m_min) & (se[:k] > 0) & np.isfinite(se[:k])
    z = (f[:k][use] - P[:k][use]) / se[:k][use]
    return float(z @ z / max(use.sum(), 1)), int(use.sum())


def run(size: str, seed: int) -> dict:
    ring = measure_ring(size, seed)
    m, f, se = ring["m"].astype(float), ring["f"], ring["stderr"]
    law = boxes.stationary("biased", N, M)
    chain = boxes.Process(N=N, M=M, rates="biased", rng=seed + 1).run(["density_pdf"], hops=SIZES[size]["hops"])
    f_chain, se_chain = chain["density_pdf"]["P"], chain["density_pdf"]["stderr"]
    lo, hi = WINDOW
    keep = m <= hi
    win = boxes.fit(m[keep], f[keep], "biased", stderr=se[keep], m_min=lo)
    every = boxes.fit(m, f, "biased", stderr=se, N=N, M=M)
    # the fit-range systematic: half the difference of the two half-windows' alphas
    mid = (lo + hi) // 2
    halves = [boxes.fit(m[m <= b], f[m <= b], "biased", stderr=se[m <= b], m_min=a).alpha
              for a, b in ((lo, mid), (mid, hi))]
    return {"size": size, "seed": seed, "m": m, "f": f, "se": se, "law": law,
            "f_chain": f_chain, "se_chain": se_chain, "fit_window": win, "fit_all": every,
            "alpha_sys": abs(halves[0] - halves[1]) / 2,
            "alpha_law": every.alpha_model,
            "law_chi2": goodness(f, se, law.P), "chain_chi2": goodness(f, se, f_chain)}


def figure(res, out: Path) -> Path:
    m, f, se, law = res["m"], res["f"], res["se"], res["law"]
    fig, (ax, bx) = subplots(1, 2, figsize=(10, 4.2))
    ok = f > 0
    ax.errorbar(m[ok], f[ok], yerr=se[ok], fmt="o", ms=3, capsize=1.5,
                label=f"ring N={N}, tau={TAU:g}, r={R}")
    keep = law.P > 1e-7
    ax.semilogy(law.m[keep], law.P[keep], "k-", lw=1,
                label=f"biased law, mean field (alpha={res['alpha_law']:.4f})")
    fc = res["f_chain"]
    okc = fc > 1e-7
    ax.semilogy(np.arange(fc.size)[okc], fc[okc], "g:", lw=1.2, label=f"biased chain, M={M} (Gillespie)")
    w = res["fit_window"]
    mm = np.arange(WINDOW[0], WINDOW[1] + 1)
    ax.semilogy(mm, w.A * np.exp(-w.alpha * mm) / mm, "r--", lw=1.5,
                label=f"fit {WINDOW[0]}<=m<={WINDOW[1]}: alpha={w.alpha:.3f}")
    ax.set_yscale("log")
    ax.set_ylim(1e-6, 1)
    ax.set_xlim(-1, min(m.max() + 1, 80))
    ax.set_xlabel("m")
    ax.set_ylabel("f_M(m)")
    ax.set_title(f"Fig. 9 point: N={N}, M={M}, lambda=3 [{res['size']}]", fontsize=9)
    ax.legend(fontsize=8)
    k = min(f.size, law.P.size)
    ok = (f[:k] > 0) & (law.P[:k] > 0) & (se[:k] < 0.5 * f[:k])
    bx.errorbar(m[:k][ok], f[:k][ok] / law.P[:k][ok], yerr=se[:k][ok] / law.P[:k][ok], fmt="o",
                ms=3, capsize=1.5, label="ring / biased law (mean field)")
    bx.axhline(1.0, color="k", lw=1)
    bx.set_yscale("log")
    bx.set_xlabel("m")
    bx.set_ylabel("ring f_M / biased law")
    bx.legend(fontsize=8)
    return save(fig, out / "compare_ring_boxes.png")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small size (about 10 s)")
    ap.add_argument("-o", "--out", default=".", help="folder for the figure (default: .)")
    ap.add_argument("--seed", type=int, default=950, help="rng of the ring (default 950)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    res = run("quick" if args.quick else "full", args.seed)
    s = SIZES[res["size"]]
    w, a = res["fit_window"], res["fit_all"]
    print(f"ring N = {N}, L = {N}, tau = {TAU:g}, r = {R}, dt = {DT}, tc = {TC:g}, M = {M} boxes; "
          f"burn-in {s['burn_in']:g}, {s['duration']:g} time units, seed {res['seed']}; "
          f"biased chain {s['hops']:.0e} hops, seed {res['seed'] + 1}")
    print(f"mean occupancy of the ring's boxes: {np.dot(res['m'], res['f']):.4f} (lambda = {N / M:g})")
    print(f"f_M(0): ring {res['f'][0]:.4f} ± {res['se'][0]:.4f}, chain {res['f_chain'][0]:.4f} "
          f"± {res['se_chain'][0]:.4f}, mean-field law {res['law'].P0:.4f}")
    print(f"alpha of the biased law at lambda = 3 (no free parameter): {res['alpha_law']:.4f}")
    print(f"fit A e^(-alpha m)/m, {WINDOW[0]} <= m <= {WINDOW[1]}: alpha = {w.alpha:.4f} ± "
          f"{w.stderr['alpha']:.4f} (fit-range systematic {res['alpha_sys']:.4f}), "
          f"chi2/dof = {w.chi2 / max(w.dof, 1):.3f} on {w.dof} dof   [paper: 0.14]")
    print(f"fit A e^(-alpha m)/m, m >= 1: alpha = {a.alpha:.4f} ± {a.stderr['alpha']:.4f}, "
          f"chi2/dof = {a.chi2 / max(a.dof, 1):.3f} on {a.dof} dof")
    print(f"ring vs biased law, m >= 1, no fit: chi2/dof = {res['law_chi2'][0]:.3g} on {res['law_chi2'][1]} bins; "
          f"vs the chain: {res['chain_chi2'][0]:.3g}")
    print(f"figure: {figure(res, out)}")
    res["wall"] = time.perf_counter() - t0
    print(f"run time {res['wall']:.1f} s")
    RESULT.clear()
    RESULT.update(res)
    return 0


if __name__ == "__main__":
    sys.exit(main())
