"""The plain direct method on labelled boxes: the reference the samplers are tested
against.

Cost: O(M) per hop (every box's rates recomputed and summed), with numpy's Generator.
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def direct_hops(n, w_in_tab, w_out_tab, hops, rng, hist_h, hist_t, paper=False):
    """Reference: the same process on labelled boxes ``n`` by the plain direct method.

    O(M) per hop: the rates of every box are recomputed and summed, a departure box is
    drawn from ``W_out(n_i)`` and a landing box ``j != i`` from ``W_in(n_j)``: the pair
    (i, j) redrawn where j = i (the pairs' chain, rate W_out(n_i) W_in(n_j) for each i != j),
    or, with ``paper``, the landing box alone (the paper's chain, one hop a step).
    ``w_in_tab[Z, k]``, ``w_out_tab[Z, k]`` are the rates at ``Z`` empty boxes (only for
    rates without ``mu``). ``hist_h`` / ``hist_t`` accumulate the occupancy histogram
    weighted per hop / by the mean holding time. Returns the elapsed mean time.
    """
    M = n.size
    wo = np.empty(M)
    wi = np.empty(M)
    T = 0.0
    for _ in range(hops):
        Z = 0
        for b in range(M):
            if n[b] == 0:
                Z += 1
        so = 0.0
        si = 0.0
        self_ = 0.0
        for b in range(M):
            wo[b] = w_out_tab[Z, n[b]]
            wi[b] = w_in_tab[Z, n[b]]
            so += wo[b]
            si += wi[b]
            self_ += wo[b] * wi[b]
        lam = so * si - self_
        for b in range(M):
            hist_h[n[b]] += 1.0
            hist_t[n[b]] += 1.0 / lam
        T += 1.0 / lam
        while True:
            u = rng.random() * so
            i = 0
            while i < M - 1 and u >= wo[i]:
                u -= wo[i]
                i += 1
            if paper:
                if wo[i] <= 0.0:
                    continue
                while True:
                    u = rng.random() * si
                    j = 0
                    while j < M - 1 and u >= wi[j]:
                        u -= wi[j]
                        j += 1
                    if j != i and wi[j] > 0.0:
                        break
                break
            u = rng.random() * si
            j = 0
            while j < M - 1 and u >= wi[j]:
                u -= wi[j]
                j += 1
            if i != j and wo[i] > 0.0 and wi[j] > 0.0:
                break
        n[i] -= 1
        n[j] += 1
    return T
