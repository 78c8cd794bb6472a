"""One randomness convention (langevin.rng, NEP 19) for every model: None, an int, a
SeedSequence or a Generator; the same int gives the same numbers through the Python API
and through a scene."""
import numpy as np
import pytest

from granukin import boxes
from granukin.langevin.bird import Bird
from granukin.langevin.params import ParameterError
from granukin.langevin.ring import Ring
from granukin.langevin.rng import generator, seed_sequence
from granukin.meanfield import linear, particles
from granukin.scenes import scene


def test_an_int_is_its_seed_sequence_and_default_rng():
    assert seed_sequence(7).entropy == np.random.SeedSequence(7).entropy
    assert generator(7).random() == np.random.default_rng(7).random()
    g = np.random.default_rng(3)
    assert generator(g) is g
    ss = np.random.SeedSequence(9)
    assert seed_sequence(ss) is ss


def test_a_generator_gives_a_fresh_child_each_time():
    g = np.random.default_rng(3)
    a, b = seed_sequence(g), seed_sequence(g)
    assert a.spawn_key != b.spawn_key


@pytest.mark.parametrize("bad", [-1, 1.5, True, "1", [1]])
def test_anything_else_is_refused_naming_rng(bad):
    with pytest.raises(ParameterError, match=r"rng = .*: must be None, an integer >= 0"):
        seed_sequence(bad)


def test_models_accept_every_form_and_an_int_equals_its_seed_sequence():
    kw = dict(N=20, r=0.7, dt=0.01)
    a, b = Ring(rng=5, **kw), Ring(rng=np.random.SeedSequence(5), **kw)
    np.testing.assert_array_equal(a.v, b.v)
    a.advance(50), b.advance(50)
    np.testing.assert_array_equal(a.v, b.v)
    g = np.random.default_rng(1)
    c, d = Ring(rng=g, **kw), Ring(rng=g, **kw)   # one Generator, two independent models
    assert not np.array_equal(c.v, d.v)
    Ring(rng=None, **kw)
    Bird(d=2, N=20, L=20 ** 0.5, tau=1.0, T_F=1.0, r=0.5, dt=0.01, tau_c=0.5, l=0.8, rng=np.random.default_rng(2))


def test_boxes_same_int_same_numbers_in_python_and_in_a_scene():
    """Seed 5: boxes.simulate(rng=5) and the scene with seed = 5 give the same law bit for bit."""
    res = boxes.simulate("biased", 30, 10, 64_000, rng=5)
    out = scene.run({"model": "boxes", "seed": 5, "params": {"N": 30, "M": 10, "method": "gillespie",
                                                              "hops": 64_000}, "observe": {"density_pdf": True}})
    P = out["observables"]["density_pdf"]["P"]
    np.testing.assert_array_equal(P, res.f_hop[: P.size])


def test_meanfield_particles_take_an_int():
    stepper = particles.Stepper(linear(1.0), 0.01, 1.0, 1.0)
    v = np.random.default_rng(0).standard_normal(100)
    seen = []
    n = particles.simulate(v, stepper, 3, burn_in_steps=10, n_samples=2, every=5, on_sample=seen.append)
    assert n == 2 and np.isfinite(v).all()
