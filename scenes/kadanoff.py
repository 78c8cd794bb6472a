"""Scene adapter of the Du-Li-Kadanoff wall model (``model = "kadanoff"``, Fig. 1)."""
from __future__ import annotations

from granukin.langevin.kadanoff import PARAMS, Kadanoff

from . import particles
from .scene import Model


def _run(scene, progress):
    sim = Kadanoff(rng=scene.seed_sequence(), **scene.params)
    return particles.run(scene, progress, sim)


MODEL = Model(
    name="kadanoff",
    doc="N inelastic rods between a thermal and a reflecting wall, event driven (Du, Li, Kadanoff)",
    params=PARAMS,
    observables=Kadanoff.observables,
    run=_run,
    time=particles.TIME,
    plan=particles.plan("rods", 100.0, None),
)
