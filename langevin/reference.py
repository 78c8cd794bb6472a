"""Plain numpy reference versions of the hot kernels: obviously correct, slow.

Each advances the same state with the same random numbers as the fast kernel, by the
simplest algorithm: the ring moves all particles to the next collision found by scanning
every pair (O(N) per collision). The tests check the kernels against them to round-off; the
benchmarks use them as the plain-numpy baseline.
"""
from __future__ import annotations

import numpy as np

from granukin.langevin.thermostats import coefficients


def ring_stream(x, v, L, h, r):
    """Ballistic motion over h with every collision found by a scan of all pairs."""
    N = x.size
    t = 0.0
    lost = 0.0
    n = 0
    while True:
        nxt = np.roll(np.arange(N), -1)
        gap = x[nxt] - x
        gap[-1] += L
        w = v - v[nxt]
        with np.errstate(divide="ignore", invalid="ignore"):
            tm = np.where(w > 0, np.maximum(gap, 0.0) / w, np.inf)
        k = int(np.argmin(tm))
        if t + tm[k] >= h:
            x += v * (h - t)
            return lost, n
        x += v * tm[k]
        t += tm[k]
        i, j = k, (k + 1) % N
        g = v[i] - v[j]
        v[i], v[j] = v[i] - 0.5 * (1 + r) * g, v[j] + 0.5 * (1 + r) * g
        lost += 0.25 * (1 - r * r) * g * g
        n += 1


def ring_steps(x, v, L, r, dt, n, tau, T_F, thermostat, rng):
    """n Strang steps of the ring: half kick, (stream, full kick) x (n-1), stream, half kick.
    Returns ``(injected, dissipated, collisions)``."""
    a_h, s_h, com = coefficients(thermostat, dt / 2, tau, T_F)
    a_f, s_f, _ = coefficients(thermostat, dt, tau, T_F)

    def kick(a, s):
        e0 = 0.5 * v @ v
        v[:] = a * v + (s * rng.standard_normal(v.size) if s else 0.0)
        if com:
            v[:] -= v.mean()
        return 0.5 * v @ v - e0

    injected = kick(a_h, s_h)
    lost = 0.0
    ncoll = 0
    for step in range(n):
        dl, dn = ring_stream(x, v, L, dt, r)
        lost += dl
        ncoll += dn
        injected += kick(a_h, s_h) if step == n - 1 else kick(a_f, s_f)
    return injected, lost, ncoll
