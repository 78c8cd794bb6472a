"""Numba kernel of the Du-Li-Kadanoff model: purely event driven, no time step.

Rods 0..N-1 on [0, L] in order. Events, in an indexed heap keyed by absolute time:
pair k = (k, k+1) for k < N-1, id N-1 = rod 0 reaching the thermal wall at 0, id N = rod
N-1 reaching the reflecting wall at L. A rod leaving the thermal wall gets a speed drawn
from the flux distribution p(v) = (v/T) exp(-v^2/(2T)), v > 0, i.e. v = sqrt(-2 T ln U).
"""
from __future__ import annotations

import math

from numba import njit

from ._ring_kernels import heap_remove, heap_set
from .collisions import collide_1d

OK = 0
COLLAPSE = 1


@njit(cache=True, inline="always")
def _event_time(x, v, tl, L, N, e, t):
    if e == N - 1:                      # rod 0 towards the thermal wall
        if v[0] >= 0.0:
            return math.inf
        return tl[0] + x[0] / (-v[0]) if x[0] > 0.0 else max(t, tl[0])
    if e == N:                          # rod N-1 towards the reflecting wall
        if v[N - 1] <= 0.0:
            return math.inf
        return tl[N - 1] + max(L - x[N - 1], 0.0) / v[N - 1]
    a = e
    b = e + 1
    w = v[a] - v[b]
    if w <= 0.0:
        return math.inf
    gap = (x[b] + v[b] * (t - tl[b])) - (x[a] + v[a] * (t - tl[a]))
    return t + max(gap, 0.0) / w


@njit(cache=True)
def _refresh(x, v, tl, L, N, e, t, hkey, hid, hpos, size):
    if e < 0 or e > N:
        return size
    te = _event_time(x, v, tl, L, N, e, t)
    if te < math.inf:
        return heap_set(hkey, hid, hpos, size, e, te)
    return heap_remove(hkey, hid, hpos, size, e)


@njit(cache=True)
def kadanoff_build(x, v, tl, L, t0, hkey, hid, hpos):
    """Put every event of the state at time t0 in the (empty) heap; returns its size."""
    N = x.size
    size = 0
    for e in range(N + 1):
        size = _refresh(x, v, tl, L, N, e, t0, hkey, hid, hpos, size)
    return size


@njit(cache=True)
def kadanoff_run(x, v, tl, last, run, L, r, T_wall, tc, t0, span, rng,
                 hkey, hid, hpos, size, collapse_dt, max_run):
    """Advance from absolute time t0 to t0 + span, processing every event in time order.

    ``tl[i]``: absolute time up to which x[i] is current; ``last[i]``: time of rod i's last
    collision; ``run[i]``: its consecutive collisions each within ``collapse_dt`` of the
    previous (collapse when it exceeds ``max_run``).

    The heap (``size`` entries, keyed by absolute time) stays valid from call to call.
    Returns ``(status, injected, dissipated, collisions, kinetic_integral, heap size,
    info_time, info_particle, info_count)``; ``kinetic_integral`` is the integral of
    sum v^2/2 dt.
    """
    N = x.size
    t_end = t0 + span
    injected = 0.0
    dissipated = 0.0
    collisions = 0
    kin = 0.0
    for i in range(N):
        kin += v[i] * v[i]
    kin *= 0.5
    integral = 0.0
    t = t0
    while size > 0 and hkey[0] < t_end:
        te = hkey[0]
        e = hid[0]
        integral += kin * (te - t)
        t = te
        if e == N - 1:
            x[0] = 0.0
            tl[0] = t
            u = 1.0 - rng.random()        # in (0, 1]
            vn = math.sqrt(-2.0 * T_wall * math.log(u))
            injected += 0.5 * (vn * vn - v[0] * v[0])
            kin += 0.5 * (vn * vn - v[0] * v[0])
            v[0] = vn
            size = _refresh(x, v, tl, L, N, N - 1, t, hkey, hid, hpos, size)
            size = _refresh(x, v, tl, L, N, 0 if N > 1 else N, t, hkey, hid, hpos, size)
        elif e == N:
            x[N - 1] = L
            tl[N - 1] = t
            v[N - 1] = -v[N - 1]
            size = _refresh(x, v, tl, L, N, N, t, hkey, hid, hpos, size)
            size = _refresh(x, v, tl, L, N, N - 2 if N > 1 else N - 1, t, hkey, hid, hpos, size)
        else:
            i = e
            j = e + 1
            x[i] += v[i] * (t - tl[i])
            tl[i] = t
            x[j] += v[j] * (t - tl[j])
            tl[j] = t
            re = r
            if tc > 0.0 and (t - last[i] < tc or t - last[j] < tc):
                re = 1.0
            vi, vj, loss = collide_1d(v[i], v[j], re)
            kin += 0.5 * (vi * vi + vj * vj - v[i] * v[i] - v[j] * v[j])
            v[i] = vi
            v[j] = vj
            dissipated += loss
            collisions += 1
            for q in (i, j):
                if t - last[q] < collapse_dt:
                    run[q] += 1
                    if run[q] > max_run:
                        return COLLAPSE, injected, dissipated, collisions, integral, size, t, q, run[q]
                else:
                    run[q] = 0
                last[q] = t
            size = heap_remove(hkey, hid, hpos, size, e)
            size = _refresh(x, v, tl, L, N, e - 1 if e > 0 else N - 1, t, hkey, hid, hpos, size)
            size = _refresh(x, v, tl, L, N, e + 1 if e + 1 < N - 1 else N, t, hkey, hid, hpos, size)
    integral += kin * (t_end - t)
    for i in range(N):
        x[i] += v[i] * (t_end - tl[i])
        tl[i] = t_end
    # ballistic motion keeps every pending event time valid: the heap carries over
    return OK, injected, dissipated, collisions, integral, size, t_end, -1, 0
