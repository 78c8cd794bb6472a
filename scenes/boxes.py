"""Scene adapter of the balls-in-boxes models (paper section IV): ``model = "boxes"``.

    model = "boxes"
    [params]
    N = 300
    M = 100
    rates = "biased"        # "unbiased" | "biased" | "power" | { W_in = "...", W_out = "..." }
    method = "gillespie"    # "gillespie" | "master" | "exact"
    hops = 10000000
    average = "hop"         # "hop" | "time"
    sampler = "auto"        # gillespie: "auto" | "slots" | "bands" | "fenwick"
    [observe]
    density_pdf = true
    P0 = true
    alpha = true

The model takes no [time] table: ``gillespie`` runs ``hops`` hops (after ``burn_in * hops``
discarded ones); ``master`` solves dP/dt = 0 directly, or integrates the ODE from
Poisson(lambda) up to ``t_max`` hops per box when ``t_max > 0``; ``exact`` gives the
mean-field law by detailed balance (``law = "mean_field"``) or the finite system's law
(``law = "finite"``: product measure for state-independent rates, enumeration otherwise).
"""
from __future__ import annotations

import math

import numpy as np

from granukin import boxes
from granukin.boxes.rates import RateError
from granukin.langevin.expression import ExpressionError
from granukin.scenes.scene import Model
from granukin.scenes.spec import Budget, Param, SceneError


def _rates_check(value):
    if isinstance(value, str):
        return None if value in ("unbiased", "biased", "power") else \
            "must be 'unbiased', 'biased', 'power' or a table { W_in = '...', W_out = '...' }"
    try:
        boxes.make(value)
    except ExpressionError as err:   # names the table's key and its text
        raise SceneError(f"params.rates.{err}") from None
    except RateError as err:
        return str(err)
    return None


PARAMS = {
    "N": Param(int, 300, low=1, doc="number of particles"),
    "M": Param(int, 100, low=1, doc="number of boxes"),
    "rates": Param((str, dict), "biased", check=_rates_check,
                   doc="rate model: unbiased, biased, power, or { W_in, W_out } expressions in m, P0, N, M"),
    "beta": Param(float, 0.5, low=0.0, doc="exponent of the power model's rates m^beta"),
    "method": Param(str, "exact", choices=("gillespie", "master", "exact"), doc="how the law is found"),
    "hops": Param(int, 10_000_000, low=64, doc="gillespie: hops averaged over"),
    "burn_in": Param(float, 0.1, low=0.0, high=10.0, doc="gillespie: discarded hops, as a fraction of hops"),
    "average": Param(str, "hop", choices=("hop", "time"),
                     doc="average per hop (the paper's time step) or per unit of continuous time"),
    "t_max": Param(float, 0.0, low=0.0, doc="master: 0 = direct stationary solve; > 0 = integrate to t_max (hops per box)"),
    "law": Param(str, "mean_field", choices=("mean_field", "finite"),
                 doc="exact: mean-field (M -> infinity) law or the finite system's"),
    "sampler": Param(str, "auto", choices=boxes.gillespie.SAMPLERS,
                     doc="gillespie: 'slots' O(1) per hop (W_out, W_in = g m^beta with "
                         "0 <= beta <= 1), 'bands' O(1) and 'fenwick' O(log k_max) for any "
                         "separable rates, 'auto' the one measured fastest "
                         "(boxes.gillespie.sampler_for)"),
}

OBSERVABLES = {
    "density_pdf": {"m_max": Param(int, 0, low=0, doc="largest m reported (0: up to P_m < 1e-12)")},
    "P0": {},
    "alpha": {},
}


def _check(params):
    try:
        model = boxes.make(params["rates"], params["beta"]).bind(params["N"], params["M"])
        if params["method"] == "gillespie":
            sr = boxes.gillespie.separable(model, params["N"], params["M"])
            boxes.gillespie.sampler_for(sr, params["sampler"])
    except RateError as err:
        raise SceneError(f"params.rates = {params['rates']!r}: {err}") from None
    except ValueError as err:
        raise SceneError(f"params: {err}") from None
    if params["method"] == "master" and params["M"] == 1:
        raise SceneError("params.M = 1: the master equation needs M >= 2 (one box has no hops); "
                         "use method = 'exact'")


def _law(scene, progress):
    p = scene.params
    N, M, beta, avg = p["N"], p["M"], p["beta"], p["average"]
    if p["method"] == "gillespie":
        res = boxes.simulate(p["rates"], N, M, p["hops"], beta=beta, burn_in=p["burn_in"],
                             rng=scene.seed_sequence(), progress=progress, sampler=p["sampler"])
        P, se = res.f(avg)
        chunks = res.chunk_hop.shape[0]
        if res.hops and np.isnan(se).all():
            scene.warnings.append(
                f"params.hops = {p['hops']}: {res.hops // chunks} hops in each of the {chunks} chunks, "
                f"fewer than N = {N}: the chunks are correlated, so the standard errors are "
                f"unknown (NaN) and the averages may not have converged; run at least {chunks * N} hops")
        return P, se
    progress.total, progress.label = 1.0, f"boxes {p['method']} N={N} M={M}"
    if p["method"] == "master":
        if p["t_max"] > 0:
            P = boxes.integrate(p["rates"], N, M, p["t_max"], beta=beta).P[-1]
            P = np.pad(P, (0, N + 1 - P.size))  # the equation's state may be cut at n_max < N
        else:
            P = boxes.master_stationary(p["rates"], N, M, beta=beta)[0]
    elif p["law"] == "finite":
        model = boxes.make(p["rates"], beta).bind(N, M)
        exact_law = boxes.finite_law if (model.uses_P0 or model.mu_beta is not None) else boxes.product_law
        P = exact_law(model, N, M, average="hop" if avg == "hop" else "time").P
    else:
        P = boxes.stationary(p["rates"], N, M, beta=beta).P
    progress.update(1.0)
    return P, np.zeros_like(P)


def run(scene, progress):
    P, se = _law(scene, progress)
    if np.isnan(P).all():
        scene.warnings.append("interrupted during the burn-in: nothing was measured")
        return {}
    m = np.arange(P.size)
    out = {}
    if "density_pdf" in scene.observe:
        m_max = scene.observe["density_pdf"]["m_max"]
        top = m_max if m_max else int(np.flatnonzero(P >= 1e-12 * P.max())[-1])
        top = min(top, P.size - 1)
        out["density_pdf"] = {
            "m": m[: top + 1], "P": P[: top + 1], "stderr": se[: top + 1],
            "plot": {"x": "m", "y": ["P"], "yerr": {"P": "stderr"}, "logy": True, "style": {"P": "o"},
                     "xlabel": "m", "ylabel": "f_M(m)",
                     "title": f"density_pdf ({scene.params['method']}, {scene.params['average']})"}}
    if "P0" in scene.observe:
        out["P0"] = {"value": float(P[0]), "stderr": float(se[0])}
    if "alpha" in scene.observe:
        model = boxes.make(scene.params["rates"], scene.params["beta"])
        kind = {0.0: "unbiased", 1.0: "biased"}.get(model.beta, "power")
        if model.name == "user":
            kind = "power"
        stochastic = scene.params["method"] == "gillespie"
        # exact and master laws: fit where P_m carries its relative precision
        keep = slice(None) if stochastic else slice(0, int(np.flatnonzero(P >= 1e-12 * P.max())[-1]) + 1)
        try:
            known = stochastic and not np.isnan(se).all()
            r = boxes.fit(m[keep], P[keep], kind, stderr=se if known else None)
        except ValueError as err:
            if not progress.stop:
                raise
            # interrupted after too few chunks to fit: keep the other observables
            scene.warnings.append(f"alpha: not fitted, the run was interrupted too early ({err})")
        else:
            out["alpha"] = {"value": r.alpha, "stderr": (r.stderr["alpha"] if known else math.nan)
                            if stochastic else 0.0,
                            "form": kind, "beta": r.beta}
    return out


def _plan(p, time, observe) -> Budget:
    """Memory (~200 bytes per particle and ~100 per box: occupancies, classes, sums and the
    rates' tables) and run time (gillespie: ~1e7 hops/s on one core)."""
    memory = 200.0 * p["N"] + 100.0 * p["M"]
    basis = f"params.N = {p['N']}, params.M = {p['M']} at ~200 bytes a particle and ~100 a box"
    if p["method"] != "gillespie":
        return Budget(memory, 0.0, basis)
    hops = p["hops"] * (1.0 + p["burn_in"])
    return Budget(memory, hops / 1e7, basis, f"params.hops = {p['hops']} (burn-in included: "
                                             f"{hops:.3g}) at ~1e7 hops/s")


MODEL = Model(name="boxes", doc=__doc__.splitlines()[0], params=PARAMS, observables=OBSERVABLES,
              run=run, time=None, check=_check, plan=_plan)
