"""Section III: "All the results previously obtained were recovered in this approximation
with 1 <= d <= 3". The paper shows only d = 1 and 2 (Figs. 12-25); this check measures the
quantities of Figs. 12-20 in d = 3 and judges them as the 1D and 2D checks judge theirs.

The Bird process in d = 3: T_F = 1, N/L^3 = 1, tau_c = 0.5, dt = 0.01, and l = 0.7 (the paper
gives no 3D value: the ball of radius 0.7 holds 1.4 particles on average, as the disc of
Fig. 17's l = 0.63 holds 1.25 and Fig. 12's segment of 2 x 0.4 holds 0.8). Three runs:
homogeneous (tau = 0.01, r = 0.99), clustered (tau = 100, r = 0.5), and tau = 100, r = 0.95
for the trends in r of Figs. 16, 17. Seeds: the k-th run (in that order) has
rng = numpy.random.SeedSequence([2500, k]).

Claim rows, as the 2D checks judge them:
- Figs. 12, 13: homogeneous d2 = 3 (C(R) of the pairs i != j, window above l: 4 x (block
  stderr (+) the sd of d2 over 64 uniform configurations (+) fit-range systematic)), and
  its power-law form (the curvature test of paper_checks._d2); clustered: the local
  dimension below 3 over the whole window, the steepest of the two half-window slopes
  below 3 by 4 block stderr (the paper has no 3D number to judge; the power-law form and
  the whole-window d2 are shown: where C is not a power law d2 depends on the window).
- Figs. 16, 17: from r = 0.95 to 0.5 at tau = 100, T_g, d2 and tau_c* - tau_c fall, each by
  more than 4 combined stderr.
- Figs. 18, 19: a2 = -2/(N d + 2) (independent Gaussian velocities) within 4 stderr in the
  homogeneous run; a2 > 4 stderr in the clustered one.
- Figs. 21, 22: the homogeneous f_M against the binomial law (max |f - binomial| / se <
  4.5), judged only where a block (of 16) lasts 4 times the time to diffuse across a box
  (D = T_F tau = 0.01), as there; at the quick size it is not judged. Side row: the
  clustered excess P(m >= 3 N/M) over the homogeneous law, as there.

Sizes: quick N = 1000 (L = 10), M = 343 boxes (7 a side, lambda = 2.9), homogeneous burn-in
2 and 20 time units, tau = 100 burn-in 150 and 50 time units, 50 samples each; full N = 8000
(L = 20), M = 2744 (14 a side), homogeneous 13000 time units (blocks of 810, 8 times the 102
of a box crossing), tau = 100 burn-in 500 and 500 time units, 200 samples.

Quick size (12 s of CPU): homogeneous d2 = 2.989 +- 0.012 (form p = 0.35), a2 = 0.007 +-
0.004 (finite-N value -0.0007), T_g = 1.000; clustered (tau = 100, r = 0.5) T_g = 0.0306,
a2 = 0.35 +- 0.02, C(R) not a power law over R = 0.82-5 (half-window slopes 2.41 and
2.85, t = -40: shown), the steepest half 2.85 +- 0.007 below 3; from r = 0.95 to 0.5 T_g
falls by 0.089 +- 0.0006, d2 by 0.33 +- 0.006, tau_c* by 0.094 +- 0.004 (0.634 to 0.539,
towards tau_c = 0.5); P(m >= 9) 16 times the homogeneous law's. Eight of nine claims
agree; the homogeneous f_M is not judged (a block lasts 1.25 of the 102 a box crossing
takes), so the check is not judged at this size.
"""
from __future__ import annotations

import math

import numpy as np

from granukin.langevin import spatial as S
from granukin.langevin.bird import Bird
from granukin.langevin.driver import chunk_steps, simulate
from granukin.langevin.observables import granular_temperature
from granukin.langevin.plotting import save, subplots
from granukin.langevin.stats import block_means, mean_stderr
from granukin.scenes.progress import silent

from . import Check, K, Row
from ._d2 import d2_fit, d2_row, form_row
from .fig12_correlation_1d import uniform_sd

TITLE = "1 <= d <= 3: the Bird checks' quantities of Figs. 12-22 in d = 3"
D = 3
TAU_C, L_COLL = 0.5, 0.7
RUNS = (("homogeneous", 0.01, 0.99), ("clustered", 100.0, 0.5), ("tau=100, r=0.95", 100.0, 0.95))
SIZES = {"quick": dict(N=1000, M=343, times={0.01: (2.0, 20.0), 100.0: (150.0, 50.0)}, samples=50),
         "full": dict(N=8000, M=2744, times={0.01: (20.0, 13000.0), 100.0: (500.0, 500.0)}, samples=200)}
SEED = 2500


def run_one(N, M, tau, r, burn_in, duration, samples, seed):
    L = float(N) ** (1.0 / D)
    sim = Bird(d=D, N=N, L=L, tau=tau, T_F=1.0, r=r, dt=0.01, tau_c=TAU_C, l=L_COLL, rng=seed)
    every = duration / samples
    n_chunks = max(1, int(round(duration / (chunk_steps(sim, every) * sim.dt))))
    R = S.log_grid(0.05, L / 2, 24)
    obs = {"C": S.CorrelationIntegral(L, R), "T_g": granular_temperature(), "a2": S.sonine_a2_series(),
           "tau_c": S.tau_c_measured(1), "f_M": S.DensityPdf(L, M, N, n_chunks)}
    res = simulate(sim, obs.values(), burn_in=burn_in, duration=duration, sample_every=every,
                   progress=silent(), results=lambda: {k: o.result() for k, o in obs.items() if k != "C"})
    rows = np.array(obs["C"].rows)
    res["d2"] = d2_fit(R, rows, R_floor=L_COLL)
    res["R"] = R
    res["steepest"] = steepest_half(R, rows, res["d2"]["fit_range"])
    return res


def steepest_half(R, rows, fit_range):
    """The larger of the slopes of ln C over the lower and upper halves (in ln R) of the
    window, with its block stderr: the window's highest local dimension, defined whether
    or not C is a power law there. ``(slope, stderr, (R_lo, R_hi))``."""
    lo, hi = fit_range
    mid = math.sqrt(lo * hi)
    lr = np.log(R)
    blocks = block_means(rows, 16)
    best = None
    for a, b in ((lo, mid), (mid, hi)):
        sel = (R >= a * (1 - 1e-9)) & (R <= b * (1 + 1e-9)) & np.all(blocks > 0, axis=0)
        if sel.sum() < 2:
            continue
        slope = float(np.polyfit(lr[sel], np.log(rows.mean(axis=0)[sel]), 1)[0])
        se = float(mean_stderr([np.polyfit(lr[sel], np.log(bk[sel]), 1)[0] for bk in blocks]))
        if best is None or slope > best[0]:
            best = (slope, se, (a, b))
    return best


def _drop(a, b):
    """(b - a, combined stderr) of two (value, stderr) pairs."""
    return b[0] - a[0], math.hypot(a[1], b[1])


def run(size, out):
    s = SIZES[size]
    N, M = s["N"], s["M"]
    L = float(N) ** (1.0 / D)
    check = Check("sec3_three_dimensions", TITLE, size)
    res = {}
    for k, (name, tau, r) in enumerate(RUNS):
        burn_in, duration = s["times"][tau]
        res[name] = run_one(N, M, tau, r, burn_in, duration, s["samples"], np.random.SeedSequence([SEED, k]))
    hom, clu, hi = res["homogeneous"], res["clustered"], res["tau=100, r=0.95"]
    # Figs. 12, 13: d2
    fit = hom["d2"]
    if math.isfinite(fit["d2"]):
        sd = uniform_sd(D, N, hom["R"], fit["fit_range"])
        fit = {**fit, "stderr": math.hypot(fit["stderr"], sd)}
    check.rows.append(form_row("C ~ R^d2, homogeneous (tau=0.01, r=0.99)", fit))
    check.rows.append(d2_row("d2 homogeneous (tau=0.01, r=0.99)", fit, 3.0,
                             note=f"stderr (+) sd {sd:.2g} of d2 over 64 uniform configurations"))
    c = clu["d2"]
    top, top_se, (a, b) = clu["steepest"]
    check.rows.append(form_row("C ~ R^d2, clustered (tau=100, r=0.5)", c,
                               why_not="shown: the paper gives no 3D d2"))
    check.rows[-1].claim = False
    check.rows.append(Row("3 - steepest half-window d2, clustered", 3.0 - top, top_se, "> 0 (clusters)",
                          3.0 - top > K * top_se, f"> {K} se: the local dimension below 3 over the whole window "
                          f"(steepest half R in [{a:.2g}, {b:.2g}]: {top:.3g}; whole window "
                          f"{c['d2']:.3g}, R in [{c['fit_range'][0]:.2g}, {c['fit_range'][1]:.2g}])"))
    # Figs. 16, 17: trends in r at tau = 100
    for q, words in (("T_g", "T_g lower at small r"), ("d2", "d2 lower at small r"),
                     ("tau_c", "tau_c* - tau_c smaller at small r")):
        if q == "d2":
            a, b = (clu["d2"]["d2"], clu["d2"]["stderr"]), (hi["d2"]["d2"], hi["d2"]["stderr"])
        else:
            a, b = (clu[q]["value"], clu[q]["stderr"]), (hi[q]["value"], hi[q]["stderr"])
        diff, se = _drop(a, b)
        name = "tau_c_measured" if q == "tau_c" else q
        check.rows.append(Row(f"{name}(r=0.95) - {name}(r=0.5), tau=100", diff, se, f"> 0 ({words})",
                              diff > K * se, f"> {K} se"))
    for name in ("homogeneous", "clustered", "tau=100, r=0.95"):
        for q in ("T_g", "tau_c"):
            check.rows.append(Row(f"{q} {name}", res[name][q]["value"], res[name][q]["stderr"], None, None,
                                  "listing", claim=False))
        check.rows.append(Row(f"d2 {name}", res[name]["d2"]["d2"], res[name]["d2"]["stderr"], None, None,
                              f"listing; fit-range systematic {res[name]['d2']['systematic']:.2g}", claim=False))
    # Figs. 18, 19: a2
    bias = -2.0 / (N * D + 2)
    a2 = hom["a2"]
    check.rows.append(Row("a2 homogeneous (tau=0.01, r=0.99)", a2["value"], a2["stderr"], 0.0,
                          abs(a2["value"] - bias) <= K * a2["stderr"], f"{K} se about the finite-N value {bias:.2g}"))
    a2 = clu["a2"]
    check.rows.append(Row("a2 clustered (tau=100, r=0.5)", a2["value"], a2["stderr"], "> 0 (tails above the Gaussian)",
                          a2["value"] > K * a2["stderr"], f"> {K} se"))
    # Figs. 21, 22: f_M
    f = hom["f_M"]
    ok = f["stderr"] > 0
    z = np.abs(f["f"][ok] - f["binomial"][ok]) / f["stderr"][ok]
    side = L / min(S.box_grid(M, D))
    crossing = side ** 2 / (2 * 0.01)
    block = s["times"][0.01][1] / 16
    why = None if block >= 4 * crossing else (f"a block lasts {block:.3g}, under 4 times the {crossing:.3g} "
                                              "particles take to diffuse across a box (D = T_F tau = 0.01)")
    check.rows.append(Row("max |f - binomial|/se, homogeneous", float(z.max()), None, "0 (Poisson)",
                          None if why else bool(z.max() < 4.5),
                          (f"{why} (" if why else "") + f"< 4.5 (Bonferroni over {ok.sum()} values of m)"
                          + (")" if why else "")))
    f = clu["f_M"]
    m5 = max(3, int(math.ceil(3 * N / M)))
    tail = float(f["f"][f["m"] >= m5].sum())
    se_tail = float(f["stderr"][f["m"] >= m5].sum())
    ref = float(f["binomial"][f["m"] >= m5].sum())
    check.rows.append(Row(f"P(m >= {m5}) clustered / homogeneous law", tail / max(ref, 1e-300), None,
                          ">> 1 (clusters)", tail - ref > K * se_tail,
                          f"P(m >= {m5}) = {tail:.3g} above the law's {ref:.2g} by {K} x (bound {se_tail:.2g} "
                          "of its stderr)", claim=False))
    check.figure = _plot(res, L, out / "sec3_three_dimensions.png")
    return check


def _plot(res, L, path):
    fig, (a1, a2) = subplots(1, 2, figsize=(10, 3.8))
    for name, o in res.items():
        C = o["d2"]["C"]
        ok = C > 0
        a1.loglog(o["R"][ok], C[ok], "o", ms=3, label=f"{name}: d2 = {o['d2']['d2']:.2f}")
        f = o["f_M"]
        keep = f["f"] > 0
        a2.semilogy(f["m"][keep], f["f"][keep], "o-", ms=3, label=name)
    R = res["homogeneous"]["R"]
    a1.loglog(R, 4 * math.pi * R ** 3 / (3 * L ** 3), "k--", lw=0.8, label="uniform: 4 pi R^3 / 3 L^3")
    a1.axvline(L_COLL, ls=":", c="gray")
    a1.set_xlabel("R")
    a1.set_ylabel("C(R), pairs i != j")
    a1.legend(fontsize=7)
    f = res["homogeneous"]["f_M"]
    a2.semilogy(f["m"], f["binomial"], "k--", lw=0.8, label="binomial")
    a2.set_xlabel("m")
    a2.set_ylabel("f_M(m)")
    a2.legend(fontsize=7)
    fig.suptitle(f"Bird 3D, N/L^3 = 1, tau_c = {TAU_C}, l = {L_COLL}", fontsize=9)
    return save(fig, path)
