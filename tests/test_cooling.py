"""Free cooling (thermostat = "none"): the initial cooling rate is exact.

At t = 0 the rods are independent and uniform with Maxwellian velocities (temperature T0),
so neighbour gaps are (for large N) exponential with rate rho = N/L and relative velocities
g are N(0, 2 T0). Over a time delta, a pair meets once if g > 0 and gap < g delta (a second
meeting costs O(delta^2)), losing (1 - r^2) g^2 / 4. Per rod:
    <dissipated> = (1 - r^2)/4 E[g^2 (1 - exp(-rho g delta)); g > 0]
                -> (1 - r^2) rho T0^{3/2} delta / sqrt(pi)   as delta -> 0,
the rate that gives Haff's law T(t) = T0 / (1 + t/t0)^2, t0 = sqrt(pi) / (rho (1 - r^2) sqrt(T0)).
"""
import math

import numpy as np
from scipy import integrate

from granukin.langevin import Ring


def expected_loss_per_rod(r, rho, T0, delta):
    var = 2 * T0
    f = lambda g: g * g * -math.expm1(-rho * g * delta) * math.exp(-g * g / (2 * var)) / math.sqrt(2 * math.pi * var)
    return 0.25 * (1 - r * r) * integrate.quad(f, 0, np.inf, epsabs=1e-14)[0]


def test_initial_cooling_rate_is_the_exact_two_body_rate():
    """r = 0.9, rho = 1, T0 = 2, delta = 0.01 (one collision per rod every ~0.6): 12 replicas
    of N = 10^5 (seeds 0..11); mean within 4 standard errors of the replicas. The O(delta^2)
    correction (second meetings, three-body) is below 1e-3 relative here."""
    r, T0, delta, N = 0.9, 2.0, 0.01, 100_000
    losses = []
    for seed in range(12):
        sim = Ring(N=N, r=r, dt=delta / 5, thermostat="none", T0=T0, rng=seed)
        losses.append(sim.advance(5).dissipated / N)
    expected = expected_loss_per_rod(r, 1.0, T0, delta)
    assert abs(np.mean(losses) - expected) < 4 * np.std(losses, ddof=1) / math.sqrt(len(losses))
    # and it is the Haff rate to first order in delta
    haff = (1 - r * r) * T0 ** 1.5 * delta / math.sqrt(math.pi)
    assert abs(expected - haff) / haff < 0.02


def test_cooling_conserves_momentum_and_only_loses_energy():
    sim = Ring(N=2000, r=0.8, dt=0.01, thermostat="none", rng=3)
    e = [sim.kinetic_energy()]
    for _ in range(20):
        c = sim.advance(50)
        assert c.injected == 0.0
        e.append(sim.kinetic_energy())
    assert np.all(np.diff(e) <= 0)
    assert abs(sim.v.sum()) < 1e-9
