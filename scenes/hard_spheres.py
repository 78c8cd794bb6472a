"""Scene adapter of the event-driven inelastic hard disks and spheres (``model =
"hard_spheres"``; :mod:`granukin.langevin.hard_spheres`)."""
from __future__ import annotations

from granukin.langevin.hard_spheres import PARAMS, HardSpheres, check, enskog_frequency, resolved

from . import particles
from .scene import Model
from .spec import Budget

#: state and kernel arrays per particle (tracemalloc: 184 bytes in 2D, 217 in 3D), rounded up
BYTES_PER_PARTICLE = 250.0
#: one core, measured with benchmarks/hard_spheres_speed.py (2 shared cores, loaded):
#: predictions of a whole step (particle-steps per second) and collisions per second
STEP_RATE = {2: 1.0e6, 3: 3.5e5}
COLLISION_RATE = {2: 2.0e5, 3: 7.0e4}


def plan(params: dict, time: dict, observe: dict) -> Budget:
    """The particle models' checks and memory (:func:`granukin.scenes.particles.plan`), and a
    run time from the per-step predictions (N particle-steps a step) and the collisions,
    N omega_E(T)/2 per unit time at T = max(T_F, T0) (Enskog's frequency: an upper bound
    of a gas the bath drives while r < 1 cools it below T_F)."""
    base = particles.plan("particles", BYTES_PER_PARTICLE, None, d=lambda p: p["d"])(params, time, observe)
    p = resolved(params)
    d, N = p["d"], p["N"]
    T = max(p["T_F"], p["T0"] if p["T0"] is not None else p["T_F"])
    span = time["burn_in"] + time["duration"]
    steps = N * span / p["dt"]
    collisions = 0.5 * N * enskog_frequency(d, N, p["L"], p["sigma"], T) * span
    seconds = steps / STEP_RATE[d] + collisions / COLLISION_RATE[d]
    return Budget(base.memory, seconds, base.basis,
                  f"{steps:.3g} particle-steps at ~{STEP_RATE[d]:.2g}/s and ~{collisions:.3g} collisions "
                  f"(Enskog, T = {T:g}) at ~{COLLISION_RATE[d]:.2g}/s")


def _run(scene, progress):
    sim = HardSpheres(rng=scene.seed_sequence(), **scene.params)
    scene.warnings.extend(sim.warnings)
    return particles.run(scene, progress, sim)


MODEL = Model(
    name="hard_spheres",
    doc="event-driven inelastic hard disks (d = 2) or spheres (d = 3) in a periodic box driven "
        "by a Langevin bath",
    params=PARAMS,
    observables=HardSpheres.observables,
    run=_run,
    time=particles.TIME,
    check=check,
    plan=plan,
)
