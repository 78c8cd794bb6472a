"""The scenes in examples/: each one validates, and runs to status "ok" at a reduced size
with the observables it asks for present and finite, and with a known value where there is
one. Also: scenes.glossary covers exactly the observables of the registered models, and the
kadanoff collapse message names only keys the kadanoff model has."""
import math
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

from granukin.langevin import InelasticCollapse
from granukin.scenes import glossary, scene, sweep

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _read(name):
    with open(EXAMPLES / name, "rb") as f:
        return tomllib.load(f)


def _is_sweep(path):
    return "axes" in _read(path.name)


SCENE_FILES = sorted(p.name for p in EXAMPLES.glob("*.toml") if not _is_sweep(p))
SWEEP_FILES = sorted(p.name for p in EXAMPLES.glob("*.toml") if _is_sweep(p))


def test_every_example_is_a_scene_or_a_sweep_and_the_new_ones_are_there():
    assert {"bird.toml", "boxes.toml", "meanfield.toml"} <= set(SCENE_FILES)
    assert SWEEP_FILES


@pytest.mark.parametrize("name", SCENE_FILES)
def test_example_scene_loads(name):
    loaded = scene.load(EXAMPLES / name)
    assert loaded.observe


@pytest.mark.parametrize("name", SWEEP_FILES)
def test_example_sweep_validates(name):
    sw = sweep.load(EXAMPLES / name)
    sw.validate()
    assert len(sw) > 1


# the reduced size of each example: {section: {key: value}} laid over the file's tables
SMALL = {
    "hard_spheres.toml": {"params": {"N": 300, "L": 48.5}, "time": {"burn_in": 20.0, "duration": 40.0},
                          "observe": {"correlation_integral": {"R_min": 1.0, "R_max": 10.0, "fit_min": 3.0}}},
    "ring_homogeneous.toml": {"time": {"burn_in": 2.0, "duration": 20.0}},
    "free_particles.toml": {"params": {"N": 2000},   # msd, D, vacf track 2000
                            "observe": {"T_g": True}},
    "cooling.toml": {"params": {"N": 2000}, "time": {"duration": 100.0}},
    "kadanoff.toml": {"time": {"burn_in": 2.0, "duration": 20.0}},
    "bird.toml": {"params": {"N": 300}, "time": {"burn_in": 200.0, "duration": 100.0}},
    "boxes.toml": {"params": {"hops": 2_000_000}},
    "meanfield.toml": {"params": {"N": 5000}, "time": {"burn_in": 1.0, "duration": 0.3}},
}


def _small(name):
    source = _read(name)
    for section, keys in SMALL[name].items():
        source.setdefault(section, {}).update(keys)
    return source


def _all_finite(obs):
    """A scalar's value, or every number of a curve, is finite (but a fitted curve, "fit",
    which is NaN outside its range)."""
    if "value" in obs:
        return math.isfinite(obs["value"])
    numbers = [np.asarray(v, dtype=float) for k, v in obs.items() if k != "fit"
               and isinstance(v, (list, np.ndarray)) and np.asarray(v).dtype.kind in "fiu"]
    return bool(numbers) and all(np.all(np.isfinite(a)) for a in numbers)


def _within(obs, expected, n_se=4.0, slack=0.0):
    return abs(obs["value"] - expected) <= n_se * obs["stderr"] + slack


def test_every_example_has_a_reduced_size():
    assert set(SMALL) == set(SCENE_FILES)


@pytest.mark.parametrize("name", SCENE_FILES)
def test_example_runs_small(name):
    source = _small(name)
    result = scene.run(source)
    assert result["status"] == "ok"
    o = result["observables"]
    assert set(o) == set(source["observe"])
    for key, obs in o.items():
        if key != "tails":       # tails is a table of fits, checked below
            assert _all_finite(obs), key
    p = result["scene"]["params"]
    if "W" in o and "injected_power" in o:
        # stationary energy balance: dissipated = injected, both measured
        se = math.hypot(o["W"]["stderr"], o["injected_power"]["stderr"])
        assert abs(o["W"]["value"] - o["injected_power"]["value"]) <= 4 * se
    if name == "ring_homogeneous.toml":
        # the scheme's energy identity W = (T_F - T_g) sinh(dt/tau)/dt, solved for T_g
        k = p["dt"] / math.sinh(p["dt"] / p["tau"])
        se = math.hypot(o["T_g"]["stderr"], k * o["W"]["stderr"])
        assert abs(o["T_g"]["value"] - (p["T_F"] - k * o["W"]["value"])) <= 4 * se
    elif name == "free_particles.toml":
        # no collisions: T_g = T_F and D = T_F tau exactly
        assert _within(o["T_g"], 1.0)
        assert _within(o["D"], p["T_F"] * p["tau"], slack=0.02)
    elif name == "cooling.toml":
        # Haff's law T0/(1 + t/t0)^2, t0 = sqrt(pi)/(rho (1 - r^2) sqrt(T0)), within 10 %
        t, T = np.asarray(o["energy_series"]["t"]), np.asarray(o["energy_series"]["T"])
        t0 = math.sqrt(math.pi) / ((1 - p["r"] ** 2) * math.sqrt(p["T0"]))
        assert np.all(np.abs(T / (p["T0"] / (1 + t / t0) ** 2) - 1) < 0.1)
    elif name in ("kadanoff.toml", "bird.toml"):
        assert o["T_g"]["value"] < 1.0 - 4 * o["T_g"]["stderr"]      # inelastic: below T_F
    if name == "bird.toml":
        assert o["a2"]["value"] > 4 * o["a2"]["stderr"]              # fat tails
        assert 1.0 < o["correlation_integral"]["d2"] < 2.0           # clusters in 2D
        assert o["tau_c_measured"]["value"] > p["tau_c"]
    elif name == "boxes.toml":
        exact = scene.run({"model": "boxes", "params": {**p, "method": "exact"},
                           "observe": {"alpha": True, "P0": True}})["observables"]
        # the Gillespie run has M = 100 boxes, the exact law M -> infinity: O(1/M) apart
        assert _within(o["alpha"], exact["alpha"]["value"], slack=0.003)
        assert _within(o["P0"], exact["P0"]["value"], slack=0.003)
        assert np.sum(o["density_pdf"]["P"]) == pytest.approx(1.0, abs=1e-9)
    elif name == "meanfield.toml":
        exact = scene.run({"model": "meanfield", "params": {**p, "method": "stationary"},
                           "observe": {"T_g": True}})["observables"]
        # particles against the self-consistent law, the O(dt^2) step bias (0.3 %) allowed
        assert _within(o["T_g"], exact["T_g"]["value"], slack=0.01 * exact["T_g"]["value"])
        assert {"gaussian", "exp_3/2", "exp", "free"} <= set(o["tails"])


def test_glossary_names_every_observable_and_no_other():
    offered = set()
    for name in scene.REGISTRY:
        offered |= set(scene.model(name).observables)
    assert sorted(offered - set(glossary.OBSERVABLES)) == []
    assert sorted(set(glossary.OBSERVABLES) - offered) == []
    for key, line in glossary.OBSERVABLES.items():
        assert line and "\n" not in line and "(" in line, key


def test_kadanoff_collapse_names_kadanoff_keys():
    """N (1 - r) = 14 >> 1 and a bound of 5 short inter-collision times: a collapse at once."""
    with pytest.raises(InelasticCollapse) as info:
        scene.run({"model": "kadanoff", "seed": 1,
                   "params": {"N": 20, "L": 1.0, "r": 0.3, "max_particle_collisions": 5,
                              "collapse_dt": 1e-3},
                   "time": {"duration": 5.0}, "observe": {"T_g": True}})
    text = str(info.value)
    keys = set(scene.model("kadanoff").params)
    named = set(re.findall(r"\b\w*dt\b", text))
    assert named and named <= keys, named        # collapse_dt, never the ring's dt
    assert "params.tc" in text and "params.max_particle_collisions" in text
    assert info.value.result["status"] == "failed"
    # the ring's advice is unchanged
    assert "shorten dt" in str(InelasticCollapse(1.0, [0, 1], 10, "a bound"))
