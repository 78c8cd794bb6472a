"""Section V: for tau > tau_c a narrow Gaussian core of variance about (tau_c / tau) T_F and
an exponential tail (beta' = 0; exp(-|v|^{3/2}) for beta' = 1/2, case (b) of the last figure).

The two-regime force (eq. stima) at tau / tau_c = 100, u_c = 2 sqrt(tau_c T_F / tau) (the
relative speed of partners inside a cluster), on the self-consistent stationary law
(L1 tolerance 1e-11) and on N particles run by the scene runner.

Tolerances, derived from the model: the core Gaussian (fitted on |v| < sqrt(tau_c T_F / tau))
has variance T_F / (1 + (1 - q) tau / tau_c) to first order, q the fraction of partner
pairs with |v - v'| > u_c, so |var tau / (tau_c T_F) - 1| <= 2 q + tau_c / tau. In the tail
U ~ (u_c / tau_c) |v|, so P ~ exp(-|v| / b), b = T_F tau_c / (tau u_c), steepened by the
bath term v^2 / (2 T_F): |b_fit / b - 1| <= v_hi tau_c / (tau u_c) over a fit ending at
v_hi. Exponents of the free fit exp(-(|v|/b)^alpha) within 0.25 of the paper's form
(nearer to it than to the next one). Particles at dt and 2 dt, extrapolated to dt -> 0 with
the scheme's weak order 2 (the bias at dt = tau_c / 10 is several standard errors), within
4 combined block standard errors of the stationary law.
"""
from __future__ import annotations

import math

import numpy as np

from granukin import scenes
from granukin.langevin.plotting import save, subplots
from granukin.meanfield import forces
from granukin.meanfield.fokker_planck import Grid
from granukin.meanfield.stationary import solve, tail_fits

from . import Check, Row

TITLE = "Sec. V: tau > tau_c, Gaussian core of variance ~ (tau_c/tau) T_F and exponential tail"

PARAMS = {"g": "two_regime", "tau": 1.0, "T_F": 1.0, "tau_c": 0.01, "beta_prime": 0.0, "u_c": 0.2}


def _law(p, beta_prime):
    f = forces.two_regime(p["tau_c"], beta_prime, p["u_c"])
    st = solve(Grid(4.0, 4096), f, p["tau"], p["T_F"])
    v, P = st.grid.v, st.P
    v_hi = float(np.max(np.abs(v[P > 1e-12 * P.max()])))
    return st, tail_fits(v, P, 3.0 * math.sqrt(st.T_g), v_hi), v_hi


def run(size: str, out) -> Check:
    p = PARAMS
    tau, T_F, tau_c, u_c = p["tau"], p["T_F"], p["tau_c"], p["u_c"]
    st, fits, v_hi = _law(p, 0.0)
    st32, fits32, _ = _law(p, 0.5)
    v, P, d = st.grid.v, st.P, st.grid.delta
    core_width = math.sqrt(tau_c * T_F / tau)
    core = tail_fits(v, P, 0.0, core_width)["gaussian"]["b"] / 2.0
    faces = np.concatenate([[-st.grid.v_max], st.grid.faces, [st.grid.v_max]])
    cdf = np.concatenate([[0.0], np.cumsum(P) * d])
    q = float(np.sum(P * d * (1 - (np.interp(v + u_c, faces, cdf) - np.interp(v - u_c, faces, cdf)))))
    b_pred = T_F * tau_c / (tau * u_c)
    # full size: the FFT sum (16384 nodes, relative error ~1e-7) is 10x faster than the exact one at N = 10^6
    n, dt, duration, fm = (20000, 0.001, 0.5, "auto") if size == "quick" else (10 ** 6, 0.0005, 5.0, "fft")
    runs = [scenes.run({"model": "meanfield", "seed": 7,
                        "params": {**p, "N": n, "dt": h, "method": "particles", "force_method": fm,
                                   "force_bins": 16384},
                        "time": {"burn_in": 0.5, "duration": duration, "sample_every": 0.01},
                        "observe": {"T_g": True, "a2": True, "tails": True,
                                    "velocity_pdf": {"bins": 121, "v_max": 1.2}}})["observables"]
            for h in (dt, 2 * dt)]
    res = runs[0]
    # weak order 2: X(0) = X(dt) + (X(dt) - X(2 dt)) / 3, standard errors combined
    rich = {k: (runs[0][k]["value"] + (runs[0][k]["value"] - runs[1][k]["value"]) / 3,
                math.hypot(4 / 3 * runs[0][k]["stderr"], runs[1][k]["stderr"] / 3)) for k in ("T_g", "a2")}
    pred = tau_c / tau * T_F
    rows = [
        Row("core variance (Gaussian fit, |v| < sigma)", core, None, pred,
            abs(core / pred - 1) <= 2 * q + tau_c / tau, f"|x/paper - 1| <= 2q + tau_c/tau = {2 * q + tau_c / tau:.3f}"),
        Row("stationary a2", st.a2, None, "> 0", st.a2 > 0, "non-Gaussian"),
        Row("tail exponent alpha, beta' = 0", fits["free"]["alpha"], None, 1.0,
            abs(fits["free"]["alpha"] - 1.0) < 0.25, "within 0.25"),
        Row("tail scale b of exp(-|v|/b)", fits["exp"]["b"], None, round(b_pred, 6),
            abs(fits["exp"]["b"] / b_pred - 1) <= v_hi * tau_c / (tau * u_c),
            f"|x/paper - 1| <= v_hi tau_c/(tau u_c) = {v_hi * tau_c / (tau * u_c):.3f}"),
        Row("tail exponent alpha, beta' = 1/2", fits32["free"]["alpha"], None, 1.5,
            abs(fits32["free"]["alpha"] - 1.5) < 0.25, "within 0.25"),
        Row(f"particles T_g, dt = {dt:g}", res["T_g"]["value"], res["T_g"]["stderr"], f"stat. {st.T_g:.4g}",
            None, "(time-step bias O(dt^2) not removed)"),
        Row("particles T_g, dt -> 0 (Richardson)", rich["T_g"][0], rich["T_g"][1], f"stat. {st.T_g:.4g}",
            abs(rich["T_g"][0] - st.T_g) < 4 * rich["T_g"][1], "4 stderr"),
        Row("particles a2, dt -> 0 (Richardson)", rich["a2"][0], rich["a2"][1], f"stat. {st.a2:.3g}",
            abs(rich["a2"][0] - st.a2) < 4 * rich["a2"][1], "4 stderr"),
        Row("particles tail exponent alpha", res["tails"]["free"]["alpha"], None, 1.0, None,
            "(fit of the histogram, for the record)"),
    ]
    figure = _plot(out / "sec5_core_tail.png", st, st32, res["velocity_pdf"], core, fits, p)
    return Check("sec5_core_tail", TITLE, size, rows, figure,
                 notes=f"q = {q:.3f}; stationary iterations {st.iterations}; particles N = {n}")


def _plot(path, st, st32, pdf, core, fits, p):
    v = st.grid.v
    fig, ax = subplots(figsize=(6, 4.2))
    ax.semilogy(v, st.P, "-", label="stationary law, beta' = 0")
    ax.semilogy(v, st32.P, "-", label="stationary law, beta' = 1/2")
    ax.errorbar(pdf["v"], pdf["pdf"], yerr=pdf["stderr"], fmt=".", ms=3, label="particles, beta' = 0")
    ax.semilogy(v, np.exp(-0.5 * v ** 2 / core) / math.sqrt(2 * math.pi * core), "--",
                label="core Gaussian, variance (tau_c/tau) T_F")
    e = fits["exp"]
    ax.semilogy(v, np.exp(e["c"] - np.abs(v) / e["b"]), ":", label="exp(-|v|/b) fit")
    ax.semilogy(v, np.exp(-0.5 * v ** 2 / p["T_F"]) / math.sqrt(2 * math.pi * p["T_F"]), "-.",
                lw=0.8, label="bath Gaussian, variance T_F")
    ax.set_ylim(1e-9, 10 * st.P.max())
    ax.set_xlim(-1.5, 1.5)
    ax.set_xlabel("v")
    ax.set_ylabel("P(v)")
    ax.set_title(f"tau/tau_c = {p['tau'] / p['tau_c']:g}, u_c = {p['u_c']}", fontsize=9)
    ax.legend(fontsize=7)
    save(fig, path)
    return path
