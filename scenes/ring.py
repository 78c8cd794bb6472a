"""Scene adapter of the driven ring (``model = "ring"``, paper section II)."""
from __future__ import annotations

from langevin.ring import PARAMS, Ring, check
from langevin.spatial import make_spatial_observers, tau_c_measured

from . import particles
from .scene import Model
from .spatial import SPATIAL_OBSERVABLES


def _extra(observe, sim, n_chunks):
    out = make_spatial_observers(observe, sim, n_chunks)
    if "tau_c_measured" in observe:
        out["tau_c_measured"] = tau_c_measured(per_collision=2)   # the ring's mean free time 1/chi
    return out


def _run(scene, progress):
    sim = Ring(seed=scene.seed_sequence(), **scene.params)
    scene.warnings.extend(sim.warnings)
    return particles.run(scene, progress, sim, extra=_extra)


MODEL = Model(
    name="ring",
    doc="N inelastic point rods on a ring driven by a Langevin bath (section II)",
    params=PARAMS,
    observables={**particles.OBSERVABLES, "tau_c_measured": {}, **SPATIAL_OBSERVABLES},
    run=_run,
    time=particles.TIME,
    check=check,
)
