"""Scene adapter of the balls-in-boxes models (paper section IV): ``model = "boxes"``.

    model = "boxes"
    [params]
    N = 300
    M = 100
    rates = "biased"        # "unbiased" | "biased" | "power" | { W_in = "...", W_out = "..." }
    process = "pairs"       # "pairs" | "paper" (section IV's words: one hop a step)
    method = "gillespie"    # "gillespie" | "master" | "exact"
    hops = 10000000
    burn_in = 1000000       # hops discarded (default hops/10)
    average = "hop"         # "hop" | "time"
    sampler = "auto"        # gillespie: "auto" | "slots" | "bands" | "fenwick"
    [observe]
    density_pdf = true
    P0 = true
    alpha = true

The model takes no [time] table: its clock is the hop count. ``gillespie`` runs ``hops``
hops after ``burn_in`` discarded ones (default hops/10); ``master`` solves dP/dt = 0
directly, or integrates the ODE from Poisson(lambda) up to ``t_max`` hops per box when
``t_max > 0``; ``exact`` gives the mean-field law by detailed balance (``law =
"mean_field"``) or the finite system's law (``law = "finite"``: product measure for
state-independent rates, enumeration otherwise). ``process`` picks the chain
(:class:`granukin.boxes.Process`): ``pairs`` (rate W_out(n_i) W_in(n_j) for each ordered
pair of boxes) or ``paper`` (each step a departure box by W_out, a landing box among the
others by W_in); they share their mean-field laws, not their finite ones.
"""
from __future__ import annotations

from granukin.boxes import process
from granukin.langevin.params import ParameterError
from granukin.scenes.scene import Model
from granukin.scenes.spec import Budget, Param, SceneError

PARAMS = {**{k: process.PARAMS[k] for k in ("N", "M", "rates", "beta", "process")},
          "method": Param(str, "exact", choices=("gillespie", "master", "exact"), doc="how the law is found"),
          **process.RUN, "sampler": process.PARAMS["sampler"]}


def _process(params, seed=None) -> process.Process:
    try:
        return process.Process(rng=seed, **{k: params[k] for k in process.PARAMS})
    except ParameterError as err:
        raise SceneError(str(err)) from None


def _check(params):
    proc = _process(params)
    if params["method"] == "gillespie":
        try:
            proc.sampler()
        except ParameterError as err:
            raise SceneError(str(err)) from None
    if params["method"] == "master" and params["M"] == 1:
        raise SceneError("params.M = 1: the master equation needs M >= 2 (one box has no hops); "
                         "use method = 'exact'")


def run(scene, progress):
    p = scene.params
    proc = _process(p, scene.seed_sequence())
    try:
        if p["method"] == "gillespie":
            res = proc.run(scene.observe, hops=p["hops"], burn_in=p["burn_in"], average=p["average"],
                           progress=progress)
        else:
            res = proc.law(scene.observe, method=p["method"], law=p["law"], t_max=p["t_max"],
                           average=p["average"], progress=progress)
    except ParameterError as err:
        raise SceneError(str(err)) from None
    scene.warnings.extend(res.warnings)
    return res


def _plan(p, time, observe) -> Budget:
    """Memory (~200 bytes per particle and ~100 per box: occupancies, classes, sums and the
    rates' tables) and run time (gillespie: ~1e7 hops/s on one core)."""
    memory = 200.0 * p["N"] + 100.0 * p["M"]
    basis = f"params.N = {p['N']}, params.M = {p['M']} at ~200 bytes a particle and ~100 a box"
    if p["method"] != "gillespie":
        return Budget(memory, 0.0, basis)
    hops = p["hops"] + (p["hops"] // 10 if p["burn_in"] is None else p["burn_in"])
    return Budget(memory, hops / 1e7, basis, f"params.hops = {p['hops']} (burn-in included: "
                                             f"{hops:.3g}) at ~1e7 hops/s")


MODEL = Model(name="boxes", doc=__doc__.splitlines()[0], params=PARAMS, observables=process.OBSERVABLES,
              run=run, time=None, check=_check, plan=_plan)
