"""Coarse-graining (eq. poisson), local equilibrium (eq. numerica) and the fits."""
import numpy as np
import pytest
from scipy.stats import nbinom

from granukin import boxes
from granukin.boxes import coarse
from granukin.boxes import local_equilibrium as le


def test_geometric_coarse_grains_to_negative_binomial_then_poisson():
    tv = []
    for R in (10, 100, 1000):
        d = coarse.geometric_to_poisson(3.0, R, 60)
        assert np.abs(d["coarse"] - d["negative_binomial"]).max() < 1e-13
        tv.append(d["tv_poisson"])
    assert 8 < tv[0] / tv[1] < 12 and 8 < tv[1] / tv[2] < 12  # TV ~ 1/R


def test_direct_and_fft_agree():
    P = coarse.geometric(0.05, 3000)
    a = coarse.coarse_grain(P, 77, method="direct")
    b = coarse.coarse_grain(P, 77, method="fft")
    assert np.abs(a - b).max() < 1e-14
    assert np.abs(a - nbinom.pmf(np.arange(3001), 77, 1 / 1.05)).max() < 1e-14


def test_coarse_grain_validates():
    with pytest.raises(ValueError, match="R = -1"):
        coarse.coarse_grain([0.5, 0.5], -1)
    with pytest.raises(ValueError, match="P: must be"):
        coarse.coarse_grain([-0.5, 1.5], 2)


def test_mixture_is_normalised_with_the_mixture_variance():
    f, T = le.inelastic(0.14, 0.5, 500)
    v = np.linspace(-40, 40, 80001)
    for form in ("mixture", "paper"):
        p = le.velocity_pdf(v, f, T, form)
        assert abs(np.trapezoid(p, v) - 1) < 1e-9
        assert abs(np.trapezoid(p * v * v, v) - le.variance(f, T, form)) < 1e-7


def test_constant_temperature_gives_a_gaussian():
    f = boxes.stationary("unbiased", 300, 100).P
    v = np.linspace(-5, 5, 11)
    p = le.velocity_pdf(v, f, np.full(300, 2.0))
    assert np.allclose(p, np.exp(-v ** 2 / 4) / np.sqrt(4 * np.pi), rtol=1e-13)


def test_local_equilibrium_validates():
    with pytest.raises(ValueError, match="T: must give"):
        le.velocity_pdf([0.0], [0.5, 0.5], [1.0, 1.0])
    with pytest.raises(ValueError, match="form"):
        le.velocity_pdf([0.0], [0.5, 0.5], [1.0], form="x")


@pytest.mark.parametrize("model, beta", [("unbiased", 0.0), ("biased", 1.0), ("power", 0.8)])
def test_fit_recovers_exact_laws(model, beta):
    law = boxes.stationary(model, 3000, 1000, beta=beta)
    keep = law.P > 1e-12
    f = boxes.fit(law.m[keep], law.P[keep], model)
    ref = -np.log(law.z) if model == "unbiased" else -np.log((1 - law.P0) * law.z)
    assert abs(f.alpha - ref) < 1e-9 and abs(f.beta - beta) < 1e-9


def test_fit_validates_and_gives_the_model_alpha():
    with pytest.raises(ValueError, match="model = 'x'"):
        boxes.fit([1, 2, 3], [0.5, 0.3, 0.2], "x")
    with pytest.raises(ValueError, match="usable points"):
        boxes.fit([0, 1], [0.5, 0.5], "power")
    law = boxes.stationary("biased", 300, 100)
    f = boxes.fit(law.m[law.P > 1e-12], law.P[law.P > 1e-12], "biased", N=300, M=100)
    assert abs(f.alpha_model - f.alpha) < 1e-9 and abs(f.lam - 3) < 1e-8  # the tail below 1e-12 was cut
