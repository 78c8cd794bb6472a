"""Numba kernels of the balls-in-boxes process (validated and documented in gillespie.py).

State: ``c[k]``, the number of boxes holding ``k`` particles (boxes are exchangeable, so
the occupancy histogram is a Markov chain of its own). A hop from a box of class ``k`` to
another box of class ``l`` has rate ``W_out(k) W_in(l)`` per ordered pair of boxes. Rates
are separable: for ``k >= 1``

    W_out(k) = pout[Z] mu^p_out o[k],   W_in(k) = pin[Z] mu^p_in iw[k],   W_in(0) = e[Z] mu^p_e,

with ``Z = c[0]`` and ``mu = 1 / S_mu``, ``S_mu = sum_k c[k] kb[k]``. Two samplers, both
independent of the number of boxes ``M``: ``hop_chunk`` draws classes from a Fenwick tree
over ``k`` holding ``(c[k] o[k], c[k] iw[k])``, O(log k_max) per hop, for any such rates;
``hop_chunk_slots`` keeps labelled boxes and draws in O(1) when o and iw are constant or
linear in k.

Averages are accumulated lazily on two clocks: hops H (the jump chain) and time T (each
state weighted by its mean holding time 1/Lambda, Lambda = total hop rate). The sum over a
block of class k's count, ``sum c[k] dH``, is kept as ``acc[k, 0] + c[k] H``: when c[k]
changes by d at clock H, ``acc[k, 0] -= d H`` (likewise ``acc[k, 1]`` with T), so a change
costs one update per clock and nothing is done for the classes that do not change. On the
hop clock every term is an integer below 2^53, so those sums are exact.
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def build_tree(c, o, iw, tree, cap):
    """Fill the Fenwick tree (rows 1..cap, which must be zero) from the counts ``c``; O(cap)."""
    n = min(c.size - 1, cap)
    for k in range(1, n + 1):
        tree[k, 0] += c[k] * o[k]
        tree[k, 1] += c[k] * iw[k]
        parent = k + (k & -k)
        if parent <= cap:
            tree[parent, 0] += tree[k, 0]
            tree[parent, 1] += tree[k, 1]


@njit(cache=True)
def _find(tree, cap, col, u):
    """Smallest index k with prefix sum of column ``col`` > ``u`` (u in [0, total))."""
    pos = 0
    step = cap
    while step > 0:
        nxt = pos + step
        if nxt <= cap and tree[nxt, col] <= u:
            pos = nxt
            u -= tree[nxt, col]
        step >>= 1
    return pos + 1


@njit(cache=True)
def _move(tree, cap, a, da0, da1, b, db0, db1):
    """Add (da0, da1) at index a and (db0, db1) at index b (0 = no index), walking the
    two Fenwick update paths until they meet and the rest once with the summed change."""
    i, j = a, b
    if i == 0:
        i = j
        da0, da1, db0, db1 = db0, db1, 0.0, 0.0
    elif j == 0:
        j = i
        db0 = db1 = 0.0
    while i != j:
        if i < j:
            tree[i, 0] += da0
            tree[i, 1] += da1
            i += i & -i
        else:
            tree[j, 0] += db0
            tree[j, 1] += db1
            j += j & -j
    d0 = da0 + db0
    d1 = da1 + db1
    if d0 == 0.0 and d1 == 0.0:  # e.g. constant rates: the rest of the path is unchanged
        return
    while i <= cap:
        tree[i, 0] += d0
        tree[i, 1] += d1
        i += i & -i


@njit(cache=True)
def _powmu(mu, p):
    if p == 0.0:
        return 1.0
    return mu if p == 1.0 else mu ** p


@njit(cache=True, inline="always")
def _change(c, cls, d, H, T, acc):
    """Class ``cls`` gains ``d`` boxes at the clocks (H, T)."""
    c[cls] += d
    acc[cls, 0] -= d * H
    acc[cls, 1] -= d * T


@njit(cache=True)
def _recount(c, k, l, H, T, oi, kb, S_oi, S_mu, acc):
    """A hop from a k-box to an l-box: classes k, l lose a box, k-1, l+1 gain one.
    Returns the updated (S_oi, S_mu); ``oi = o iw``, and ``oi[0] = kb[0] = 0``."""
    _change(c, k, -1, H, T, acc)
    _change(c, k - 1, 1, H, T, acc)
    _change(c, l, -1, H, T, acc)
    _change(c, l + 1, 1, H, T, acc)
    return (S_oi + (oi[k - 1] - oi[k]) + (oi[l + 1] - oi[l]),
            S_mu + (kb[k - 1] - kb[k]) + (kb[l + 1] - kb[l]))


@njit(cache=True)
def _hop_rate(Z, So, Si, S_oi, S_mu, e_tab, pin_tab, pout_tab, p_e, p_in, p_out, use_mu):
    """``(lam, w_empty, w_occ, a_in)``: the total hop rate Lambda and the landing weights of
    the empty and the occupied boxes, from the sums So = sum c o, Si = sum c iw."""
    mu = 1.0 / S_mu if use_mu else 1.0
    a_in = pin_tab[Z] * _powmu(mu, p_in)
    a_out = pout_tab[Z] * _powmu(mu, p_out)
    w_empty = e_tab[Z] * _powmu(mu, p_e) * Z
    w_occ = a_in * Si
    return a_out * (So * (w_empty + w_occ) - a_in * S_oi), w_empty, w_occ, a_in


@njit(cache=True)
def hop_chunk(c, tree, state, o, iw, oi, kb, e_tab, pin_tab, pout_tab, p_e, p_in, p_out, use_mu,
              hops, rng, acc, clock):
    """Advance ``hops`` hops in place.

    ``state`` = [cap, k_max] (int64): tree size (a power of two, grown as classes appear)
    and largest class seen. ``clock`` = [hops, time, S_oi, S_mu] (float64) where
    ``S_oi = sum_k c[k] o[k] iw[k]`` (for the self-pair term of Lambda). Returns 0, or -1
    if the total rate vanished (absorbing state).
    """
    cap = state[0]
    kmax = state[1]
    nmax = c.size - 1
    H = clock[0]
    T = clock[1]
    S_oi = clock[2]
    S_mu = clock[3]
    for _ in range(hops):
        So = tree[cap, 0]
        lam, w_empty, w_occ, a_in = _hop_rate(c[0], So, tree[cap, 1], S_oi, S_mu, e_tab, pin_tab,
                                              pout_tab, p_e, p_in, p_out, use_mu)
        if not lam > 0.0:
            clock[0] = H
            clock[1] = T
            state[0] = cap
            state[1] = kmax
            return -1
        while True:  # pair (departure class k, landing class l), rejecting i == j
            k = _find(tree, cap, 0, rng.random() * So)
            if k > nmax or c[k] == 0:
                continue
            u = rng.random() * (w_empty + w_occ)
            if u < w_empty:
                l = 0
            else:
                l = _find(tree, cap, 1, (u - w_empty) / a_in)
                if l > nmax or c[l] == 0:
                    continue
            if l == k and rng.random() * c[k] < 1.0:
                continue
            break
        H += 1.0
        T += 1.0 / lam
        if l == k - 1:  # a k-box became a (k-1)-box and a (k-1)-box a k-box: c unchanged
            continue
        # four class changes; the tree is updated per pair (k, k-1), (l, l+1) along the
        # union of the two Fenwick update paths
        kmax = max(kmax, l + 1)
        S_oi, S_mu = _recount(c, k, l, H, T, oi, kb, S_oi, S_mu, acc)
        while kmax > cap:  # grow the tree: nodes above the old cap are still zero
            tree[2 * cap, 0] = tree[cap, 0]
            tree[2 * cap, 1] = tree[cap, 1]
            cap *= 2
        _move(tree, cap, k, -o[k], -iw[k], k - 1, o[k - 1], iw[k - 1])
        if l >= 1:
            _move(tree, cap, l, -o[l], -iw[l], l + 1, o[l + 1], iw[l + 1])
        else:
            _move(tree, cap, 1, o[1], iw[1], 1, 0.0, 0.0)
    clock[0] = H
    clock[1] = T
    clock[2] = S_oi
    clock[3] = S_mu
    state[0] = cap
    state[1] = kmax
    return 0


@njit(cache=True)
def _swap(perm, pos, a, b):
    """Exchange the places of boxes a and b in ``perm`` (``pos`` its inverse)."""
    pa, pb = pos[a], pos[b]
    perm[pa], perm[pb] = b, a
    pos[a], pos[b] = pb, pa


@njit(cache=True)
def hop_chunk_slots(c, n, slot, perm, pos, linear_out, linear_in, o1, iw1, oi, kb, e_tab,
                    pin_tab, pout_tab, p_e, p_in, p_out, use_mu, hops, rng,
                    acc, clock, state):
    """Advance ``hops`` hops in place, O(1) per hop, for rates whose m-dependence on m >= 1
    is constant or linear: W_out(m) = g o1 m (``linear_out``) or g o1, and likewise W_in.

    Labelled state: ``n[b]`` particles in box b, ``slot[p]`` the box of particle p (kept
    when ``linear_out``), ``perm`` the boxes with the ``Z = c[0]`` empty ones first
    (``pos`` its inverse). A departure box is drawn with weight n_i as the box of a
    uniform particle, or uniformly among the occupied boxes; a landing box likewise, or
    uniformly among the empty ones; j == i is rejected. The sums So, Si of the Fenwick
    kernel follow exactly from Z and N. Linear landing needs linear departure (the
    departing particle must be known). ``clock``, ``state`` as in
    :func:`hop_chunk` (``state[0]`` unused). Returns 0, or -1 on an absorbing state.
    """
    M = n.size
    N = slot.size
    kmax = state[1]
    H = clock[0]
    T = clock[1]
    S_oi = clock[2]
    S_mu = clock[3]
    lam = 1.0
    for _ in range(hops):
        Z = c[0]
        So = o1 * (N if linear_out else M - Z)
        Si = iw1 * (N if linear_in else M - Z)
        lam, w_empty, w_occ, a_in = _hop_rate(Z, So, Si, S_oi, S_mu, e_tab, pin_tab, pout_tab,
                                              p_e, p_in, p_out, use_mu)
        if not lam > 0.0:
            break
        while True:
            if linear_out:
                part = int(rng.random() * N)
                i = slot[part]
            else:
                i = perm[Z + int(rng.random() * (M - Z))]
            u = rng.random() * (w_empty + w_occ)
            if u < w_empty:
                j = perm[int(rng.random() * Z)]
            elif linear_in:
                j = slot[int(rng.random() * N)]
            else:
                j = perm[Z + int(rng.random() * (M - Z))]
            if j != i:
                break
        H += 1.0
        T += 1.0 / lam
        k = n[i]
        m = n[j]
        n[i] = k - 1
        n[j] = m + 1
        if linear_out:
            slot[part] = j
        if k == 1:  # box i empties: it joins the empty block at its end
            _swap(perm, pos, i, perm[Z])
            Z += 1
        if m == 0:  # box j fills: it leaves the empty block at its end
            _swap(perm, pos, j, perm[Z - 1])
        if m == k - 1:
            continue
        kmax = max(kmax, m + 1)
        S_oi, S_mu = _recount(c, k, m, H, T, oi, kb, S_oi, S_mu, acc)
    clock[0] = H
    clock[1] = T
    clock[2] = S_oi
    clock[3] = S_mu
    state[1] = kmax
    return 0 if lam > 0.0 else -1


@njit(cache=True)
def direct_hops(n, w_in_tab, w_out_tab, hops, rng, hist_h, hist_t):
    """Reference: the same process on labelled boxes ``n`` by the plain direct method.

    O(M) per hop: the rates of every box are recomputed and summed, a departure box is
    drawn from ``W_out(n_i)`` and a landing box ``j != i`` from ``W_in(n_j)``.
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
