"""The Fenwick sampler: classes drawn from a tree, O(log k_max) per hop, for any separable
rates.

Only the occupancy histogram ``c`` is kept. The departure class is drawn from a Fenwick
tree (``_fenwick``) of ``c[k] o[k]``, the landing class from the empty boxes or the tree's
second column ``c[k] iw[k]``, and the departure box itself is rejected as a landing with
probability ``1/c[k]``. The tree holds every box but the designated one (``_sums``), and a
pair is drawn as designated -> other, other -> designated or other -> other by their
weights, so the self-pairs of a box holding most of the weight are never proposed.

The same kernel runs the paper's chain (section IV, ``process = "paper"``): the departure
box drawn by W_out alone (designated or from the tree), then the landing box among the
other boxes by W_in, redrawn (the landing only) where it is the departure box.

Cost: O(log k_max) per hop, k_max the largest occupancy (two tree descents and two update
paths); about 2.1 uniforms a hop; memory O(N) in the tree and the rate tables.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit, uint64

from ._fenwick import build_tree, find, move
from ._rng import uniform
from ._sampler import Sampler, require
from ._sums import close, designate, hop_rate, recount, rest_sums, tick, upkeep


@njit(cache=True)
def refresh(c, tree, cap, kmax, kb, wt):
    """The sums summed anew (:func:`rest_sums`), and, with a tree (``cap`` > 0), the tree
    built anew from the boxes but the designated one."""
    if cap > 0:
        tree[: cap + 1] = 0.0
        c[kb] -= 1
        build_tree(c, wt, tree, cap)
        c[kb] += 1
    return rest_sums(c, kmax, kb, wt)


#: The state of :func:`hop_chunk` besides the common one: the tree, ``down`` (the
#: designated box's rule, ``_sums.designate``) and ``paper`` (the chain: True for the
#: paper's, departure by W_out and landing among the others by W_in; None for the pairs',
#: so that the kernel compiled for them has no trace of the other).
Tree = namedtuple("Tree", "tree down paper")


@njit(cache=True)
def hop_chunk(run, rates, tree_state, hops, rs):
    """Advance ``hops`` hops in place: ``run`` and ``rates`` (``_sums.Run``,
    ``_sums.Rates``), ``tree_state`` (:data:`Tree`).

    ``state`` = [cap, k_max, kb] (int64): tree size (a power of two, grown as classes
    appear), largest class seen and the designated box's class (:func:`designate`: the
    top class, or the lowest occupied one where iw decreases, ``down``). The tree holds
    the boxes but the designated one; ``wt[k]`` = (o, iw, o iw, kb)[k]. ``clock`` = [hops,
    time, Ro, Ri, Roi, S_mu, the peaks of those four, time's rounding error Tl] (float64):
    the sums of ``wt``'s columns over the same boxes (S_mu over all; :func:`recount`),
    summed anew with the tree when one falls far below its peak (:func:`_stale`); ``acc``
    (per class) as in the module docstring. A pair is drawn as designated -> other,
    other -> designated or other -> other by their weights (the last redrawn when i == j):
    the self-pairs of a box holding most of the weight are never proposed. ``rs``: the state of
    :func:`uniform`. Returns 0, or -1 if the total rate vanished (absorbing state).
    """
    c, acc, clock, state = run
    wt, e_tab, pin_tab, pout_tab, p_e, p_in, p_out, use_mu = rates
    tree, down, paper = tree_state
    cap = state[0]
    kmax = state[1]
    kb = state[2]
    nmax = c.size - 1
    M = e_tab.size - 1
    H = clock[0]
    T, Tl = clock[1], clock[10]
    Ro, Ri, Roi, S_mu = clock[2], clock[3], clock[4], clock[5]
    po, pi, poi, pmu = clock[6], clock[7], clock[8], clock[9]
    code = 0
    for _ in range(hops):
        Z = c[0]
        ob, ib = wt[uint64(kb), 0], wt[uint64(kb), 1]
        lam, w_empty, a_in, Lp = hop_rate(Z, Ro, Ri, Roi, S_mu, ob, ib, e_tab[Z], pin_tab[Z],
                                           pout_tab[Z], p_e, p_in, p_out, use_mu)
        if not lam > 0.0:
            code = -1
            break
        w_occ = a_in * Ri
        wA = ob * Lp
        wAB = wA + Ro * a_in * ib
        wall = wAB + Ro * Lp
        if paper is not None:  # the paper's chain: the departure box by W_out alone, then the landing
            # box among the other boxes by W_in (the designated box departs with ob/(ob + Ro))
            mine = uniform(rs) * (ob + Ro) < ob
            if mine:
                k = kb
            else:
                while True:
                    k = find(tree, cap, 0, uniform(rs) * tree[cap, 0])
                    if k <= nmax and c[k] - (1 if k == kb else 0) > 0:
                        break
            w_big = 0.0 if mine else a_in * ib
            while True:  # redrawn where it lands on the departure box itself
                x = uniform(rs) * (w_big + w_empty + w_occ)
                if x < w_big:
                    l = kb
                    break
                x -= w_big
                if x < w_empty:
                    l = 0
                    break
                l = find(tree, cap, 1, (x - w_empty) / w_occ * tree[cap, 1])
                if l > nmax or c[l] - (1 if l == kb else 0) <= 0:
                    continue
                if not mine and l == k and uniform(rs) * (c[k] - (1 if k == kb else 0)) < 1.0:
                    continue
                break
        else:
            while True:  # pair (departure class k, landing class l), rejecting i == j
                u = uniform(rs) * wall
                if u < wA:
                    k = kb
                else:
                    k = find(tree, cap, 0, uniform(rs) * tree[cap, 0])
                    if k > nmax or c[k] - (1 if k == kb else 0) <= 0:
                        continue
                if wA <= u < wAB:
                    l = kb
                    break
                x = uniform(rs) * (w_empty + w_occ)
                if x < w_empty:
                    l = 0
                    break
                l = find(tree, cap, 1, (x - w_empty) / w_occ * tree[cap, 1])
                if l > nmax or c[l] - (1 if l == kb else 0) <= 0:
                    continue
                if u >= wAB and l == k and uniform(rs) * (c[k] - (1 if k == kb else 0)) < 1.0:
                    continue
                break
        H += 1.0
        T, Tl = tick(T, Tl, 1.0 / lam)
        if l == k - 1:  # a k-box became a (k-1)-box and a (k-1)-box a k-box: c unchanged
            continue
        # four class changes; the tree is updated per pair (k, k-1), (l, l+1) along the
        # union of the two Fenwick update paths, but for the designated box
        kmax = max(kmax, l + 1)
        db, lb, kb2, kx, redo = designate(c, k, l, kb, down)
        Ro, Ri, Roi, S_mu = recount(c, k, l, db, lb, H, T, Tl, wt, acc, Ro, Ri, Roi, S_mu)
        kb = kb2
        while kmax > cap:  # grow the tree: nodes above the old cap are still zero
            tree[2 * cap, 0] = tree[cap, 0]
            tree[2 * cap, 1] = tree[cap, 1]
            cap *= 2
        if not db:
            move(tree, cap, k, -wt[k, 0], -wt[k, 1], k - 1, wt[k - 1, 0], wt[k - 1, 1])
        if not lb:
            if l >= 1:
                move(tree, cap, l, -wt[l, 0], -wt[l, 1], l + 1, wt[l + 1, 0], wt[l + 1, 1])
            else:
                move(tree, cap, 1, wt[1, 0], wt[1, 1], 1, 0.0, 0.0)
        if kx > 0:  # the designated box before joins the others
            Ro, Ri, Roi = Ro + wt[kx, 0], Ri + wt[kx, 1], Roi + wt[kx, 2]
            move(tree, cap, kx, wt[kx, 0], wt[kx, 1], 0, 0.0, 0.0)
        kb, Ro, Ri, Roi, po, pi, poi, pmu, anew = upkeep(c, M, kb, redo, Ro, Ri, Roi, S_mu,
                                                          po, pi, poi, pmu)
        if anew:  # the sums and the tree
            Ro, Ri, Roi, S_mu = refresh(c, tree, cap, kmax, kb, wt)
            po, pi, poi, pmu = Ro, Ri, Roi, S_mu
    state[0] = cap
    close(clock, state, H, T, Tl, Ro, Ri, Roi, S_mu, po, pi, poi, pmu, kmax, kb)
    return code


class Fenwick(Sampler):
    """The Fenwick sampler (module docstring) for any separable rates.

    State besides the common one (``_sampler.Sampler``): the tree ``tree`` (rows up to
    ``state[0]``, grown with k_max up to ``capmax``), over every box but the designated one.
    """

    name = "fenwick"

    def __init__(self, sr, N: int, M: int, n: np.ndarray, paper: bool = False):
        super().__init__(sr, N, M, n)
        self.paper = True if paper else None
        self.capmax = 1 << int(np.ceil(np.log2(max(N, 2))))
        self.tree = np.zeros((self.capmax + 1, 2))

    def _sums_anew(self, kmax: int, kb: int) -> tuple[float, float, float, float]:
        """The sums, and the tree built anew to the power of two above k_max."""
        cap = min(1 << int(np.ceil(np.log2(max(kmax + 1, 2)))), self.capmax)
        self.tree[: max(cap, int(self.state[0])) + 1] = 0.0
        self.state[0] = cap
        return refresh(self.c, self.tree, cap, kmax, kb, self.wt)

    def _run(self, hops: int, rs: np.ndarray) -> int:
        return hop_chunk(self.run, self.rates, Tree(self.tree, self.down, self.paper), hops, rs)

    def check(self):
        """The common checks, the designated box in the top class (the lowest occupied one
        where iw decreases), and the tree's totals those of o and iw over the other boxes,
        to 1e-12 of the sums' peaks (where the designated box holds every particle the sums
        are set to 0, the tree keeps its round-off)."""
        super().check()
        c, kb = self.c, int(self.state[2])
        end = int(np.flatnonzero(c[1:])[0]) + 1 if self.down else int(np.flatnonzero(c)[-1])
        require(kb == end, f"the designated class is {kb}, not {end}")
        rest = c.astype(float)
        rest[kb] -= 1
        want = rest @ self.wt[:, :2]
        tree = self.tree[int(self.state[0])]
        require(np.all(np.abs(tree - want) <= 1e-12 * (want + self.clock[6:8])),
                f"tree totals {tree}, state {want}")
