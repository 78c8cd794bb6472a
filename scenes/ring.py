"""Scene adapter of the driven ring (``model = "ring"``, paper section II)."""
from __future__ import annotations

from granukin.langevin.ring import PARAMS, Ring, check

from . import particles, spatial
from .scene import Model


def _run(scene, progress):
    sim = Ring(rng=scene.seed_sequence(), **scene.params)
    scene.warnings.extend(sim.warnings)
    return particles.run(scene, progress, sim, extra=spatial.extra(per_collision=2))


MODEL = Model(
    name="ring",
    doc="N inelastic point rods on a ring driven by a Langevin bath (section II)",
    params=PARAMS,
    observables={**particles.OBSERVABLES, **spatial.SPATIAL_OBSERVABLES},
    run=_run,
    time=particles.TIME,
    check=check,
    plan=particles.plan("rods", 100.0, 5e7),
)
