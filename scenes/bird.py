"""Scene adapter of the Bird/DSMC process (``model = "bird"``, paper section III)."""
from __future__ import annotations

from langevin.bird import Bird, validate
from langevin.thermostats import THERMOSTATS

from . import particles, spatial
from .scene import Model
from .spec import Param, SceneError

PARAMS = {
    "d": Param(int, 2, choices=(1, 2, 3), doc="dimension of the torus"),
    "N": Param(int, low=2, doc="number of particles"),
    "L": Param(float, None, low=0, low_open=True, doc="side of the torus (default N^(1/d): density 1)"),
    "tau": Param(float, 1.0, low=0, low_open=True, infinite=True, doc="bath relaxation time (inf: no bath)"),
    "T_F": Param(float, 1.0, low=0, low_open=True, doc="bath temperature"),
    "r": Param(float, low=0, high=1, doc="restitution coefficient"),
    "dt": Param(float, low=0, low_open=True, doc="time step"),
    "tau_c": Param(float, 0.5, low=0, low_open=True,
                   doc="imposed collision time, p = dt/tau_c per step (paper, maxwell); >= dt"),
    "l": Param(float, low=0, low_open=True,
               doc="collision range (paper, maxwell); DSMC cell side (hard_sphere)"),
    "kernel": Param(str, "paper", choices=("paper", "hard_sphere", "maxwell"),
                    doc="collision kernel: paper's rule, inelastic hard spheres (DSMC), inelastic Maxwell"),
    "sigma": Param(float, 1.0, low=0, low_open=True,
                   doc="diameter (hard_sphere: collision frequency n sigma_T <|g|>)"),
    "thermostat": Param(str, "langevin", choices=THERMOSTATS[:4], doc="driving"),
    "T0": Param(float, None, low=0, doc="initial temperature (default T_F)"),
}

# tc_fraction belongs to the ring's TC model, which the Bird process has no use for
OBSERVABLES = {**{k: v for k, v in particles.OBSERVABLES.items() if k != "tc_fraction"},
               **spatial.SPATIAL_OBSERVABLES}


def _resolved(params: dict) -> dict:
    p = dict(params)
    if p["L"] is None:
        p["L"] = float(p["N"]) ** (1.0 / p["d"])
    return p


def check(params: dict) -> None:
    """Cross-parameter checks (keys prefixed as in a scene)."""
    try:
        validate(**_resolved(params))
    except ValueError as err:
        raise SceneError(f"params.{err}") from None
    if params["thermostat"] == "none" and params["T0"] == 0.0:
        raise SceneError("params.T0 = 0.0: with thermostat = 'none' the gas would stay at rest; "
                         "T0 must be > 0")


def _run(scene, progress):
    sim = Bird(rng=scene.seed_sequence(), **_resolved(scene.params))
    return particles.run(scene, progress, sim, extra=spatial.extra(per_collision=1))


MODEL = Model(
    name="bird",
    doc="Bird/DSMC process on the d-torus (d = 1, 2, 3) driven by a Langevin bath (section III)",
    params=PARAMS,
    observables=OBSERVABLES,
    run=_run,
    time=particles.TIME,
    check=check,
    plan=particles.plan("particles", 150.0, 1e7, d=lambda p: p["d"]),
)
