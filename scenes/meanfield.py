"""Scene adapter of the mean-field model (``model = "meanfield"``, paper section V).

``method`` picks one of three solutions of the same model (:mod:`granukin.meanfield.model`):
``particles`` (N interacting velocities, eq. angelo1, run by
:func:`granukin.langevin.measure.run`), ``fokker_planck`` (the nonlinear eq. angelo2 in time on
a velocity grid) and ``stationary`` (the self-consistent law angelo5; takes no time, the
[time] table is ignored). The time-dependent methods start from the bath's Gaussian
(variance T_F), run ``burn_in``, then average their observables over ``duration`` every
``sample_every`` (model time).
"""
from __future__ import annotations

from granukin.langevin import measure
from granukin.meanfield import model as M
from granukin.scenes.spec import Budget, Param, ParameterError, SceneError, refuse_beyond_duration

from .scene import Model

TIME = {
    "burn_in": Param(float, 5.0, low=0, doc="time discarded before measuring"),
    "duration": Param(float, 20.0, low=0, low_open=True, doc="measured time"),
    "sample_every": Param(float, 0.1, low=0, low_open=True, doc="time between samples"),
}


def check(p: dict) -> None:
    """Cross-key checks (:func:`granukin.meanfield.model.check`), as scene errors."""
    try:
        M.check(p)
    except ParameterError as err:
        raise SceneError(str(err)) from None


def _run(scene, progress):
    p, t, want = scene.params, scene.time, scene.observe
    if p["method"] == "particles":
        if {"U", "G"} & set(want):
            name = sorted({"U", "G"} & set(want))[0]
            raise SceneError(f"observe.{name}: only with method = 'fokker_planck' or 'stationary' "
                             "(method = 'particles')")
        sim = M.Particles(rng=scene.seed_sequence(), **{k: p[k] for k in M.PARTICLE_KEYS})
        progress.label = "meanfield particles"
        return measure.run(sim, want, duration=t["duration"], burn_in=t["burn_in"],
                           sample_every=t["sample_every"], progress=progress)
    return M.solve_law(want, progress=progress, **t, **{k: p[k] for k in M.GRID_KEYS})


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
    params=M.PARAMS,
    observables=M.OBSERVABLES,
    run=_run,
    time=TIME,
    check=check,
    plan=plan,
)
