"""Scene adapter of the driven ring (``model = "ring"``, paper section II)."""
from __future__ import annotations

from granukin.langevin.ring import PARAMS, Ring, check

from . import particles
from .scene import Model


def _run(scene, progress):
    sim = Ring(rng=scene.seed_sequence(), **scene.params)
    scene.warnings.extend(sim.warnings)
    return particles.run(scene, progress, sim)


MODEL = Model(
    name="ring",
    doc="N inelastic point rods on a ring driven by a Langevin bath (section II)",
    params=PARAMS,
    observables=Ring.observables,
    run=_run,
    time=particles.TIME,
    check=check,
    plan=particles.plan("rods", 100.0, 5e7),
)
