"""Scene adapter of the Bird/DSMC process (``model = "bird"``, paper section III)."""
from __future__ import annotations

from granukin.langevin.bird import PARAMS, Bird, resolved, validate
from granukin.langevin.thermostats import check_bath

from . import particles
from .scene import Model
from .spec import SceneError


def check(params: dict) -> None:
    """Cross-parameter checks (keys prefixed as in a scene)."""
    try:
        validate(**resolved(params))
    except ValueError as err:
        raise SceneError(f"params.{err}") from None
    check_bath(params)


def _run(scene, progress):
    sim = Bird(rng=scene.seed_sequence(), **scene.params)
    scene.warnings.extend(sim.warnings)
    return particles.run(scene, progress, sim)


MODEL = Model(
    name="bird",
    doc="Bird/DSMC process on the d-torus (d = 1, 2, 3) driven by a Langevin bath (section III)",
    params=PARAMS,
    observables=Bird.observables,
    run=_run,
    time=particles.TIME,
    check=check,
    plan=particles.plan("particles", 150.0, 1e7, d=lambda p: p["d"]),
)
