"""Numba kernels of the spatial observables (cell lists on the d-torus, d = 2, 3).

Positions are (N, d) arrays, unwrapped or not; distances are minimum-image. The cell list
is :func:`granukin.langevin._bird_kernels.build_cells` with cells of side L/nc >= the largest radius
asked for, so every pair within it lies in neighbouring cells (nc >= 3), or nc = 1 when
fewer than 3 cells fit (then every pair is looked at: R_max > L/3).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._bird_kernels import build_cells, neighbour_cell


@njit(cache=True)
def _dist2(x, i, j, L):
    d2 = 0.0
    for m in range(x.shape[1]):
        dx = x[i, m] - x[j, m]
        dx -= L * math.floor(dx / L + 0.5)
        d2 += dx * dx
    return d2


@njit(cache=True)
def pair_histogram(x, L, R2, nc):
    """hist[b] = number of unordered pairs whose squared distance rho^2 satisfies
    R2[b-1] <= rho^2 < R2[b] (b = 0: below R2[0]); pairs beyond R2[-1] are not counted.
    So the pairs closer than R_k number cumsum(hist)[k]. Cost O(N (1 + n R_max^d))."""
    N, d = x.shape
    cell_of = np.empty(N, np.int64)
    start = np.empty(nc ** d + 1, np.int64)
    order = np.empty(N, np.int64)
    build_cells(x, L, nc, cell_of, start, order)
    K = R2.size
    hist = np.zeros(K + 1, np.int64)
    rmax2 = R2[K - 1]
    nb = 3 if nc >= 3 else 1
    for i in range(N):
        for off in range(nb ** d):
            c = neighbour_cell(cell_of[i], off, nc, nb, d)
            for t in range(start[c], start[c + 1]):
                j = order[t]
                if j <= i:
                    continue
                d2 = _dist2(x, i, j, L)
                if d2 < rmax2:
                    hist[np.searchsorted(R2, d2, side="right")] += 1
    return hist[:K]


@njit(cache=True)
def neighbour_counts(x, L, R, nc):
    """For every particle, the number of others within minimum-image distance R."""
    N, d = x.shape
    cell_of = np.empty(N, np.int64)
    start = np.empty(nc ** d + 1, np.int64)
    order = np.empty(N, np.int64)
    build_cells(x, L, nc, cell_of, start, order)
    out = np.zeros(N, np.int64)
    R2 = R * R
    nb = 3 if nc >= 3 else 1
    for i in range(N):
        for off in range(nb ** d):
            c = neighbour_cell(cell_of[i], off, nc, nb, d)
            for t in range(start[c], start[c + 1]):
                j = order[t]
                if j <= i:
                    continue
                if _dist2(x, i, j, L) < R2:
                    out[i] += 1
                    out[j] += 1
    return out
