"""The records' layout and the event predictions of the hard-disk and hard-sphere kernels
(:mod:`granukin.langevin._hard_sphere_kernels`, whose docstring describes the records,
cells and events): a pair's contact time, a particle's first event from a time t, and every
particle's collision candidate at the start of a step with each pair tested once."""
from __future__ import annotations

import math

import numpy as np
from numba import njit

NONE = -1               # no event within the step
CROSS = -2              # the event is a cell crossing

# columns of the integer record I (N, UC + d), 32-bit (68-72 bytes a row, not 136-144: runs
# 1.08-1.26x faster at N >= 1e5, benchmarks/hard_spheres.md; COUNT counts from 0 in each call of chunk and PSTAMP
# the steps of the call, so neither nears 2^31; UC would only 2^31 cell sides from the start,
# where x has long lost its digits): PARTNER is the event (CROSS or CPART), CPART
# the collision candidate (NONE: none in the step); the float record F (N, 2 d + 3) holds x,
# v, the time of the last collision (column 2 d), of the queued event (2 d + 1) and of the
# candidate (2 d + 2)
NXT, COUNT, CELL, PARTNER, CPART, STAMP, DIM, PRV, BOF, HPOS, BNXT, BPRV, PSTAMP, PCOUNT, UC = range(15)


@njit(cache=True, inline="always")
def separation(F, i, j, k, t, d, L, inv_L):
    """Coordinate k of i's position relative to j at time t (minimum image) and of their
    relative velocity: ``(dx_k, dv_k)``."""
    dvk = F[i, d + k] - F[j, d + k]
    dxk = F[i, k] - F[j, k] + dvk * t
    return dxk - L * np.floor(dxk * inv_L + 0.5), dvk


@njit(cache=True, inline="always")
def pair_time(F, i, j, t, d, L, inv_L, sigma2):
    """Contact time >= t of particles i and j (minimum image), inf if they do not meet:
    |dx + dv s| = sigma with dx, dv the relative position at t and velocity, the smaller
    root s = C / (-b + sqrt(b^2 - |dv|^2 C)), b = dx.dv < 0, C = |dx|^2 - sigma^2 (the form
    without cancellation). In contact or overlapping by round-off (C <= 0) while
    approaching: at t."""
    b = 0.0
    dv2 = 0.0
    dx2 = 0.0
    for k in range(d):
        dxk, dvk = separation(F, i, j, k, t, d, L, inv_L)
        b += dxk * dvk
        dv2 += dvk * dvk
        dx2 += dxk * dxk
    if b >= 0.0:
        return math.inf
    C = dx2 - sigma2
    if C <= 0.0:
        # in contact: a normal approach below 1e-12 of |dv| is the round-off left by a
        # collision at r = 0 (v_n' = 0), not a collision
        return t if b * b > 1e-24 * dv2 * dx2 else math.inf
    disc = b * b - dv2 * C
    if disc <= 0.0:
        return math.inf
    return t + C / (math.sqrt(disc) - b)


@njit(cache=True, inline="always")
def _wrap(q, nc):
    if q < 0:
        return q + nc
    if q >= nc:
        return q - nc
    return q


@njit(cache=True, inline="always")
def _scan(c, i, t, F, I, d, L, inv_L, sigma2, head, best, partner):
    """The earliest contact before ``best`` of i with the particles of cell c."""
    j = head[c]
    while j >= 0:
        if j != i:
            tm = pair_time(F, i, j, t, d, L, inv_L, sigma2)
            if tm < best:
                best = tm
                partner = j
        j = I[j, NXT]
    return best, partner


@njit(cache=True, inline="always")
def predict(i, t, h, F, I, d, L, lc, nc, sigma2, head, axis, side):
    """Predict particle i's first event in [t, h) (the kernels' module docstring), store it
    and return its time (h when there is none within the step). ``axis`` < 0: i's contacts
    with the 3^d cells around it; else i has just crossed along ``axis`` towards ``side``
    (+-1) with a valid candidate, kept, and only the new layer of 3^(d-1) cells is searched.
    Inlined into :func:`granukin.langevin._hard_sphere_kernels.chunk`'s two calls: whole runs
    1.05-1.20x faster, its compilation ~6 s longer (benchmarks/hard_spheres.md)."""
    inv_L = 1.0 / L
    best = h
    partner = NONE
    if axis >= 0:
        best = F[i, 2 * d + 2]
        partner = I[i, CPART]
    q0 = I[i, UC] % nc
    q1 = I[i, UC + 1] % nc
    # the dimension passed to _scan as the constant 2 or 3, not d: pair_time's loops over the
    # coordinates are then unrolled (the same operations in the same order), 1.2-1.6x
    # faster predictions than through a loop of d iterations
    if d == 2:
        for a in range(-1, 2):
            if axis == 0 and a != side:
                continue
            base = _wrap(q0 + a, nc) * nc
            for b in range(-1, 2):
                if axis == 1 and b != side:
                    continue
                best, partner = _scan(base + _wrap(q1 + b, nc), i, t, F, I, 2, L, inv_L, sigma2,
                                      head, best, partner)
    else:
        q2 = I[i, UC + 2] % nc
        for a in range(-1, 2):
            if axis == 0 and a != side:
                continue
            base0 = _wrap(q0 + a, nc) * nc
            for b in range(-1, 2):
                if axis == 1 and b != side:
                    continue
                base1 = (base0 + _wrap(q1 + b, nc)) * nc
                for e in range(-1, 2):
                    if axis == 2 and e != side:
                        continue
                    best, partner = _scan(base1 + _wrap(q2 + e, nc), i, t, F, I, 3, L, inv_L,
                                          sigma2, head, best, partner)
    return _event(i, t, h, best, partner, F, I, d, lc)


@njit(cache=True, inline="always")
def _event(i, t, h, best, partner, F, I, d, lc):
    """Store i's collision candidate (``partner`` at ``best``, or NONE) and its event, the
    earlier of that and the crossing of a face of its cell; return the event's time (h
    when there is none within the step)."""
    F[i, 2 * d + 2] = best
    I[i, CPART] = partner
    if partner >= 0:
        I[i, STAMP] = I[partner, COUNT]
    I[i, PARTNER] = partner
    cross = h
    for k in range(d):
        vk = F[i, d + k]
        if vk > 0.0:
            tb = ((I[i, UC + k] + 1) * lc - F[i, k]) / vk
        elif vk < 0.0:
            tb = (I[i, UC + k] * lc - F[i, k]) / vk
        else:
            continue
        if tb < t:
            tb = t
        if tb < cross:
            cross = tb
            I[i, DIM] = k
    if cross <= best and cross < h:
        I[i, PARTNER] = CROSS
        return cross
    return best


@njit(cache=True)
def first_candidates(F, I, head, d, L, nc, sigma2, h):
    """Every particle's collision candidate from the start of a step (as :func:`predict`'s
    at t = 0, into F's column 2 d + 2 and CPART), each pair tested once, not once from
    each side: a particle's own cell's later members and the members of the half of the
    3^d - 1 cells around it whose offset is lexicographically positive (with nc >= 3 no
    two offsets reach the same cell, and the opposite offsets are the other side's).
    pair_time is symmetric bit for bit (the differences change sign exactly), so each
    particle gets the candidate its own search finds, unless two contacts fall at the same
    time exactly."""
    inv_L = 1.0 / L
    tc = 2 * d + 2
    N = F.shape[0]
    for i in range(N):
        F[i, tc] = h
        I[i, CPART] = NONE
    for i in range(N):
        j = I[i, NXT]
        while j >= 0:
            _both(F, I, i, j, d, L, inv_L, sigma2, tc)
            j = I[j, NXT]
        q0 = I[i, UC] % nc
        q1 = I[i, UC + 1] % nc
        if d == 2:
            for a in range(0, 2):
                base = _wrap(q0 + a, nc) * nc
                for b in range(-1, 2):
                    if a == 0 and b <= 0:
                        continue
                    j = head[base + _wrap(q1 + b, nc)]
                    while j >= 0:
                        _both(F, I, i, j, 2, L, inv_L, sigma2, tc)
                        j = I[j, NXT]
        else:
            q2 = I[i, UC + 2] % nc
            for a in range(0, 2):
                base0 = _wrap(q0 + a, nc) * nc
                for b in range(-1, 2):
                    if a == 0 and b < 0:
                        continue
                    base1 = (base0 + _wrap(q1 + b, nc)) * nc
                    for e in range(-1, 2):
                        if a == 0 and b == 0 and e <= 0:
                            continue
                        j = head[base1 + _wrap(q2 + e, nc)]
                        while j >= 0:
                            _both(F, I, i, j, 3, L, inv_L, sigma2, tc)
                            j = I[j, NXT]


@njit(cache=True, inline="always")
def _both(F, I, i, j, d, L, inv_L, sigma2, tc):
    """The contact of i and j at t = 0 as a candidate of each (kept if earlier)."""
    tm = pair_time(F, i, j, 0.0, d, L, inv_L, sigma2)
    if tm < F[i, tc]:
        F[i, tc] = tm
        I[i, CPART] = j
    if tm < F[j, tc]:
        F[j, tc] = tm
        I[j, CPART] = i
