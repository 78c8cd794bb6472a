"""Collision rules (numba functions on scalars and arrays).

1D (paper section II): v_i' = (1-r)/2 v_i + (1+r)/2 v_j, v_j' = (1+r)/2 v_i + (1-r)/2 v_j.
Momentum is conserved, the relative velocity is reversed and scaled by r, and the kinetic
energy lost is (1 - r^2)(v_i - v_j)^2 / 4.

d dimensions (the Bird process, section III), on rows i, j of an (N, d) velocity array:
:func:`collide_paper` (centre of mass kept, v_i' - v_j' = r |g| e, e uniform; loss
(1 - r^2)|g|^2/4) and :func:`collide_along` (inelastic hard spheres and Maxwell molecules:
the component of g along s reversed and scaled by r; loss (1 - r^2)(g.s)^2/4), with the
directions :func:`random_direction` (uniform) and :func:`impact_direction` (hard-sphere
contact, density proportional to g^.s).
"""
from __future__ import annotations

import math

from numba import njit

from ._counter_rng import normal, uniform


@njit(cache=True, inline="always")
def collide_1d(vi, vj, r):
    """Post-collision velocities and the energy lost, ``(vi', vj', loss)``."""
    g = vi - vj
    h = 0.5 * (1.0 + r) * g
    return vi - h, vj + h, 0.25 * (1.0 - r * r) * g * g


# --- d dimensions (paper section III and the kinetic-theory kernels) -------------------
# Velocities are rows of an (N, d) array, changed in place; each rule returns the kinetic
# energy lost. ``e`` is a scratch vector of length d for the random direction.


@njit(cache=True)
def random_direction(rng, e):
    """Fill ``e`` with a unit vector uniform on the sphere S^{d-1} (normalised normals)."""
    while True:
        n2 = 0.0
        for k in range(e.size):
            e[k] = normal(rng)
            n2 += e[k] * e[k]
        if n2 > 0.0:
            break
    n = n2 ** 0.5
    for k in range(e.size):
        e[k] /= n


@njit(cache=True, inline="always")
def collide_paper(v, i, j, r, rng, e):
    """The paper's rule (section III): centre of mass kept, v_i' - v_j' = r |g| e with e
    uniform on the sphere, g = v_i - v_j; in d = 1 the rule of section II
    (:func:`collide_1d`). Energy lost: (1 - r^2) |g|^2 / 4."""
    d = v.shape[1]
    if d == 1:
        vi, vj, loss = collide_1d(v[i, 0], v[j, 0], r)
        v[i, 0] = vi
        v[j, 0] = vj
        return loss
    random_direction(rng, e)
    g2 = 0.0
    for k in range(d):
        g = v[i, k] - v[j, k]
        g2 += g * g
    h = 0.5 * r * g2 ** 0.5
    for k in range(d):
        V = 0.5 * (v[i, k] + v[j, k])
        v[i, k] = V + h * e[k]
        v[j, k] = V - h * e[k]
    return 0.25 * (1.0 - r * r) * g2


@njit(cache=True, inline="always")
def collide_along(v, i, j, r, s):
    """Inelastic hard-sphere map along the unit vector s:
    v_i' = v_i - (1+r)/2 (g.s) s, v_j' = v_j + (1+r)/2 (g.s) s. The normal component of g
    is reversed and scaled by r; energy lost: (1 - r^2) (g.s)^2 / 4."""
    gs = 0.0
    for k in range(v.shape[1]):
        gs += (v[i, k] - v[j, k]) * s[k]
    h = 0.5 * (1.0 + r) * gs
    for k in range(v.shape[1]):
        v[i, k] -= h * s[k]
        v[j, k] += h * s[k]
    return 0.25 * (1.0 - r * r) * gs * gs


@njit(cache=True)
def impact_direction(v, i, j, rng, s):
    """Fill ``s`` with the hard-sphere contact direction of the pair (i, j): density
    proportional to (g^.s) on the hemisphere g^.s > 0 (g^ = g/|g|), drawn as
    s = sqrt(1 - |b|^2) g^ + b with the impact parameter b uniform in the unit
    (d-1)-ball orthogonal to g^. Requires g != 0."""
    d = v.shape[1]
    g0 = v[i, 0] - v[j, 0]
    if d == 1:
        s[0] = 1.0 if g0 > 0 else -1.0
        return
    g1 = v[i, 1] - v[j, 1]
    if d == 2:
        n = (g0 * g0 + g1 * g1) ** 0.5
        u0, u1 = g0 / n, g1 / n
        b = 2.0 * uniform(rng) - 1.0
        c = (1.0 - b * b) ** 0.5
        s[0] = c * u0 - b * u1
        s[1] = c * u1 + b * u0
        return
    g2 = v[i, 2] - v[j, 2]
    n = (g0 * g0 + g1 * g1 + g2 * g2) ** 0.5
    u0, u1, u2 = g0 / n, g1 / n, g2 / n
    # an orthonormal pair (p, q) orthogonal to u: p from the axis least aligned with u
    if abs(u0) <= abs(u1) and abs(u0) <= abs(u2):
        p0, p1, p2 = 0.0, -u2, u1
    elif abs(u1) <= abs(u2):
        p0, p1, p2 = u2, 0.0, -u0
    else:
        p0, p1, p2 = -u1, u0, 0.0
    pn = (p0 * p0 + p1 * p1 + p2 * p2) ** 0.5
    p0, p1, p2 = p0 / pn, p1 / pn, p2 / pn
    q0, q1, q2 = u1 * p2 - u2 * p1, u2 * p0 - u0 * p2, u0 * p1 - u1 * p0
    rho = uniform(rng) ** 0.5
    phi = 2.0 * 3.141592653589793 * uniform(rng)
    b1, b2 = rho * math.cos(phi), rho * math.sin(phi)
    c = (1.0 - rho * rho) ** 0.5
    s[0] = c * u0 + b1 * p0 + b2 * q0
    s[1] = c * u1 + b1 * p1 + b2 * q1
    s[2] = c * u2 + b1 * p2 + b2 * q2
