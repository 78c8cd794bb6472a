"""What the particle-model scenes (ring, kadanoff, bird) share: the [time] table, the
time-series observables, and the run that builds only the observers a scene asks for."""
from __future__ import annotations

from granukin.langevin import observables as O
from granukin.langevin.driver import chunk_steps, simulate

from .spec import Budget, Param, SceneError, refuse_beyond_duration

TIME = {
    "burn_in": Param(float, 0.0, low=0, doc="time discarded before measuring"),
    "duration": Param(float, low=0, low_open=True, doc="measured time"),
    "sample_every": Param(float, None, low=0, low_open=True,
                          doc="time between samples of the state (default: duration/2000, at least one step)"),
}

_PARTICLES = Param(int, None, low=2, doc="particles tracked, evenly spaced in label (default min(N, 1000); at most N)")
TRACKED = 1000

OBSERVABLES = {
    "T_g": {},
    "W": {},
    "injected_power": {},
    "collision_rate": {},
    "tc_fraction": {},
    "velocity_pdf": {"bins": Param(int, 101, low=3, doc="histogram bins"),
                     "v_max": Param(float, 6.0, low=0, low_open=True, doc="histogram range +-v_max u"),
                     "unit": Param(float, None, low=0, low_open=True,
                                   doc="u (default: the rms velocity at the first sample); fix it to "
                                       "compare histograms of different runs bin by bin")},
    "density_profile": {"bins": Param(int, 50, low=1, doc="bins along the system"),
                        "snapshots": Param(int, 4, low=1, doc="snapshots spread over the run")},
    "msd": {"particles": _PARTICLES,
            "max_lag": Param(float, 0.25, low=0, high=1, low_open=True, doc="largest lag, fraction of the run")},
    "D": {"particles": _PARTICLES,
          "max_lag": Param(float, 0.25, low=0, high=1, low_open=True, doc="largest lag, fraction of the run"),
          "fit_from": Param(float, 0.5, low=0, high=1, high_open=True, doc="slope fitted on lags from this fraction of max_lag")},
    "vacf": {"particles": _PARTICLES,
             "max_lag": Param(float, 0.1, low=0, high=1, low_open=True, doc="largest lag, fraction of the run")},
    "energy_series": {},
}


def sample_every(time: dict, dt: float | None) -> float:
    """The sampling interval: as given, else duration/2000 (at least one step)."""
    given = time["sample_every"]
    every = given if given is not None else time["duration"] / 2000
    return every if dt is None else max(every, dt)


def plan(unit: str, bytes_per_particle: float, steps_per_second: float | None, d=lambda p: 1):
    """A ``plan(params, time, observe)`` for a particle model (see :class:`granukin.scenes.scene.Model`):
    refuses a time step or a sampling interval longer than the run and a tracked subset larger
    than N; estimates memory from ``bytes_per_particle`` (state and kernels, measured with
    tracemalloc, rounded up) plus the recorded trajectories, and the run time from
    ``steps_per_second`` particle-steps per second (None: event driven, no estimate)."""
    def check(params, time, observe):
        N, dt, duration = params["N"], params.get("dt"), time["duration"]
        every = sample_every(time, dt)
        refuse_beyond_duration(duration, (("params.dt", dt), ("time.sample_every", every)))
        tracked = 0
        for name in ("msd", "D", "vacf"):
            if name in observe:
                n = observe[name]["particles"]
                if n is not None and n > N:
                    raise SceneError(f"observe.{name}.particles = {n}: must be <= params.N = {N}")
                tracked = max(tracked, min(N, TRACKED) if n is None else n)
        samples = duration / every
        memory = N * bytes_per_particle + tracked * samples * 16.0 * d(params)
        basis = f"params.N = {N} {unit} at ~{bytes_per_particle:g} bytes each"
        if tracked:
            basis += f", {tracked} tracked over {samples:.3g} samples"
        if not (steps_per_second and dt is not None):
            return Budget(memory, 0.0, basis)
        steps = N * (time["burn_in"] + duration) / dt
        return Budget(memory, steps / steps_per_second, basis,
                      f"{steps:.3g} particle-steps at ~{steps_per_second:.2g}/s")
    return check


def run(scene, progress, sim, extra=None):
    """Run ``sim`` for the scene's [time] table and return the observables asked for.

    ``extra(observe, sim, n_chunks) -> {name: Observer}`` adds model-specific observers
    (e.g. the spatial ones); an observer's ``result()`` gives its observable.
    """
    obs = scene.observe
    every = sample_every(scene.time, sim.dt)
    if sim.dt is None:          # event driven: a 'step' is one sampling interval
        sim.dt = every
    n_steps = chunk_steps(sim, every)          # the run loop makes chunks of this many steps
    n_chunks = max(1, int(round(scene.time["duration"] / (n_steps * sim.dt))))
    series = {"T_g": O.granular_temperature, "W": O.dissipated_power,
              "injected_power": O.injected_power, "collision_rate": O.collision_rate, "tc_fraction": O.tc_fraction}
    observers = {name: make() for name, make in series.items() if name in obs}
    if "velocity_pdf" in obs:
        o = obs["velocity_pdf"]
        observers["velocity_pdf"] = O.VelocityPdf(o["bins"], o["v_max"], o["unit"])
    if "density_profile" in obs:
        o = obs["density_profile"]
        observers["density_profile"] = O.DensityProfile(sim.L, o["bins"], o["snapshots"], n_chunks)
    traj = [obs[k] for k in ("msd", "D", "vacf") if k in obs]
    if traj:
        observers["_trajectories"] = O.Trajectories(
            sim.N, max(min(sim.N, TRACKED) if t["particles"] is None else t["particles"] for t in traj),
            want_x="msd" in obs or "D" in obs, want_v="vacf" in obs)
    if "energy_series" in obs:
        observers["energy_series"] = O.EnergySeries()
    if extra is not None:
        observers.update(extra(obs, sim, n_chunks))

    def results():
        out = {}
        for name, observer in observers.items():
            if name != "_trajectories":
                out[name] = observer.result()
        tr = observers.get("_trajectories")
        if tr is not None and len(tr.ts) > 2:
            if "msd" in obs:
                out["msd"] = tr.msd(obs["msd"]["max_lag"])
            if "D" in obs:
                out["D"] = tr.diffusion(obs["D"]["max_lag"], obs["D"]["fit_from"])
            if "vacf" in obs:
                out["vacf"] = tr.vacf(obs["vacf"]["max_lag"])
        return out

    progress.label = scene.model
    return simulate(sim, observers.values(), burn_in=scene.time["burn_in"],
                    duration=scene.time["duration"], sample_every=every,
                    progress=progress, results=results)
