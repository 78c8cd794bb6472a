"""Collision forces g(u): antisymmetry, dissipation, the two-regime shape, clear errors."""

import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from granukin.meanfield import forces

SHIPPED = [forces.linear(0.7), forces.two_regime(0.1, 0.0, 0.3), forces.two_regime(0.05, 0.5, 0.2),
           forces.two_regime(1.0, 1.0, 2.0), forces.from_expression("-u**3 - sign(u)*sqrt(Abs(u))")]


@settings(max_examples=200, deadline=None)
@given(u=st.floats(-1e6, 1e6, allow_nan=False))
def test_shipped_forces_are_antisymmetric_and_dissipative(u):
    for f in SHIPPED:
        gu, gm = float(f(u)), float(f(-u))
        assert gu == -gm
        assert gu * u <= 0.0


def test_two_regime_shape_and_continuity():
    tau_c, beta, u_c = 0.05, 0.5, 0.2
    f = forces.two_regime(tau_c, beta, u_c)
    inside = np.linspace(-0.99 * u_c, 0.99 * u_c, 51)
    np.testing.assert_allclose(f(inside), -inside / tau_c, rtol=1e-15, atol=0)
    outside = np.array([u_c, 2 * u_c, 10.0, 1e3])
    np.testing.assert_allclose(f(outside), -(u_c / tau_c) * (outside / u_c) ** beta, rtol=1e-15)
    eps = 1e-12
    assert abs(f(u_c * (1 - eps)) - f(u_c * (1 + eps))) < 1e-9 * u_c / tau_c
    assert f.lipschitz == 1.0 / tau_c
    assert f.pieces.power == beta and f.pieces.amplitude == (u_c / tau_c) / u_c ** beta
    assert forces.two_regime(tau_c, 0.0, u_c).pieces is not None


def test_expressions():
    lin = forces.from_expression("-2*u")
    assert lin.gamma == 2.0 and lin.pieces is not None
    cubic = forces.from_expression(-sympy.Symbol("u") ** 3)
    assert cubic.gamma is None
    np.testing.assert_array_equal(cubic(np.array([1.0, -2.0])), [-1.0, 8.0])
    # sign(u) poly(|u|): the sorted form, g = -sign(u) sum c_k |u|^k
    np.testing.assert_array_equal(forces.from_expression("-u*Abs(u) - 3*u**3").pieces.outer, [0, 0, 1, 3])
    assert forces.from_expression("-sign(u)*sqrt(Abs(u))").pieces is None
    assert forces.from_expression("-u**3").stiffness(2.0) == pytest.approx(12.0, rel=1e-3)
    assert forces.make("linear", gamma=3.0).gamma == 3.0
    assert forces.make("two_regime", tau_c=0.5, beta_prime=0.0, u_c=1.0).lipschitz == 2.0


@pytest.mark.parametrize("g, words", [
    (lambda u: -u ** 2, "antisymmetric"),
    (lambda u: u, "dissipative"),
    (lambda u: -u + 0.5 * np.sin(3 * u), "dissipative"),
    (lambda u: -1.0 / u, "finite"),
])
def test_bad_functions_are_refused(g, words):
    with pytest.raises(ValueError, match=words):
        forces.from_function(g, "bad")


@pytest.mark.parametrize("text, words", [
    ("u", "dissipative"), ("-u**2", "antisymmetric"), ("-u + v", "unknown symbol"),
    ("-u +", "expected a number, a name or .* at position 4"),
])
def test_bad_expressions_are_refused(text, words):
    with pytest.raises(ValueError, match=words):
        forces.from_expression(text)


@pytest.mark.parametrize("call, words", [
    (lambda: forces.two_regime(0.0, 0.0, 1.0), r"tau_c = 0\.0: must be a finite number > 0"),
    (lambda: forces.two_regime(1.0, 1.5, 1.0), r"beta_prime = 1\.5: must be .* in \[0, 1\]"),
    (lambda: forces.two_regime(1.0, 0.0, -1.0), r"u_c = -1\.0"),
    (lambda: forces.linear(-1.0), r"gamma = -1\.0: must be .* >= 0"),
    (lambda: forces.from_function(3.0), "must be callable"),
])
def test_bad_parameters_name_key_value_and_range(call, words):
    with pytest.raises(ValueError, match=words):
        call()


def test_convolve_equals_the_direct_sum():
    rng = np.random.default_rng(3)
    w = rng.random(64)
    f = forces.two_regime(0.1, 0.5, 0.3)
    for shift in (0.0, 0.5):
        direct = np.array([sum(w[n] * f((m - n + shift) * 0.07) for n in range(64)) for m in range(64)])
        np.testing.assert_allclose(f.convolve(w, 0.07, shift), direct, rtol=0, atol=1e-13 * np.abs(direct).max())
