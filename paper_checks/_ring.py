"""Runs of the ring shared by the section II checks (Figs. 2-10)."""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from granukin import scenes
from granukin.langevin.stats import mean_stderr

from ._sweep import run_grid

# C(R) on the ring: from well below the mean spacing to a quarter of the ring
CORRELATION = {"R_min": 0.01, "R_max": 50.0, "points": 30}

# the paper's four bath times (Fig. 2) and the step each needs (dt << tau, dt << tau_c)
TAUS = (0.01, 2.0, 100.0, 1000.0)
DT = {0.01: 0.001, 2.0: 0.01, 100.0: 0.01, 1000.0: 0.01}
SIZES = {"quick": dict(N=200, r=(1.0, 0.9, 0.7), burn_in=200.0, duration=1000.0),
         "full": dict(N=200, r=(1.0, 0.99, 0.95, 0.9, 0.8, 0.7, 0.6, 0.5), burn_in=2000.0,
                      duration=20000.0)}


def ring_scene(N, tau, r, dt, burn_in, duration, observe, seed=1, sample_every=None, tc=1e-5):
    """One ring scene (TC model on, as the clustered runs need it; samples every duration/2000)."""
    return {"model": "ring", "seed": seed,
            "params": {"N": N, "L": float(N), "tau": tau, "T_F": 1.0, "r": r, "dt": dt, "tc": tc},
            "time": {"burn_in": burn_in, "duration": duration,
                     "sample_every": sample_every or max(dt, duration / 2000)},
            "observe": observe}


def ring(*args, **kwargs):
    """Run :func:`ring_scene` and return its observables."""
    return scenes.run(ring_scene(*args, **kwargs))["observables"]


@lru_cache(maxsize=None)
def grid(size: str, out: str):
    """T_g, W, injected power, d2 and H_M/H_M* on the (tau, r) grid of Figs. 2, 3, 6, 7,
    run as a sweep (:mod:`granukin.paper_checks._sweep`) in ``out/sweeps/ring_grid_SIZE``."""
    s = SIZES[size]
    scene = ring_scene(s["N"], TAUS[0], 1.0, DT[TAUS[0]], s["burn_in"], s["duration"],
                       {"T_g": True, "W": True, "injected_power": True,
                        "correlation_integral": CORRELATION, "entropy": {"M": 80}}, seed=7)
    axes = {"tau": {"values": list(TAUS), "dt": [DT[t] for t in TAUS]}, "r": list(s["r"])}
    sweep, results = run_grid("ring_grid", size, out, scene, axes)
    table = {}
    for i, o in enumerate(results):
        c = sweep.coords(i)
        row = {name: (o[name]["value"], o[name]["stderr"]) for name in ("T_g", "W", "injected_power", "entropy")}
        row["d2"] = d2_with_systematic(o["correlation_integral"])
        row["H_M_star"] = o["entropy"]["H_M_star"]
        table[c["tau"], c["r"]] = row
    return table


#: Fig. 6's d2 from independent replicas (seeds spawned per point): (burn-in, duration) per
#: tau; the homogeneous ring starts in its stationary law (uniform positions), the
#: clustered one needs the grid's burn-in to cluster
D2_REPLICAS = 16
D2_TIMES = {"quick": {0.01: (2.0, 8.0), 1000.0: (200.0, 50.0)},
            "full": {0.01: (50.0, 500.0), 1000.0: (2000.0, 1000.0)}}


@lru_cache(maxsize=None)
def d2_replicas(size: str, out: str, tau: float, rs: tuple):
    """d2 at ``tau`` for each r of ``rs`` from :data:`D2_REPLICAS` independent replicas,
    run as a sweep in ``out/sweeps/ring_d2_tauTAU_SIZE``: each replica's C(R) (pairs i != j,
    the mean over its samples) is one row of :func:`granukin.paper_checks._d2.d2_fit`, so
    the stderr of d2 and the test of its form (the two half-window slopes, Student t with
    replicas - 1 dof) come from the replicas' spread. Returns {r: fit}."""
    from ._d2 import d2_fit
    burn_in, duration = D2_TIMES[size][tau]
    scene = ring_scene(SIZES[size]["N"], tau, rs[0], DT[tau], burn_in, duration,
                       {"correlation_integral": CORRELATION}, seed=11, sample_every=duration / 20)
    sweep, results = run_grid(f"ring_d2_tau{tau:g}", size, out, scene, {"r": list(rs), "replica": D2_REPLICAS})
    rows = {}
    for i, o in enumerate(results):
        rows.setdefault(sweep.coords(i)["r"], []).append(o["correlation_integral"]["C"])
    R = results[0]["correlation_integral"]["R"]
    return {r: d2_fit(R, np.array(c)) for r, c in rows.items()}


def d2_with_systematic(ci):
    """``(d2, stderr, systematic)``: the fitted slope, its block standard error, and the
    systematic error of the fit range, half the difference of the slopes fitted on the
    lower and upper halves (in log R) of the window."""
    R, C = np.asarray(ci["R"], dtype=float), np.asarray(ci["C"], dtype=float)
    lo, hi = ci["fit_range"]
    if not math.isfinite(ci["d2"]):
        return float("nan"), float("nan"), float("nan")
    mid = math.sqrt(lo * hi)
    halves = []
    for a, b in ((lo, mid), (mid, hi)):
        sel = (R >= a * (1 - 1e-9)) & (R <= b * (1 + 1e-9)) & (C > 0)
        halves.append(np.polyfit(np.log(R[sel]), np.log(C[sel]), 1)[0] if sel.sum() >= 2 else ci["d2"])
    return ci["d2"], ci["d2_stderr"], abs(halves[0] - halves[1]) / 2


def tolerance(err, sys):
    """Four combined standard errors: statistical and fit-range systematic."""
    return 4 * math.hypot(err, sys)




def line_fit(x, y, e):
    """Weighted least-squares line y = a + b x with standard errors e:
    ``(b, stderr of b, chi2, degrees of freedom)``, chi2 with the errors e as given."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    w = 1.0 / np.asarray(e, dtype=float) ** 2
    A = np.vstack([np.ones_like(x), x]).T
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    coef = cov @ (A.T @ (w * y))
    chi_sq = float(np.sum(w * (y - A @ coef) ** 2))
    return float(coef[1]), float(math.sqrt(cov[1, 1])), chi_sq, int(x.size - 2)


def weighted_slope(x, y, e):
    """Least-squares slope of y against x with standard errors e: ``(slope, stderr)``."""
    return line_fit(x, y, e)[:2]


def slope_with_systematic(x, y, e):
    """``(slope, stderr, systematic)``: the weighted slope over all points, its standard
    error, and half the difference of the slopes over the lower and upper halves."""
    s, err = weighted_slope(x, y, e)
    h = len(x) // 2
    lo = weighted_slope(x[:h + 1], y[:h + 1], e[:h + 1])[0]
    hi = weighted_slope(x[h:], y[h:], e[h:])[0]
    return s, err, abs(lo - hi) / 2


# the box statistics of Figs. 9 and 10: N = 300 rods, M = 100 boxes
BOXES = {"homogeneous": dict(tau=0.01, r=0.99, dt=0.001), "clustered": dict(tau=100.0, r=0.7, dt=0.01)}


@lru_cache(maxsize=None)
def box_runs(size: str):
    """f_M(m) and T_M(m) at N = 300, M = 100 in both regimes. The homogeneous regime barely
    moves (D = 0.01), so it is sampled by independent replicas (initial positions are
    uniform: its stationary law); the clustered one by one long run with block errors."""
    obs = {"density_pdf": {"M": 100}, "box_temperature": {"M": 100}}
    replicas = 12 if size == "quick" else 48
    reps = [ring(300, dt=0.001, tau=0.01, r=0.99, burn_in=5.0, duration=5.0, observe=obs,
                 seed=900 + k, sample_every=1.0) for k in range(replicas)]
    out = {}
    m = reps[0]["density_pdf"]["m"]
    width = min(len(r["density_pdf"]["f"]) for r in reps)
    f = np.array([r["density_pdf"]["f"][:width] for r in reps])
    out["homogeneous"] = {"m": m[:width], "f": f.mean(axis=0),
                          "f_err": mean_stderr(f),
                          "binomial": reps[0]["density_pdf"]["binomial"][:width]}
    Tw = min(len(r["box_temperature"]["T_unbiased"]) for r in reps)
    T = np.array([r["box_temperature"]["T_unbiased"][1:Tw] for r in reps])   # m >= 2: m = 1 has none
    out["homogeneous"].update(Tm=reps[0]["box_temperature"]["m"][1:Tw], T=T.mean(axis=0),
                              T_err=mean_stderr(T))
    duration = 2000.0 if size == "quick" else 40000.0
    c = ring(300, dt=0.01, tau=100.0, r=0.7, burn_in=300.0, duration=duration, seed=950,
             observe={**obs, "velocity_pdf": {"bins": 121, "v_max": 6.0}})
    out["clustered"] = {"m": c["density_pdf"]["m"], "f": c["density_pdf"]["f"],
                        "f_err": c["density_pdf"]["stderr"], "binomial": c["density_pdf"]["binomial"],
                        "Tm": c["box_temperature"]["m"], "T": c["box_temperature"]["T_unbiased"],
                        "T_paper": c["box_temperature"]["T"], "T_err": c["box_temperature"]["stderr"],
                        "T_zero": c["box_temperature"]["T_zero"],
                        "T_zero_err": c["box_temperature"]["stderr_zero"],
                        "velocity_pdf": c["velocity_pdf"]}
    return out
