"""Collision rules (numba functions on scalars and arrays).

1D (paper section II): v_i' = (1-r)/2 v_i + (1+r)/2 v_j, v_j' = (1+r)/2 v_i + (1-r)/2 v_j.
Momentum is conserved, the relative velocity is reversed and scaled by r, and the kinetic
energy lost is (1 - r^2)(v_i - v_j)^2 / 4.
"""
from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def collide_1d(vi, vj, r):
    """Post-collision velocities and the energy lost, ``(vi', vj', loss)``."""
    g = vi - vj
    h = 0.5 * (1.0 + r) * g
    return vi - h, vj + h, 0.25 * (1.0 - r * r) * g * g
