"""Section IV: 'in the case N = 300, M = 100 of the one-dimensional model of Sect. II one
recovers the density distribution with alpha ~= 0.14' -- f_M(m) measured in the clustered
ring (tau = 100, r = 0.7, Fig. 9) fitted by the biased and power models (boxes.fit),
beside the biased model's own law at lambda = 3."""
from __future__ import annotations

from granukin import boxes
from granukin.langevin.plotting import save, subplots

from . import Check, Row, exact, goodness_of_fit, judge
from ._ring import box_runs

TITLE = "Fit of the clustered ring's f_M(m) by the biased/power models (sec. IV, Fig. 9)"


def _window_fit(m, f, se, lo, hi, form="biased"):
    """Fit of the ``form`` law over lo <= m <= hi (boxes.fit, weights from the block errors)."""
    keep = m <= hi
    return boxes.fit(m[keep], f[keep], form, stderr=se[keep], m_min=lo)


def run(size, out):
    N, M = 300, 100
    f = box_runs(size)["clustered"]  # the run of Fig. 9 (duration 2000 quick, 40000 full)
    m, se = f["m"].astype(float), f["f_err"]
    check = Check("sec4_fit_ring", TITLE, size)
    # the 1/m law holds above a few particles: fit where Fig. 9 measures c, 3 <= m <= 20, with
    # the fit-range systematic from the window's two halves; the form by its chi-square
    w = _window_fit(m, f["f"], se, 3, 20)
    sys = abs(_window_fit(m, f["f"], se, 3, 11).alpha - _window_fit(m, f["f"], se, 11, 20).alpha) / 2
    check.rows.append(goodness_of_fit("form A e^-alpha m / m, 3 <= m <= 20", w.chi2, w.dof,
                                      "fits very well", note="block errors, taken independent across m"))
    check.rows.append(judge("alpha, ring f_M fitted by A e^-alpha m / m, 3 <= m <= 20", w.alpha,
                            w.stderr["alpha"], 0.14, systematic=sys))
    fb = boxes.fit(m, f["f"], "biased", stderr=se, N=N, M=M)
    check.rows.append(exact("alpha of the biased model's law at lambda = 3", fb.alpha_model, "~0.14", 0.14,
                            what="model's exact"))
    check.rows.append(Row("alpha, same fit over all m >= 1", fb.alpha, fb.stderr["alpha"], 0.14, None,
                          f"for information: chi2/dof = {fb.chi2 / max(fb.dof, 1):.3g}, the 1/m form "
                          "fails at small m", claim=False))
    fp = _window_fit(m, f["f"], se, 3, 20, "power")
    nested = (w.chi2 - fp.chi2) ** 0.5 if w.chi2 > fp.chi2 else 0.0
    check.rows.append(Row("beta, A e^-alpha m / m^beta, 3 <= m <= 20", fp.beta, fp.stderr["beta"], 1.0, None,
                          f"the paper imposes 1/m and fits no beta: shown; {(fp.beta - 1) / fp.stderr['beta']:.2g} "
                          f"se from 1 (freeing beta lowers chi2 by {nested ** 2:.3g}, {nested:.2g} sigma)",
                          claim=False))
    fig, ax = subplots(figsize=(6, 4.2))
    ok = f["f"] > 0
    ax.errorbar(m[ok], f["f"][ok], yerr=se[ok], fmt="o", ms=3, capsize=1.5,
                label="ring tau=100, r=0.7")
    law = boxes.stationary("biased", N, M)
    keep = law.P > 1e-8
    ax.semilogy(law.m[keep], law.P[keep], "k-", lw=1, label="biased model, lambda=3")
    ax.semilogy(m[1:], fb.curve[1:], "r:", lw=1, label=f"fit over m >= 1: e^-{fb.alpha:.3f} m / m")
    ax.set_yscale("log")
    ax.set_xlabel("m")
    ax.set_ylabel("f_M(m)")
    ax.set_title(f"ring N={N}, M={M}, tau=100, r=0.7 (the run of Fig. 9) [{size}]", fontsize=9)
    ax.legend(fontsize=8)
    check.figure = save(fig, out / "sec4_fit_ring.png")
    check.notes = ("the biased model's law at lambda = 3 (no free parameter) follows the ring's f_M "
                   "over three decades; a weighted fit of e^-alpha m / m over all m >= 1 is dominated "
                   "by small m, where the 1/m form does not hold (chi2/dof >> 1), so alpha is judged "
                   "over the window of Fig. 9")
    return check
