"""Thermostats: exact identities to round-off, and the exact free-particle laws.

Free particles (ring with collisions = false) move by the exact joint (x, v) Gaussian
transition, so for a stationary start (T0 = T_F):
    <(x(t) - x(0))^2> = 2 T_F tau (t - tau (1 - exp(-t/tau)))   (D = T_F tau, not T_F tau/2)
    <v(0) v(t)>       = T_F exp(-t/tau)
for any dt, dt >> tau included. Displacements of different particles are independent, so the
standard error of the particle average is the sample standard deviation / sqrt(N).
"""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granukin.langevin import Ring
from granukin.langevin.thermostats import apply, coefficients, ou_free_flight


@given(h=st.floats(1e-8, 1e3), tau=st.floats(1e-4, 1e4), T_F=st.floats(1e-3, 1e3))
def test_ou_map_keeps_the_bath_law_and_composes(h, tau, T_F):
    a, s, _ = coefficients("langevin", h, tau, T_F)
    assert a * a * T_F + s * s == pytest.approx(T_F, rel=1e-12)
    a2, s2, _ = coefficients("langevin", h / 2, tau, T_F)
    # two half steps are one full step: a = a2^2, s^2 = a2^2 s2^2 + s2^2
    assert a2 * a2 == pytest.approx(a, rel=1e-12, abs=1e-300)
    assert a2 * a2 * s2 * s2 + s2 * s2 == pytest.approx(s * s, rel=1e-10)


def test_free_flight_covariance_closed_form_and_series_branch():
    for h, tau in [(0.5, 1.0), (10.0, 0.1), (1e-3, 1.0), (2e-3, 2.0)]:
        a, b, L = ou_free_flight(h, tau, 1.3)
        C = L @ L.T
        e = math.exp(-h / tau)
        assert C[1, 1] == pytest.approx(1.3 * (1 - e * e), rel=1e-12)
        assert C[1, 0] == pytest.approx(1.3 * tau * (1 - e) ** 2, rel=1e-12)
        var_x = 2 * 1.3 * tau * (h - 2 * tau * (1 - e) + tau * (1 - e * e) / 2)
        assert C[0, 0] == pytest.approx(var_x, rel=1e-6)
        assert b == pytest.approx(tau * (1 - e), rel=1e-12)
    # the series used below h/tau = 1e-3 joins the closed form
    lo = ou_free_flight(0.999999e-3, 1.0, 1.0)[2]
    hi = ou_free_flight(1.000001e-3, 1.0, 1.0)[2]
    assert lo[0, 0] == pytest.approx(hi[0, 0], rel=1e-4)


def test_apply_returns_injected_energy_and_removes_com():
    rng = np.random.default_rng(3)
    v = rng.standard_normal((50, 2))
    e0 = 0.5 * np.sum(v * v)
    inj = apply(v, 0.9, 0.3, True, rng)
    assert np.allclose(v.mean(axis=0), 0.0, atol=1e-14)
    assert inj == pytest.approx(0.5 * np.sum(v * v) - e0, abs=1e-12)


@pytest.mark.parametrize("tau,dt", [(1.0, 0.05), (0.05, 0.5)])
def test_free_particles_exact_msd_and_vacf(tau, dt):
    """Seed 11, N = 20000 independent particles; 4 standard errors."""
    N, T_F = 20000, 1.0
    sim = Ring(N=N, L=float(N), tau=tau, T_F=T_F, r=0.5, dt=dt, collisions=False, rng=11)
    x0, v0 = sim.x.copy(), sim.v.copy()
    for more in (1, 3, 36):             # observed at t = 1, 4 and 40 steps
        sim.advance(more)
        t = sim.t
        dx2 = (sim.x - x0) ** 2
        exact = 2 * T_F * tau * (t - tau * (1 - math.exp(-t / tau)))
        assert abs(dx2.mean() - exact) < 4 * dx2.std() / math.sqrt(N)
        vv = v0 * sim.v
        assert abs(vv.mean() - T_F * math.exp(-t / tau)) < 4 * vv.std() / math.sqrt(N) + 1e-12
    assert sim.t == pytest.approx(40 * dt)


def test_white_noise_free_particles_exact():
    """White noise, velocity diffusion T_F/tau = 0.5: <dx^2> = v0^2 t^2 + 2 D t^3 / 3 averaged.
    Seed 5, N = 20000, 4 standard errors."""
    N = 20000
    sim = Ring(N=N, tau=2.0, T_F=1.0, r=1.0, dt=0.1, thermostat="white_noise", collisions=False, rng=5)
    x0, v0 = sim.x.copy(), sim.v.copy()
    sim.advance(10)
    t, D = sim.t, 0.5
    dev = (sim.x - x0 - v0 * t) ** 2
    assert abs(dev.mean() - 2 * D * t ** 3 / 3) < 4 * dev.std() / math.sqrt(N)
    dv = (sim.v - v0) ** 2
    assert abs(dv.mean() - 2 * D * t) < 4 * dv.std() / math.sqrt(N)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_no_bath_free_flight_is_ballistic(seed):
    sim = Ring(N=5, r=1.0, dt=0.3, thermostat="none", collisions=False, rng=seed)
    x0, v0 = sim.x.copy(), sim.v.copy()
    sim.advance(7)
    assert np.array_equal(sim.v, v0)
    assert np.allclose(sim.x, x0 + 7 * 0.3 * v0, rtol=1e-12, atol=1e-12)
