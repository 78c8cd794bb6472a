"""Section IV: the biased model's alpha at N = 300, M = 100 under the two chains, the paper's
words (``process = "paper"``: each step a departure box drawn by W_out, a landing box among
the others by W_in) and the pairs chain (``process = "pairs"``: rate W_out(n_i) W_in(n_j) for
each ordered pair, the default), against the paper's "alpha ~= 0.14".

Both share the mean-field law (alpha = 0.1303 exactly, sec4_biased); at M = 100 they differ.
alpha is fitted to the per-hop f_M(m) of a Gillespie run by weighted least squares on
log(m f_M) = log A - alpha m, weights (f/se)^2 (boxes.fit), over m_min <= m while se/f <= 0.3:
a weighted fit is dominated by the small m, where f is largest and best measured, so the
fitted alpha depends on m_min wherever the form A e^-alpha m / m does not hold. The curve
alpha(m_min), m_min = 1..15, is what the check shows; its chi-square says whether the form
holds at all. Seeds: pairs 11, paper 12.
"""
from __future__ import annotations

import numpy as np
from scipy import stats

from granukin import boxes
from granukin.langevin.plotting import save, subplots

from . import P_MIN, Check, Row, judge

TITLE = "Biased boxes model at N=300, M=100: alpha under the paper's chain and the pairs chain (sec. IV)"
N, M, PAPER_ALPHA = 300, 100, 0.14
M_MINS = np.arange(1, 16)
SEEDS = {"pairs": 11, "paper": 12}


def alphas(sim):
    """alpha(m_min) with its standard error and the fit's (chi2, dof), m_min in M_MINS."""
    fits = [boxes.fit(sim.m, sim.f_hop, "biased", stderr=sim.stderr_hop, m_min=int(k)) for k in M_MINS]
    return (np.array([f.alpha for f in fits]), np.array([f.stderr["alpha"] for f in fits]),
            [(f.chi2, f.dof) for f in fits])


def small_m_share(sim, upto=5):
    """The share of the weight (f/se)^2 of the m >= 1 fit carried by m <= ``upto``."""
    m, f, se = sim.m, sim.f_hop, sim.stderr_hop
    use = (m >= 1) & (se > 0) & (se <= 0.3 * f)
    w = np.where(use, (f / np.where(se > 0, se, 1.0)) ** 2, 0.0)
    return float(w[m <= upto].sum() / w.sum())


def run(size, out):
    hops = 4_000_000 if size == "quick" else 400_000_000
    check = Check("sec4_chains", TITLE, size)
    fig, (ax, bx) = subplots(1, 2, figsize=(11, 4.2))
    mean_field = boxes.stationary("biased", N, M)
    keep = mean_field.P >= 1e-12 * mean_field.P.max()
    a_mf = boxes.fit(mean_field.m[keep], mean_field.P[keep], "biased").alpha
    crossings = {}
    for process, style in (("pairs", "o"), ("paper", "s")):
        sim = boxes.simulate("biased", N, M, hops, rng=SEEDS[process], process=process)
        a, se, chi = alphas(sim)
        chi2, dof = chi[0]
        p = float(stats.chi2.sf(chi2, dof)) if dof > 0 else float("nan")
        check.rows.append(Row(f"{process} chain: form A e^-alpha m/m, m >= 1", chi2 / max(dof, 1), None,
                              "chi2/dof ~ 1", None,
                              f"a finding, not a verdict (the paper's law is the mean field's): chi2 = {chi2:.3g} "
                              f"over {dof} dof, p = {p:.2g}, the form {'holds' if p > P_MIN else 'fails'} at M = {M}",
                              claim=False))
        spread = float(np.ptp(a[:5]))      # m_min = 1..5: a measured fit-window systematic
        check.rows.append(judge(f"alpha, {process} chain, m >= 1 (weighted)", float(a[0]), float(se[0]),
                                PAPER_ALPHA, systematic=spread, systematic_is="spread of alpha over m_min = 1..5",
                                form_p=p,
                                note=f"{small_m_share(sim):.0%} of the fit's weight is at m <= 5"))
        check.rows.append(Row(f"alpha, {process} chain, m >= 5 (weighted)", float(a[4]), float(se[4]),
                              PAPER_ALPHA, None, f"the tail alone; chi2/dof = {chi[4][0] / max(chi[4][1], 1):.3g}",
                              claim=False))
        check.rows.append(Row(f"P0, {process} chain (Gillespie)", float(sim.f_hop[0]), float(sim.stderr_hop[0]),
                              f"{mean_field.P0:.4f} (mean field)", None,
                              f"alpha = -ln(1 - P0) = {-np.log(1 - sim.f_hop[0]):.4f}", claim=False))
        above = np.flatnonzero(a >= PAPER_ALPHA)
        crossings[process] = int(M_MINS[above[0]]) if above.size else None
        bx.errorbar(M_MINS, a, yerr=se, fmt=style + "-", ms=4, capsize=2, label=f"{process} chain")
        ok = sim.stderr_hop > 0
        ax.errorbar(sim.m[ok], sim.f_hop[ok], yerr=sim.stderr_hop[ok], fmt=style, ms=2.5, capsize=1,
                    label=f"{process} chain, {hops:.0e} hops")
    ax.semilogy(mean_field.m[keep], mean_field.P[keep], "k-", lw=1.0, label="mean field (both chains)")
    ax.set_xlabel("m")
    ax.set_ylabel("f_M(m)")
    ax.set_title(f"biased model, N={N}, M={M} [{size}]", fontsize=9)
    ax.legend(fontsize=8)
    bx.axhline(PAPER_ALPHA, color="r", ls=":", label="paper: alpha ~= 0.14")
    bx.axhline(a_mf, color="k", ls="--", lw=1, label=f"mean field {a_mf:.4f}")
    bx.set_xlabel("m_min of the weighted fit")
    bx.set_ylabel("alpha")
    bx.legend(fontsize=8)
    check.figure = save(fig, out / "sec4_chains.png")
    says = "; ".join(f"{p}: from m_min = {k}" if k else f"{p}: at no m_min <= {M_MINS[-1]}"
                     for p, k in crossings.items())
    check.notes = (f"which chain gives the paper's 0.14 (the weighted fit's alpha reaches 0.14 {says}): "
                   "the chains agree in the mean field (0.1303) and differ at M = 100, where the form "
                   "A e^-alpha m/m fails its chi-square for both, so alpha is a number of the fit "
                   "window, not of the law; the weighted fit over m >= 1 is dominated by m <= 5.")
    return check

