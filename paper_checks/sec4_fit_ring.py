"""Section IV: 'in the case N = 300, M = 100 of the one-dimensional model of Sect. II one
recovers the density distribution with alpha ~= 0.14' -- f_M(m) measured in the clustered
ring (tau = 100, r = 0.7, Fig. 9) fitted by the biased and power models (boxes.fit),
beside the biased model's own law at lambda = 3."""
from __future__ import annotations

import boxes
import scenes
from scenes.output import pyplot, save

from . import Check, Row

TITLE = "Fit of the clustered ring's f_M(m) by the biased/power models (sec. IV, Fig. 9)"


def run(size, out):
    plt = pyplot()

    N, M = 300, 100
    duration = 100.0 if size == "quick" else 5000.0
    scene = {"model": "ring", "seed": 5,
             "params": {"N": N, "tau": 100.0, "r": 0.7, "dt": 0.01, "tc": 1e-5},
             "time": {"burn_in": duration / 10, "duration": duration},
             "observe": {"density_pdf": {"M": M}}}
    f = scenes.run(scene)["observables"]["density_pdf"]
    m = f["m"].astype(float)
    check = Check("sec4_fit_ring", TITLE, size)
    verdict = size == "full"  # the quick run is far too short for the clusters to equilibrate
    why = "" if verdict else "not judged at quick size; "
    fb = boxes.fit(m, f["f"], "biased", stderr=f["stderr"], N=N, M=M)
    tol = 0.01 + 3 * fb.stderr["alpha"]
    check.rows.append(Row("alpha, ring f_M fitted by A e^-alpha m / m", fb.alpha, fb.stderr["alpha"], 0.14,
                          bool(abs(fb.alpha - 0.14) <= tol) if verdict else None,
                          why + "+-0.01 (paper's last digit) + 3 se"))
    check.rows.append(Row("alpha of the biased model's law at lambda = 3", fb.alpha_model, 0.0, 0.14,
                          bool(abs(fb.alpha_model - 0.14) <= 0.01), "+-0.01 (paper's last digit)"))
    ft = boxes.fit(m, f["f"], "biased", stderr=f["stderr"], m_min=5)
    check.rows.append(Row("alpha, same fit over m >= 5 only", ft.alpha, ft.stderr["alpha"], 0.14, None,
                          "for information: the decay of the tail"))
    fp = boxes.fit(m, f["f"], "power", stderr=f["stderr"])
    check.rows.append(Row("beta, ring f_M fitted by A e^-alpha m / m^beta", fp.beta, fp.stderr["beta"], 1.0,
                          None, "paper: 1/m (eq. inel); no error given"))
    check.rows.append(Row("chi2/dof of the biased fit", fb.chi2 / max(fb.dof, 1), None, "~1", None,
                          "no paper number"))
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ok = f["f"] > 0
    ax.errorbar(m[ok], f["f"][ok], yerr=f["stderr"][ok], fmt="o", ms=3, capsize=1.5,
                label="ring tau=100, r=0.7")
    law = boxes.stationary("biased", N, M)
    keep = law.P > 1e-8
    ax.semilogy(law.m[keep], law.P[keep], "k-", lw=1, label="biased model, lambda=3")
    ax.semilogy(m[1:], fb.curve[1:], "r--", lw=1, label=f"fit e^-{fb.alpha:.3f} m / m")
    ax.set_yscale("log")
    ax.set_xlabel("m")
    ax.set_ylabel("f_M(m)")
    ax.set_title(f"ring N={N}, M={M}, duration {duration:g} [{size}]", fontsize=9)
    ax.legend(fontsize=8)
    check.figure = save(fig, out / "sec4_fit_ring.png")
    check.notes = ("the biased model's law at lambda = 3 (no free parameter) follows the ring's f_M "
                   "over three decades; a weighted fit of e^-alpha m / m over all m >= 1 is dominated "
                   "by small m, where the 1/m form does not hold (chi2/dof >> 1)")
    return check
