"""Section IV, eqs. (poisson)-(comb): grouping R boxes of the unbiased model's geometric law
gives the negative binomial, which tends to Poisson(lambda*) as R grows; also applied to a
Gillespie-measured f_M(m).

TV(coarse, Poisson) ~ 1/R is judged on the local slope d ln TV / d ln R between the two
largest R (exact numbers, no statistical error). Its systematic is measured: the change of
the local slope from the previous pair of R (the slope's distance from its limit falls about
tenfold per decade of R, so what is left is below that change)."""
from __future__ import annotations

import numpy as np

from granukin import boxes
from granukin.boxes import coarse
from granukin.langevin.plotting import save, subplots

from . import Check, Row, judge

TITLE = "Coarse-graining the geometric law to Poisson (sec. IV, eq. poisson)"


def run(size, out):
    lam_star, n = 3.0, 60
    Rs = (10, 100, 1000) if size == "quick" else (10, 100, 1000, 10000, 100000)
    check = Check("sec4_coarse_poisson", TITLE, size)
    fig, ax = subplots(figsize=(6, 4.2))
    tv = []
    for R in Rs:
        d = coarse.geometric_to_poisson(lam_star, R, n)
        tv.append(d["tv_poisson"])
        err = float(np.abs(d["coarse"] - d["negative_binomial"]).max())
        check.rows.append(Row(f"R={R}: max |convolution - negative binomial|", err, None, "0 (eq. comb)",
                              bool(err < 1e-12), "< 1e-12"))
        ax.semilogy(d["m"], d["coarse"], "o-", ms=2.5, lw=0.6, label=f"R={R}")
    ax.semilogy(d["m"], d["poisson"], "k--", lw=1, label=f"Poisson {lam_star}")
    tv = np.array(tv)
    local = np.diff(np.log(tv)) / np.diff(np.log(Rs))
    check.rows.append(judge(f"d ln TV(coarse, Poisson) / d ln R, R = {Rs[-2]}..{Rs[-1]}", local[-1], 0.0,
                            "-1 (TV ~ 1/R)", target=-1.0, systematic=abs(local[-1] - local[-2]),
                            systematic_is="convergence systematic (change from the previous decade)",
                            note="local slopes " + ", ".join(f"{x:.5f}" for x in local)))
    limits = coarse.poisson_limit(range(4))
    check.rows.append(Row("sympy: lim_R NB = Poisson for m = 0..3", float(all(v[1] for v in limits.values())),
                          None, "1 (true)", all(v[1] for v in limits.values()), "exact"))
    # measured: Gillespie f_M of the unbiased model in M_small = R M_big boxes, coarse-grained
    R, M_big = 20, 50
    N = int(lam_star * M_big)
    hops = 1_000_000 if size == "quick" else 100_000_000
    sim = boxes.simulate("unbiased", N, R * M_big, hops, rng=np.random.default_rng(7))
    f_big = coarse.coarse_grain(sim.f_hop, R, 40)
    P_exact = coarse.coarse_grain(boxes.stationary("unbiased", N, R * M_big).P, R, 40)
    tv_meas = float(0.5 * np.abs(f_big - P_exact).sum())
    check.rows.append(Row(f"TV(coarse-grained Gillespie, coarse-grained exact), R={R}", tv_meas, None,
                          "0", None, "no paper number (ours, a side row); statistical + finite-M difference",
                          claim=False))
    ax.semilogy(np.arange(41), f_big, "r^", ms=4, label=f"Gillespie, {R * M_big} boxes, R={R}")
    ax.set_ylim(1e-12, 1)
    ax.set_xlabel("m")
    ax.set_ylabel("P*_m")
    ax.set_title(f"coarse-grained geometric law, lambda*={lam_star} [{size}]", fontsize=9)
    ax.legend(fontsize=8)
    check.figure = save(fig, out / "sec4_coarse_poisson.png")
    return check
