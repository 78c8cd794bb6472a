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
v_hi. The exponent alpha of the free fit exp(-(|v|/b)^alpha) is fitted on the collisional
part of the law, P exp(v^2 / (2 T_F)): for this Fokker-Planck equation the bath contributes
exactly -v^2 / (2 T_F) to log P (zero flux), which steepens a fit of P itself (alpha 1.04,
1.52: shown beside). The exponent is judged within 4 fit-range systematics (half the
difference of the exponents fitted on the two halves of the tail window, |v| in [v_lo,
v_hi]); the law is computed, no statistical error.

Particles: independent replicas with their own seeds at dt and 2 dt, extrapolated to
dt -> 0 with the scheme's weak order 2 (the bias at dt = tau_c / 10 is several standard
errors). T_g and a2 are measured about the particles' mean velocity V: the collision force
conserves momentum, so V is an Ornstein-Uhlenbeck process of the bath alone, <V^2> = T_F / N
with relaxation time tau / 2, longer than a run. <v^2> about zero carries that mode, + T_F / N
on average (5e-5 at N = 20000, two of the errors stated before) and a scatter from seed to
seed (one seed of eight had V^2 = 10 T_F / N, T_g 5e-4 high) that no block of one run
resolves; the N -> inf law has V = 0. About V the blocks of one run still underestimate:
T_g and a2 decorrelate over ~0.1-0.3 time units (the blocking curve of a 2.56-unit run
rises by 1.3x and 1.7x from blocks of 0.02 to 0.16-0.64), longer than the blocks a 0.5-unit
run allows. The error is therefore the replicas' spread, combined as 4/3 and 1/3 with
Welch's degrees of freedom, and the tolerance the Student t quantile of the significance
of 4 standard errors (P_MIN) at those degrees of freedom; more replicas at dt than at 2 dt
(its weight is 4/3, its cost twice). The pooled block error is shown beside it.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.stats import t as student_t

from granukin.langevin.driver import simulate
from granukin.langevin.observables import Series, VelocityPdf
from granukin.langevin.plotting import save, subplots
from granukin.langevin.spatial.measures import sonine_a2
from granukin.langevin.stats import block_stderr
from granukin.meanfield import forces
from granukin.meanfield import model as M
from granukin.meanfield.fokker_planck import Grid
from granukin.meanfield.stationary import solve, tail_fits

from . import P_MIN, Check, Row, judge

TITLE = "Sec. V: tau > tau_c, Gaussian core of variance ~ (tau_c/tau) T_F and exponential tail"

PARAMS = {"g": "two_regime", "tau": 1.0, "T_F": 1.0, "tau_c": 0.01, "beta_prime": 0.0, "u_c": 0.2}
#: (N a replica, (replicas at dt, at 2 dt), dt, burn-in, measured time, force method)
SIZES = {"quick": (10000, (10, 4), 0.001, 0.5, 0.5, "auto"),
         # the FFT sum (16384 nodes, relative error ~1e-7) is 10x faster than the exact one at N >> 10^5
         "full": (100000, (10, 4), 0.0005, 0.5, 5.0, "fft")}
SEED = 7


def replica(n, dt, seed, burn_in, duration, force_method="auto", pdf=False):
    """One run of N particles: per sample T_g and a2 about the mean velocity V, and V^2.
    Returns ``{name: (mean, block stderr)}`` for ``T_g``, ``a2``, ``V2``, and the velocity
    histogram (``velocity_pdf``) with ``pdf``."""
    p = {**PARAMS, "N": n, "dt": dt, "force_method": force_method, "force_bins": 16384}
    sim = M.Particles(rng=seed, **{k: p[k] for k in M.PARTICLE_KEYS if k in p})
    series = {"T_g": Series(lambda s, c: float(np.var(s.v))),
              "a2": Series(lambda s, c: sonine_a2(s.v - s.v.mean())),
              "V2": Series(lambda s, c: float(s.v.mean()) ** 2)}
    observers = list(series.values())
    hist = VelocityPdf(121, 1.2, unit=1.0) if pdf else None
    observers += [hist] if pdf else []
    simulate(sim, observers, burn_in=burn_in, duration=duration, sample_every=0.01, results=lambda: None)
    out = {k: (float(np.mean(o.values)), block_stderr(o.values)) for k, o in series.items()}
    if pdf:
        out["velocity_pdf"] = hist.result()
    return out


def pooled(reps, key):
    """The replicas' mean of ``key``, its error from the replicas' spread and from the
    pooled block errors, and the number of replicas."""
    x = np.array([r[key][0] for r in reps])
    s = np.array([r[key][1] for r in reps])
    return float(x.mean()), float(x.std(ddof=1) / math.sqrt(x.size)), float(np.sqrt(np.sum(s ** 2)) / x.size), x.size


def richardson(reps_h, reps_2h, key):
    """X(0) = X(dt) + (X(dt) - X(2 dt)) / 3 from two sets of replicas: ``(value, error from
    the spread, Welch's degrees of freedom, pooled block error)``, errors combined as 4/3
    and 1/3."""
    a, b = pooled(reps_h, key), pooled(reps_2h, key)
    va, vb = (4 / 3 * a[1]) ** 2, (b[1] / 3) ** 2
    dof = (va + vb) ** 2 / (va ** 2 / (a[3] - 1) + vb ** 2 / (b[3] - 1))
    return a[0] + (a[0] - b[0]) / 3, math.sqrt(va + vb), dof, math.hypot(4 / 3 * a[2], b[2] / 3)


def _law(p, beta_prime):
    f = forces.two_regime(p["tau_c"], beta_prime, p["u_c"])
    st = solve(Grid(4.0, 4096), f, p["tau"], p["T_F"])
    v, P = st.grid.v, st.P
    v_hi = float(np.max(np.abs(v[P > 1e-12 * P.max()])))
    return st, tail_fits(v, P, 3.0 * math.sqrt(st.T_g), v_hi), v_hi


def tail_alpha(v, P, v_lo, v_hi):
    """The free-fit exponent alpha of exp(-(|v|/b)^alpha) on v_lo <= |v| <= v_hi and its
    fit-range systematic (half the difference of the exponents on the two halves)."""
    mid = 0.5 * (v_lo + v_hi)
    lo, hi = (tail_fits(v, P, a, b)["free"]["alpha"] for a, b in ((v_lo, mid), (mid, v_hi)))
    return tail_fits(v, P, v_lo, v_hi)["free"]["alpha"], abs(lo - hi) / 2


def run(size: str, out) -> Check:
    p = PARAMS
    tau, T_F, tau_c, u_c = p["tau"], p["T_F"], p["tau_c"], p["u_c"]
    st, fits, v_hi = _law(p, 0.0)
    st32, fits32, v_hi32 = _law(p, 0.5)
    v_lo = [3.0 * math.sqrt(x.T_g) for x in (st, st32)]
    alpha = [tail_alpha(x.grid.v, x.P * np.exp(x.grid.v ** 2 / (2 * T_F)), lo, hi)
             for x, lo, hi in zip((st, st32), v_lo, (v_hi, v_hi32))]
    v, P, d = st.grid.v, st.P, st.grid.delta
    core_width = math.sqrt(tau_c * T_F / tau)
    core = tail_fits(v, P, 0.0, core_width)["gaussian"]["b"] / 2.0
    faces = np.concatenate([[-st.grid.v_max], st.grid.faces, [st.grid.v_max]])
    cdf = np.concatenate([[0.0], np.cumsum(P) * d])
    q = float(np.sum(P * d * (1 - (np.interp(v + u_c, faces, cdf) - np.interp(v - u_c, faces, cdf)))))
    b_pred = T_F * tau_c / (tau * u_c)
    n, n_rep, dt, burn_in, duration, fm = SIZES[size]
    seeds = iter(np.random.SeedSequence(SEED).spawn(sum(n_rep)))
    reps = {h: [replica(n, h, next(seeds), burn_in, duration, fm, pdf=(i == 0 and h == dt)) for i in range(k)]
            for h, k in zip((dt, 2 * dt), n_rep)}
    pdf = reps[dt][0]["velocity_pdf"]
    T_dt = pooled(reps[dt], "T_g")
    rich = {key: richardson(reps[dt], reps[2 * dt], key) for key in ("T_g", "a2")}
    V2 = pooled(reps[dt] + reps[2 * dt], "V2")
    pdf_tails = M.tails(pdf["v"], pdf["pdf"], pdf["stderr"], pdf["T"], 3.0)
    pred = tau_c / tau * T_F
    rows = [
        Row("core variance (Gaussian fit, |v| < sigma)", core, None, pred,
            abs(core / pred - 1) <= 2 * q + tau_c / tau, f"|x/paper - 1| <= 2q + tau_c/tau = {2 * q + tau_c / tau:.3f}"),
        Row("stationary a2", st.a2, None, "> 0", st.a2 > 0, "non-Gaussian"),
        judge("tail exponent alpha, beta' = 0 (collisional part)", alpha[0][0], 0.0, 1.0,
              systematic=alpha[0][1], note=f"|v| in [{v_lo[0]:.2g}, {v_hi:.2g}]"),
        Row("tail exponent alpha, beta' = 0, of P itself", fits["free"]["alpha"], None, 1.0, None,
            "steepened by the bath's -v^2/(2 T_F)", claim=False),
        Row("tail scale b of exp(-|v|/b)", fits["exp"]["b"], None, round(b_pred, 6),
            abs(fits["exp"]["b"] / b_pred - 1) <= v_hi * tau_c / (tau * u_c),
            f"|x/paper - 1| <= v_hi tau_c/(tau u_c) = {v_hi * tau_c / (tau * u_c):.3f}"),
        judge("tail exponent alpha, beta' = 1/2 (collisional part)", alpha[1][0], 0.0, 1.5,
              systematic=alpha[1][1], note=f"|v| in [{v_lo[1]:.2g}, {v_hi32:.2g}]"),
        Row("tail exponent alpha, beta' = 1/2, of P itself", fits32["free"]["alpha"], None, 1.5, None,
            "steepened by the bath's -v^2/(2 T_F)", claim=False),
        Row(f"particles T_g, dt = {dt:g}", T_dt[0], T_dt[1], f"stat. {st.T_g:.4g}",
            None, "the time-step bias O(dt^2) not removed (judged below, extrapolated)", claim=False),
    ]
    for key, what in (("T_g", f"stat. {st.T_g:.4g}"), ("a2", f"stat. {st.a2:.3g}")):
        value, err, dof, blocks = rich[key]
        k = round(float(student_t.ppf(1 - P_MIN / 2, dof)), 2)
        rows.append(judge(f"particles {key}, dt -> 0 (Richardson)", value, err, what,
                          target=st.T_g if key == "T_g" else st.a2, k=k,
                          note=f"stderr from the spread of {n_rep[0]} + {n_rep[1]} replicas, k = t quantile of "
                               f"p = {P_MIN:.2g} at {dof:.1f} dof; pooled block error {blocks:.2g}"))
    rows.append(Row("particles tail exponent alpha", pdf_tails.get("free", {"alpha": math.nan})["alpha"], None,
                    1.0, None, "the fit of the histogram, for the record" + pdf_tails.get("note", ""),
                    claim=False))
    figure = _plot(out / "sec5_core_tail.png", st, st32, pdf, core, fits, p)
    return Check("sec5_core_tail", TITLE, size, rows, figure,
                 notes=f"q = {q:.3f}; stationary iterations {st.iterations}; particles: {n_rep[0]} and {n_rep[1]} "
                       f"replicas of N = {n} at dt = {dt:g} and at {2 * dt:g}, {duration:g} time units each after "
                       f"{burn_in:g}; centre-of-mass mode <V^2> = {V2[0]:.3g} +- {V2[1]:.2g} "
                       f"(T_F/N = {T_F / n:.3g}), removed from T_g and a2")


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
