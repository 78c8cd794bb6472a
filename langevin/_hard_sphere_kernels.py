"""Numba kernels of the inelastic hard disks (d = 2) and spheres (d = 3); the API is
:mod:`granukin.langevin.hard_spheres`.

State: unwrapped positions ``x`` (N, d) in a periodic box of side L and velocities ``v``.
Within a step of length h, ``x[i]`` holds the position extrapolated back to the start of
the step along the current velocity (x_i(t) = x[i] + v[i] t, the ring's convention), so a
collision at time t changes only its two partners (x[i] += (v_old - v_new) t keeps x_i(t)
continuous) and the end of the step is one pass x += v h.

Cells. The box is cut into nc^d cells of side lc = L/nc > sigma (nc >= 3). A particle
carries the unwrapped integer coordinates ``ucell[i]`` of its cell (its grid cell is
``ucell mod nc``), which change only at cell-crossing events, never by rounding a
position; the cells are doubly linked lists (``head``, ``nxt``, ``prv``). Two particles in
contact are less than sigma < lc apart in every coordinate, so they sit in the same or
adjacent cells: a particle's partners are searched in the 3^d cells around its own.

Events. Each particle has one predicted event, the earliest within the step of: a
collision with a particle of its 3^d cells, or the crossing of a face of its cell
(``ev_partner`` = the partner, CROSS, with ``ev_dim`` the axis). The particles whose event
falls within the step sit in an indexed binary min-heap (keys ``hkey``, particle ids
``hid``, positions ``hpos``; the heap functions of :mod:`granukin.langevin._ring_kernels`).
Invalidation by counters: ``count[j]`` counts j's collisions, and a predicted collision
stores the partner's count (``ev_stamp``); a popped collision whose partner has collided
since is stale, and its particle is predicted again from that time. This loses no
collision: a pair's next contact is computed by whichever partner changed last (velocity
at a collision, cell at a crossing), and a stale event's time is never later than the
true next event of its particle, which is therefore found when it is re-predicted.

A step: every particle's first event is predicted from the start of the step (the bath
kick changed every velocity), the heap is built bottom-up (Floyd) from the particles with
an event before h, and events are processed in time order until the heap is empty.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._ring_kernels import _sift_down, heap_remove, heap_set, past_particle_bound
from .thermostats import apply

OK = 0
COLLAPSE_STEP = 1       # too many collisions in one step, all particles together
COLLAPSE_PARTICLE = 2   # too many collisions of one particle in one step

NONE = -1               # no event within the step
CROSS = -2              # the event is a cell crossing


@njit(cache=True, inline="always")
def cell_index(ucell, i, nc):
    """Grid index of particle i's cell (coordinate 0 most significant)."""
    c = 0
    for k in range(ucell.shape[1]):
        q = ucell[i, k] % nc
        if q < 0:
            q += nc
        c = c * nc + q
    return c


@njit(cache=True, inline="always")
def _link(i, c, head, nxt, prv):
    j = head[c]
    nxt[i] = j
    prv[i] = -1
    if j >= 0:
        prv[j] = i
    head[c] = i


@njit(cache=True, inline="always")
def _unlink(i, c, head, nxt, prv):
    p = prv[i]
    q = nxt[i]
    if p >= 0:
        nxt[p] = q
    else:
        head[c] = q
    if q >= 0:
        prv[q] = p


@njit(cache=True)
def build_cells(x, lc, nc, ucell, cell, head, nxt, prv):
    """Put every particle in its cell: ucell = floor(x/lc), the linked lists from scratch."""
    N, d = x.shape
    head[:] = -1
    for i in range(N):
        for k in range(d):
            ucell[i, k] = int(math.floor(x[i, k] / lc))
        c = cell_index(ucell, i, nc)
        cell[i] = c
        _link(i, c, head, nxt, prv)


@njit(cache=True, inline="always")
def pair_time(x, v, i, j, t, L, inv_L, sigma2):
    """Contact time >= t of particles i and j (minimum image), inf if they do not meet:
    |dx + dv s| = sigma with dx, dv the relative position at t and velocity, the smaller
    root s = C / (-b + sqrt(b^2 - |dv|^2 C)), b = dx.dv < 0, C = |dx|^2 - sigma^2 (the form
    without cancellation). In contact or overlapping by round-off (C <= 0) while
    approaching: at t."""
    b = 0.0
    dv2 = 0.0
    dx2 = 0.0
    for k in range(x.shape[1]):
        dvk = v[i, k] - v[j, k]
        dxk = x[i, k] - x[j, k] + dvk * t
        dxk -= L * np.floor(dxk * inv_L + 0.5)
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
def _scan(c, i, t, x, v, L, inv_L, sigma2, head, nxt, best, partner):
    """The earliest contact before ``best`` of i with the particles of cell c."""
    j = head[c]
    while j >= 0:
        if j != i:
            tm = pair_time(x, v, i, j, t, L, inv_L, sigma2)
            if tm < best:
                best = tm
                partner = j
        j = nxt[j]
    return best, partner


@njit(cache=True)
def predict(i, t, h, x, v, L, lc, nc, sigma2, ucell, head, nxt, count, ev_partner, ev_stamp, ev_dim):
    """Predict particle i's first event in [t, h) (module docstring) and store it; returns
    its time, or h when there is none within the step."""
    d = x.shape[1]
    inv_L = 1.0 / L
    best = h
    partner = NONE
    dim = 0
    for k in range(d):
        vk = v[i, k]
        if vk > 0.0:
            tb = ((ucell[i, k] + 1) * lc - x[i, k]) / vk
        elif vk < 0.0:
            tb = (ucell[i, k] * lc - x[i, k]) / vk
        else:
            continue
        if tb < t:
            tb = t
        if tb < best:
            best = tb
            partner = CROSS
            dim = k
    q0 = ucell[i, 0] % nc
    q1 = ucell[i, 1] % nc
    if d == 2:
        for a in range(-1, 2):
            base = _wrap(q0 + a, nc) * nc
            for b in range(-1, 2):
                best, partner = _scan(base + _wrap(q1 + b, nc), i, t, x, v, L, inv_L, sigma2,
                                      head, nxt, best, partner)
    else:
        q2 = ucell[i, 2] % nc
        for a in range(-1, 2):
            base0 = _wrap(q0 + a, nc) * nc
            for b in range(-1, 2):
                base1 = (base0 + _wrap(q1 + b, nc)) * nc
                for e in range(-1, 2):
                    best, partner = _scan(base1 + _wrap(q2 + e, nc), i, t, x, v, L, inv_L, sigma2,
                                          head, nxt, best, partner)
    ev_partner[i] = partner
    ev_dim[i] = dim
    if partner >= 0:
        ev_stamp[i] = count[partner]
    return best


@njit(cache=True, inline="always")
def _requeue(i, te, h, hkey, hid, hpos, size):
    if te < h:
        return heap_set(hkey, hid, hpos, size, i, te)
    return heap_remove(hkey, hid, hpos, size, i)


@njit(cache=True)
def chunk(x, v, ucell, cell, head, nxt, prv, count, last, pcount, pstamp,
          ev_partner, ev_stamp, ev_dim, hkey, hid, hpos, dxs,
          L, lc, nc, sigma, r, tc, t0, h, n,
          a_first, s_first, a_full, s_full, a_last, s_last, remove_com, rng,
          max_step, max_particle, stamp0):
    """Advance by ``n`` steps of length h: the bath map (a_first, s_first), then per step
    the exact event-driven flight over h, the full map (a_full, s_full) between steps and
    (a_last, s_last) after the last (Strang: first = last = the half step, merged halves
    between steps). Collisions: unit masses, normal restitution r, elastic when either
    partner collided less than ``tc`` before (TC model; ``last`` holds absolute times).

    Returns ``(status, injected, dissipated, collisions, tc_elastic, crossings, info_time,
    info_particle, info_count)``; status is OK or a COLLAPSE_* code (the state is then
    mid-step, at the failing collision)."""
    N, d = x.shape
    sigma2 = sigma * sigma
    inv_L = 1.0 / L
    injected = apply(v, a_first, s_first, remove_com, rng)
    dissipated = 0.0
    collisions = 0
    tc_elastic = 0
    crossings = 0
    for step in range(n):
        tstep = t0 + step * h
        stamp = stamp0 + step
        size = 0
        for i in range(N):
            te = predict(i, 0.0, h, x, v, L, lc, nc, sigma2, ucell, head, nxt, count,
                         ev_partner, ev_stamp, ev_dim)
            if te < h:
                hkey[size] = te
                hid[size] = i
                hpos[i] = size
                size += 1
            else:
                hpos[i] = -1
        for k in range(size // 2 - 1, -1, -1):
            _sift_down(hkey, hid, hpos, k, size)
        in_step = 0
        while size > 0:
            t = hkey[0]
            i = hid[0]
            j = ev_partner[i]
            if j == CROSS:
                k = ev_dim[i]
                _unlink(i, cell[i], head, nxt, prv)
                if v[i, k] > 0.0:
                    ucell[i, k] += 1
                else:
                    ucell[i, k] -= 1
                c = cell_index(ucell, i, nc)
                cell[i] = c
                _link(i, c, head, nxt, prv)
                crossings += 1
            elif count[j] == ev_stamp[i]:
                tabs = tstep + t
                re = r
                if tc > 0.0 and (tabs - last[i] < tc or tabs - last[j] < tc):
                    re = 1.0
                    tc_elastic += 1
                # unit normal n from j to i at contact, then v_i' = v_i - (1+r)/2 (g.n) n
                n2 = 0.0
                gn = 0.0
                for k in range(d):
                    dvk = v[i, k] - v[j, k]
                    dxk = x[i, k] - x[j, k] + dvk * t
                    dxk -= L * np.floor(dxk * inv_L + 0.5)
                    dxs[k] = dxk
                    n2 += dxk * dxk
                    gn += dvk * dxk
                norm = math.sqrt(n2)
                gn /= norm
                kick = 0.5 * (1.0 + re) * gn / norm
                for k in range(d):
                    dvk = kick * dxs[k]
                    v[i, k] -= dvk
                    v[j, k] += dvk
                    x[i, k] += dvk * t
                    x[j, k] -= dvk * t
                dissipated += 0.25 * (1.0 - re * re) * gn * gn
                count[i] += 1
                count[j] += 1
                last[i] = tabs
                last[j] = tabs
                collisions += 1
                in_step += 1
                for q in (i, j):
                    if past_particle_bound(pstamp, pcount, q, stamp, max_particle):
                        return (COLLAPSE_PARTICLE, injected, dissipated, collisions, tc_elastic,
                                crossings, tabs, q, in_step)
                if in_step > max_step:
                    return (COLLAPSE_STEP, injected, dissipated, collisions, tc_elastic,
                            crossings, tabs, i, in_step)
                te = predict(j, t, h, x, v, L, lc, nc, sigma2, ucell, head, nxt, count,
                             ev_partner, ev_stamp, ev_dim)
                size = _requeue(j, te, h, hkey, hid, hpos, size)
            te = predict(i, t, h, x, v, L, lc, nc, sigma2, ucell, head, nxt, count,
                         ev_partner, ev_stamp, ev_dim)
            size = _requeue(i, te, h, hkey, hid, hpos, size)
        for i in range(N):
            for k in range(d):
                x[i, k] += v[i, k] * h
        if step == n - 1:
            injected += apply(v, a_last, s_last, remove_com, rng)
        else:
            injected += apply(v, a_full, s_full, remove_com, rng)
    return OK, injected, dissipated, collisions, tc_elastic, crossings, 0.0, -1, 0
