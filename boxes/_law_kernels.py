"""Kernels of the mean-field law's solve (:mod:`granukin.boxes.mean_field`).

A moment pass (:func:`granukin.boxes.mean_field._moments`) over the weights
``w = e^(b + t m)`` of n points gives ``log sum w``, ``<m>``, ``var m`` and, with the
normaliser's ``m^mu_beta``, ``<m^mu_beta>`` and their covariance, in three sweeps:
:func:`shifted` (the exponent, its largest, the shift by it), numpy's exp (vectorised;
numba's scalar exp is ~3x slower) and :func:`sums` (the five sums at once): 5-10 ms at
n = 10^6 on one core. Round-off: each sum adds runs of ``RUN`` terms in sequence, then the runs'
totals pairwise: ~RUN^(1/2) + log2(n / RUN) ulp.

:func:`cumsum` is the blocked cumulative sum of the law's log-weights, one sweep.
"""
from __future__ import annotations

import numpy as np
from numba import njit

RUN = 256      # terms summed in sequence before the runs are summed pairwise
BLOCK = 1024   # the blocks of the cumulative sums


@njit(cache=True)
def shifted(b, t, m, floor, y):
    """``y = max(b + t m - top, floor)`` with ``top`` the largest of ``b + t m``; returns
    ``(j, top)``, j its first index (as numpy's argmax)."""
    j, top = 0, -np.inf
    for i in range(b.size):
        v = b[i] + t * m[i]
        y[i] = v
        if v > top:
            j, top = i, v
    for i in range(b.size):
        y[i] = max(y[i] - top, floor)
    return j, top


@njit(cache=True)
def _pairwise(x, n):
    """The pairwise sum of ``x[:n]`` (overwritten)."""
    while n > 1:
        half = n // 2
        for i in range(half):
            x[i] = x[2 * i] + x[2 * i + 1]
        if n % 2:
            x[half] = x[n - 1]
            half += 1
        n = half
    return x[0] if n == 1 else 0.0


@njit(cache=True)
def sums(e, m, mj, mb, use_mb, runs):
    """``(sum e, sum e d, sum e d^2, sum e mb, sum e d mb)`` with ``d = m - mj``; the last
    two 0 unless ``use_mb``. ``runs``: work of shape (5, >= ceil(n / RUN))."""
    n = e.size
    nr = (n + RUN - 1) // RUN
    for r in range(nr):
        s0 = s1 = s2 = s3 = s4 = 0.0
        for i in range(r * RUN, min(n, (r + 1) * RUN)):
            w = e[i]
            wd = w * (m[i] - mj)
            s0 += w
            s1 += wd
            s2 += wd * (m[i] - mj)
            if use_mb:
                s3 += w * mb[i]
                s4 += wd * mb[i]
        runs[0, r], runs[1, r], runs[2, r], runs[3, r], runs[4, r] = s0, s1, s2, s3, s4
    out = np.zeros(5)
    for k in range(5 if use_mb else 3):
        out[k] = _pairwise(runs[k], nr)
    return out


@njit(cache=True)
def cumsum(x, c, start, out):
    """``out = start, start + (x[0] - c), ...`` (size n + 1): sums in blocks of ``BLOCK``
    and of the blocks' totals, so that round-off grows as ~BLOCK^(1/2) + (n / BLOCK)^(1/2) ulp, not
    n^(1/2) (the same operations, in the same order, as numpy's cumsum of each block and of
    their totals)."""
    out[0] = start
    total = 0.0
    for lo in range(0, x.size, BLOCK):
        s, offset = 0.0, start + total
        for i in range(lo, min(x.size, lo + BLOCK)):
            s += x[i] - c
            out[i + 1] = s + offset
        total += s


@njit(cache=True)
def last_finite(x):
    """The last finite value of ``x``; 0.0 if none."""
    for i in range(x.size - 1, -1, -1):
        if np.isfinite(x[i]):
            return x[i]
    return 0.0
