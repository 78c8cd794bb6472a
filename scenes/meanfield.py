"""Scene adapter of the mean-field model (``model = "meanfield"``, paper section V).

``method`` picks one of three solutions of the same model: ``particles`` (N interacting
velocities, eq. angelo1), ``fokker_planck`` (the nonlinear eq. angelo2 in time on a velocity
grid) and ``stationary`` (the self-consistent law angelo5; takes no time, the [time] table
is ignored). The time-dependent methods start from the bath's Gaussian (variance T_F), run
``burn_in``, then average their observables over ``duration`` every ``sample_every``.

Observables: ``T_g`` = <v^2> and ``a2`` = <v^4>/(3 <v^2>^2) - 1 (block standard errors for
particles, 0 for the deterministic methods); ``velocity_pdf`` (bin averages, with the Gaussian
of the measured T_g and, for linear g, the exact N -> infinity law of variance
T_F/(1 + gamma tau)); ``tails`` (fits of log P: Gaussian, exp(-|v|^{3/2}/b), exp(-|v|/b), free
exponent); ``U`` and ``G`` (eq. angelo3) for the PDE methods only.
"""
from __future__ import annotations

import math

import numpy as np

from granukin.langevin.expression import ExpressionError
from granukin.langevin.rng import generator
from granukin.langevin.stats import block_means, mean_stderr, scalar
from granukin.meanfield import fokker_planck as fp
from granukin.meanfield import forces, particles, stationary
from granukin.scenes.spec import Budget, Param, SceneError, refuse_beyond_duration

from .scene import Model


def _check_g(value):
    if value in ("linear", "two_regime"):
        return None
    try:
        forces.from_expression(value)
    except ExpressionError as err:   # names the key and the text
        raise SceneError(f"params.{err}") from None
    except ValueError as err:
        return f"must be 'linear', 'two_regime' or an expression in u ({err})"
    return None


PARAMS = {
    "N": Param(int, 10000, low=2, doc="number of particles (method particles)"),
    "tau": Param(float, 1.0, low=0, low_open=True, doc="bath relaxation time"),
    "T_F": Param(float, 1.0, low=0, low_open=True, doc="bath temperature"),
    "dt": Param(float, 0.01, low=0, low_open=True, doc="time step (particles, fokker_planck)"),
    "g": Param(str, "linear", check=_check_g,
               doc="collision force: 'linear', 'two_regime' or an expression in u"),
    "gamma": Param(float, 1.0, low=0, doc="linear force g = -gamma u"),
    "tau_c": Param(float, 0.1, low=0, low_open=True, doc="two-regime: g = -u/tau_c for |u| < u_c"),
    "beta_prime": Param(float, 0.0, low=0, high=1, doc="two-regime: |g| ~ |u|^beta_prime for |u| >= u_c"),
    "u_c": Param(float, 0.5, low=0, low_open=True, doc="two-regime: the relative speed joining the regimes"),
    "method": Param(str, "particles", choices=("particles", "fokker_planck", "stationary"),
                    doc="solution method"),
    "force_method": Param(str, "auto", choices=particles.FORCE_METHODS,
                          doc="particles' mean-field sum: auto (exact where possible), linear, sorted, fft"),
    "force_bins": Param(int, 4096, low=2, doc="grid nodes of the fft mean-field sum"),
    "cells": Param(int, 2048, low=8, doc="velocity cells of the PDE methods"),
    "v_max": Param(float, 0.0, low=0, doc="PDE grid half-width (0: 8 sqrt(T_F))"),
    "tol": Param(float, 1e-11, low=0, low_open=True, doc="stationary: L1 tolerance of the fixed point"),
}

TIME = {
    "burn_in": Param(float, 5.0, low=0, doc="time discarded before measuring"),
    "duration": Param(float, 20.0, low=0, low_open=True, doc="measured time"),
    "sample_every": Param(float, 0.1, low=0, low_open=True, doc="time between samples"),
}

OBSERVABLES = {
    "velocity_pdf": {"bins": Param(int, 101, low=3, doc="histogram bins"),
                     "v_max": Param(float, 0.0, low=0,
                                    doc="half-width (0: where P > 1e-12 max P; particles: 1.2 max|v|)")},
    "T_g": {},
    "a2": {},
    "U": {},
    "G": {},
    "tails": {"v_lo": Param(float, 3.0, low=0, doc="fit from |v| = v_lo sqrt(T_g)")},
}


def _force(p):
    return forces.make(p["g"], gamma=p["gamma"], tau_c=p["tau_c"], beta_prime=p["beta_prime"],
                       u_c=p["u_c"])


def check(p: dict) -> None:
    """Cross-key checks: the force's method and the explicit force step's stability."""
    force = _force(p)
    if p["method"] != "particles":
        return
    try:
        particles.force_method(force, p["force_method"])
    except ValueError as err:
        raise SceneError(f"params.force_method = {p['force_method']!r}: {err}") from None
    rate = force.stiffness(particles.STIFFNESS_RANGE * math.sqrt(p["T_F"]))
    if force.gamma is None and p["dt"] * rate > 1.0:
        raise SceneError(f"params.dt = {p['dt']!r}: must be <= 1 / sup|g'| = "
                         f"{1.0 / rate:.4g} for g = {force.name} (sup over |u| <= "
                         f"{particles.STIFFNESS_RANGE:g} sqrt(T_F))")


def _grid(p) -> fp.Grid:
    return fp.Grid(p["v_max"] or 8.0 * math.sqrt(p["T_F"]), p["cells"])


def _pdf_curve(v, pdf, err, t_g, p, force):
    out = {"v": v, "pdf": pdf, "gaussian": np.exp(-0.5 * v ** 2 / t_g) / math.sqrt(2 * math.pi * t_g)}
    ys = ["pdf", "gaussian"]
    if err is not None:
        out["stderr"] = err
    if force.gamma is not None:
        var = p["T_F"] / (1.0 + force.gamma * p["tau"])
        out["exact"] = np.exp(-0.5 * v ** 2 / var) / math.sqrt(2 * math.pi * var)
        ys.append("exact")
    out["plot"] = {"x": "v", "y": ys, "logy": True, "xlabel": "v", "ylabel": "P(v)",
                   "style": {"gaussian": "--", "exact": ":"},
                   **({"yerr": {"pdf": "stderr"}} if err is not None else {})}
    return out


def _grid_pdf(grid, P, bins, v_max):
    """Bin averages of the cell values (from the cumulative mass at the bin edges)."""
    if v_max == 0.0:
        v_max = float(np.max(np.abs(grid.v[P > 1e-12 * P.max()]))) + 0.5 * grid.delta
    edges = np.linspace(-v_max, v_max, bins + 1)
    faces = np.concatenate([[-grid.v_max], grid.faces, [grid.v_max]])
    cdf = np.concatenate([[0.0], np.cumsum(P) * grid.delta])
    return 0.5 * (edges[1:] + edges[:-1]), np.diff(np.interp(edges, faces, cdf)) / np.diff(edges)


def _curves(grid, P, force, want):
    out = {}
    if "U" in want:
        out["U"] = {"v": grid.v, "U": stationary.potential(P, grid, force),
                    "plot": {"x": "v", "y": ["U"], "xlabel": "v", "ylabel": "U(v)"}}
    if "G" in want:
        out["G"] = {"v": grid.v, "G": fp.effective_force(P, grid, force, "centres"),
                    "plot": {"x": "v", "y": ["G"], "xlabel": "v", "ylabel": "G(v) = -U'(v)"}}
    return out


def _tails(v, pdf, err, t_g, v_lo):
    keep = pdf > 1e-12 * pdf.max() if err is None else pdf > 5 * err  # where P is resolved
    v_hi = float(np.max(np.abs(v[keep]))) if keep.any() else 0.0
    try:
        return stationary.tail_fits(v, pdf, v_lo * math.sqrt(t_g), v_hi, err)
    except ValueError as why:  # too few resolved bins beyond v_lo: report, do not fail the run
        return {"best": None, "note": f"no tail fit: {why}"}


def _run(scene, progress):
    p, t, want = scene.params, scene.time, scene.observe
    force = _force(p)
    method = p["method"]
    if method == "particles" and ({"U", "G"} & set(want)):
        name = sorted({"U", "G"} & set(want))[0]
        raise SceneError(f"observe.{name}: only with method = 'fokker_planck' or 'stationary' "
                         "(method = 'particles')")
    pdf_opts = want.get("velocity_pdf", {"bins": 101, "v_max": 0.0})
    if method == "stationary":
        progress.label = "meanfield stationary"
        st = stationary.solve(_grid(p), force, p["tau"], p["T_F"], tol=p["tol"])
        return _grid_results(st.grid, st.P, force, p, want, pdf_opts)

    every = max(1, round(t["sample_every"] / p["dt"]))
    n_samples = max(1, round(t["duration"] / (every * p["dt"])))
    burn = round(t["burn_in"] / p["dt"])
    if method == "fokker_planck":
        grid = _grid(p)
        solver = fp.FokkerPlanck(grid, force, p["tau"], p["T_F"], p["dt"])
        progress.total, progress.label = burn + n_samples * every, "meanfield fokker_planck"
        P = solver.advance(grid.gaussian(p["T_F"]), burn)
        acc = np.zeros(grid.cells)
        k = 0
        while k < n_samples and not progress.stop:
            P = solver.advance(P, every)
            acc += P
            k += 1
            progress.update(burn + k * every)
        return _grid_results(grid, acc / max(k, 1), force, p, want, pdf_opts)

    rng = generator(scene.seed_sequence().spawn(1)[0])
    v = rng.standard_normal(p["N"]) * math.sqrt(p["T_F"])
    stepper = particles.Stepper(force, p["dt"], p["tau"], p["T_F"], p["force_method"], p["force_bins"])
    m2, a2, hists = [], [], []
    need_pdf = "velocity_pdf" in want or "tails" in want
    edges = []

    def on_sample(v):
        x2 = float(np.dot(v, v)) / v.size
        m2.append(x2)
        a2.append(float(np.sum(v ** 4)) / v.size / (3.0 * x2 * x2) - 1.0)
        if need_pdf:
            if not edges:
                vm = pdf_opts["v_max"] or 1.2 * float(np.max(np.abs(v)))
                edges.append(np.linspace(-vm, vm, pdf_opts["bins"] + 1))
            hists.append(np.histogram(v, edges[0])[0] / (v.size * np.diff(edges[0])))

    particles.simulate(v, stepper, rng, burn_in_steps=burn, n_samples=n_samples, every=every,
                       on_sample=on_sample, progress=progress)
    out = {}
    if "T_g" in want:
        out["T_g"] = scalar(m2)
    if "a2" in want:
        out["a2"] = scalar(a2)
    if need_pdf and hists:
        centres = 0.5 * (edges[0][1:] + edges[0][:-1])
        blocks = block_means(np.array(hists))
        pdf = np.mean(hists, axis=0)
        err = mean_stderr(blocks)
        t_g = float(np.mean(m2))
        if "velocity_pdf" in want:
            out["velocity_pdf"] = _pdf_curve(centres, pdf, err, t_g, p, force)
        if "tails" in want:
            out["tails"] = _tails(centres, pdf, err, t_g, want["tails"]["v_lo"])
    return out


def _grid_results(grid, P, force, p, want, pdf_opts):
    out = {}
    t_g = grid.moment(P, 2)
    if "T_g" in want:
        out["T_g"] = {"value": t_g, "stderr": 0.0}
    if "a2" in want:
        out["a2"] = {"value": grid.moment(P, 4) / (3.0 * t_g ** 2) - 1.0, "stderr": 0.0}
    if "velocity_pdf" in want:
        v, pdf = _grid_pdf(grid, P, pdf_opts["bins"], pdf_opts["v_max"])
        out["velocity_pdf"] = _pdf_curve(v, pdf, None, t_g, p, force)
    if "tails" in want:
        out["tails"] = _tails(grid.v, P, None, t_g, want["tails"]["v_lo"])
    out.update(_curves(grid, P, force, want))
    return out


def plan(p: dict, time: dict, observe: dict) -> Budget:
    """Time step and sampling against the run's length; memory and run time (particles:
    ~50 bytes a particle, ~2e6 particle-steps/s for the sorted sums on one core)."""
    refuse_beyond_duration(time["duration"], (("params.dt", p["dt"]),
                                              ("time.sample_every", time["sample_every"])))
    duration = time["duration"]
    if p["method"] != "particles":
        return Budget(8.0 * p["cells"] * 64, 0.0, f"params.cells = {p['cells']}")
    steps = p["N"] * (time["burn_in"] + duration) / p["dt"]
    return Budget(50.0 * p["N"] + 16.0 * p["force_bins"], steps / 2e6,
                  f"params.N = {p['N']} particles at ~50 bytes each",
                  f"{steps:.3g} particle-steps at ~2e6/s")


MODEL = Model(
    name="meanfield",
    doc="mean-field Langevin velocities with a collision force g (section V): particles, "
        "Fokker-Planck, stationary law",
    params=PARAMS,
    observables=OBSERVABLES,
    run=_run,
    time=TIME,
    check=check,
    plan=plan,
)
