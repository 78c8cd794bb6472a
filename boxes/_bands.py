"""The bands sampler: composition-rejection over occupancy bands, O(1) expected per hop,
for any separable rates, convex ones included.

The occupied classes are cut into bands (k = 1, 2, 3, 4 each alone, then ratio 1.25:
``gillespie.bands``); the occupancies are kept sorted by band in one array whose places
stand for the boxes (boxes are exchangeable), so a draw reads one number and a box that
changes band trades places with its segment's edge. A band is drawn from a table of equal
units and a box of it kept with its share of the band's largest weight (>= 1.25^-beta for
m^beta); a condensate, one box holding more than half the departure weight, is kept out of
the bands and its pairs drawn by their exact weights. Details in :func:`hop_chunk`.

Array indices are cast to uint64 where they are read: numba wraps a negative signed index
around (a shift, a mask and an add per access), an unsigned one it takes as it is; every
index here is >= 0.

Cost: O(1) expected per hop, ~6 uniforms (two 64-bit words per draw, 1.3-1.5 draws per box
at power(1.5)); a build of all the tables O(bands + units), rare once the run is stable;
memory O(M + N) in small arrays.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit, uint64

from ._rng import SCALE63, bits, mul64, uniform
from ._sampler import Sampler, require
from ._sums import close, designate, hop_rate, lowest, recount, rest_sums, tick, upkeep


@njit(cache=True, inline="always")
def _seg_move(n, start, p, s, up):
    """The box at place p of ``n`` leaves band segment s for s + 1 (``up``) or s - 1: it
    changes places with the segment's end (start) and the boundary moves past it. Returns
    its new place."""
    su, pu = uint64(s), uint64(p)
    if up:
        su += uint64(1)
        start[su] -= 1
    q = start[su]
    if not up:
        start[su] += 1
    qu = uint64(q)
    n[pu], n[qu] = n[qu], n[pu]
    return q


@njit(cache=True)
def _set_big(n, start, seg, o, Etop, So, big):
    """Put the box at place ``big`` (or none, -1) back among the bands, then take out the
    heavier of the fullest box and the emptiest occupied one (the heaviest box where o is
    monotone in m) if it holds more than half the departure weight ``So`` (o its weights,
    ``Etop`` their largest per band): it is kept at ``n[M - 1]``, outside every band.
    Returns M - 1 if a box was taken out, else -1."""
    G = start.size - 2
    if big >= 0:  # back: last of the top band, then down to its own
        start[G + 1] += 1
        for s in range(G, seg[n[big]], -1):
            big = _seg_move(n, start, big, s, False)
    hi = G
    while hi > 1 and start[hi + 1] == start[hi]:  # the top occupied band
        hi -= 1
    lo = 1
    while lo < hi and start[lo + 1] == start[lo]:  # the lowest one
        lo += 1
    h, t = -1, 0
    for band, top in ((hi, True), (lo, False)):
        if Etop[band] > 0.5 * So:  # a box of the band may hold half the weight
            q = start[band]
            for p in range(start[band], start[band + 1]):
                if (n[p] > n[q]) if top else (n[p] < n[q]):
                    q = p
            if o[n[q]] > 0.5 * So:
                h, t = q, band
    if h < 0:
        return -1
    for s in range(t, G + 1):  # up to the top band, then past its end
        h = _seg_move(n, start, h, s, True)
    return h


#: The state of :func:`hop_chunk` besides the common one: the occupancies ``n`` sorted by
#: band (segment s from ``start[s]``), the band of each class ``seg``, the band envelopes
#: ``E``, the shares ``pa``, the unit tables ``owner``, ``upos``, ``nun``, ``C``, ``rho``,
#: ``wu`` (``nq`` of them), ``down`` (the designated box's rule, ``_sums.designate``) and
#: ``stats``.
Segments = namedtuple("Segments", "n start seg E pa owner upos nun C rho wu nq down stats")


@njit(cache=True)
def hop_chunk(run, rates, segments, hops, rs):
    """Advance ``hops`` hops in place, O(1) expected per hop, for any separable rates
    (convex ones included): composition-rejection over occupancy bands.

    The classes k >= 1 are cut into bands ``seg[k]`` (each k <= 4 its own, then ratio 1.25);
    ``n`` holds the occupancies sorted by band (segment s from ``start[s]``; s = 0 the
    empty boxes): the boxes are exchangeable, so a box is its place in ``n``, a draw reads
    one number and a band change swaps two. ``E[s, q] = max_{k in s} w_q(k)`` (q = 0
    departure, 1 landing), ``E[s, 2 + q]`` its inverse, ``pa[k, q] = w_q(k) / E[s, q]``.

    A table q is ``upos[q]`` units of equal weight ``wu[q]``; band s owns ``nun[q, s]`` of
    them (``owner[q, :upos[q]]``) and offers ``C[q, s] >= `` its count of slots of weight
    E[s, q], with C E <= nun wu. A draw takes a uniform unit (one 64-bit word, whose low
    part keeps it with probability ``rho[q, s] = C E / (nun wu)``), a uniform slot of its
    band and the box in it, if any, with ``pa`` (another word, :func:`mul64`; ``rho`` and
    ``pa`` are thresholds ``p SCALE63``): a box is drawn with probability w_q(n_b) / (upos
    wu) exactly. Departure and landing each retry until kept (landing: an empty box, or
    such a draw at the occupied boxes' envelope weight); j == i redraws both. One table
    serves both draws when ``nq`` is 1 (landing is departure's shape times a constant).
    When a band's count exceeds its slots, the band alone gets the units it now needs
    (O(units), appended); every table is built anew (units of weight (occupied weight) /
    (U / 2), U = owner's size, so half are used) when the units run out, the occupied
    weight falls below ``theta`` of a table's, a band gains a box in a table built with no
    weight, or the big box falls below half its weight (or empties).

    A box holding more than half the departure weight (a condensate) is kept out of the
    bands (:func:`_set_big`): the pair is drawn as big -> other, other -> big or other ->
    other by their weights (the last redrawn when i == j), so the self-pairs of the big box,
    most pairs otherwise, are never proposed. It goes back at the next build of all the
    tables (forced when it has lost half its weight, or is left empty) and at the end of
    the call. The big box is the designated one of the sums (:func:`recount`); without
    one, the designated box is in the top class or, where iw decreases (``down``), the
    lowest occupied one (:func:`designate`), set there at every build.
    ``stats`` += (table builds, band updates, departure draws, hops with a big box).
    ``run``, ``rates`` (``_sums.Run``, ``_sums.Rates``; ``run.state[0]`` unused) and ``rs``
    as in ``_fenwick_sampler.hop_chunk``; ``segments``: :data:`Segments`.
    Returns 0, or -1 on an absorbing state. The table upkeep is written out in the loop, one
    block for builds and updates (helpers taking the arrays cost their reference counts
    at every call, and updates are frequent); it also runs after the last hop, so the
    tables a call leaves match its state.
    """
    c, acc, clock, state = run
    wt, e_tab, pin_tab, pout_tab, p_e, p_in, p_out, use_mu = rates
    n, start, seg, E, pa, owner, upos, nun, C, rho, wu, nq, down, stats = segments
    theta = 0.8
    qi = nq - 1
    qu = uint64(qi)
    M = n.size
    G = C.shape[1] - 1
    U = owner.shape[1]
    todo = np.zeros(G + 1, dtype=np.int64)  # bands whose units are to be set
    kmax = state[1]
    kb = state[2]
    big = -1
    H = clock[0]
    T, Tl = clock[1], clock[10]
    Ro, Ri, Roi, S_mu = clock[2], clock[3], clock[4], clock[5]
    po, pi, poi, pmu = clock[6], clock[7], clock[8], clock[9]
    draws = 0
    with_big = 0
    code = 0
    env_o = env_i = occ_o = occ_i = ri = 0.0
    nu_o = nu_i = uint64(1)
    wfloor = 0.0  # half the big box's departure weight when it was taken out
    build = True
    grow = grow2 = 0  # the bands a hop's two boxes entered
    for h in range(hops + 1):
        ntodo = 0
        if grow > 0:
            todo[0] = grow
            ntodo = 1
        if grow2 > 0 and grow2 != grow:
            todo[ntodo] = grow2
            ntodo += 1
        while True:  # the tables: updated, or built (and updated) anew
            if build:
                big = _set_big(n, start, seg, wt[:, 0], E[:, 0], wt[uint64(kb), 0] + Ro, big)
                # (o[0] = 0: never left empty, out of the bands it could not be drawn as one)
                wfloor = 0.5 * wt[n[big], 0] if big >= 0 else 0.0
                if big >= 0:
                    top = n[big]
                elif down is not None:
                    top = lowest(c)
                else:
                    top = kmax
                    while c[top] == 0:
                        top -= 1
                if top != kb:  # the designated box: the big one, or one of the top class
                    kb = top
                    Ro, Ri, Roi, S_mu = rest_sums(c, kmax, kb, wt)
                    po, pi, poi, pmu = Ro, Ri, Roi, S_mu
                stats[0] += 1
                ntodo = 0
                occ_o = occ_i = 0.0
                for s in range(1, G + 1):
                    cnt = start[s + 1] - start[s]
                    if cnt > 0:
                        todo[ntodo] = s
                        ntodo += 1
                        occ_o += cnt * E[s, 0]
                        occ_i += cnt * E[s, 1]
                ri = occ_i / occ_o if nq == 1 and occ_o > 0.0 else 1.0
                for q in range(nq):
                    W = occ_o if q == 0 else occ_i
                    wu[q] = W / (0.5 * U)
                    wu[2 + q] = 1.0 / wu[q] if W > 0.0 else 0.0
                    upos[q] = 0
                    for s in range(1, G + 1):
                        nun[q, s] = 0
                        C[q, s] = 0 if E[s, q] > 0.0 else 1 << 60  # (weight 0: no units)
                    owner[q, 0] = 0  # (no weight: unit 0, never drawn, to band 0)
                build = False
            ok = True
            for t in range(ntodo):  # each band to C >= its count
                su = uint64(todo[t])
                cnt = start[su + uint64(1)] - start[su]
                for q in range(nq):
                    if cnt <= C[q, su]:
                        continue
                    Eq = E[su, q]
                    fneed = np.ceil(cnt * Eq * wu[2 + q])
                    if not fneed < U or wu[q] == 0.0:  # more than a table (or built with
                        ok = False  # no weight): all anew, with this band's weight
                        break
                    need = int(fneed)
                    if need * wu[q] < cnt * Eq:
                        need += 1
                    d = max(need - nun[q, su], 0)
                    need = nun[q, su] + d
                    if upos[q] + d > U:
                        ok = False
                        break
                    for u in range(uint64(upos[q]), uint64(upos[q] + d)):
                        owner[q, u] = todo[t]
                    upos[q] += d
                    nun[q, su] = need
                    cs = max(cnt, int(min(np.floor(need * wu[q] * E[su, 2 + q]), 2.0 ** 62)))
                    C[q, su] = cs
                    rho[q, su] = uint64(min(cs * Eq * wu[2 + q] / need, 1.0) * SCALE63)
                    stats[1] += 1
                if not ok:
                    break
            env_o = upos[0] * wu[0]
            env_i = upos[qi] * wu[qi] * ri
            nu_o, nu_i = uint64(max(upos[0], 1)), uint64(max(upos[qi], 1))
            if ok and not (occ_o < theta * env_o or occ_i < theta * env_i):
                break
            build = True
        if h == hops:
            break
        Z = start[1]
        Zu = uint64(Z)
        ob, ib = wt[uint64(kb), 0], wt[uint64(kb), 1]
        lam, w_empty, a_in, Lp = hop_rate(Z, Ro, Ri, Roi, S_mu, ob, ib, e_tab[Zu], pin_tab[Zu],
                                           pout_tab[Zu], p_e, p_in, p_out, use_mu)
        if not lam > 0.0:
            code = -1
            break
        w_env = a_in * env_i
        if big >= 0:  # pair weights: big -> other, other -> big, other -> other (+ i == j)
            with_big += 1
            wA = ob * Lp
            wAB = wA + Ro * a_in * ib
            wall = wAB + Ro * Lp
        while True:  # the pair (i, j); with a big box, of one of three kinds
            t = 2
            if big >= 0:
                u = uniform(rs) * wall
                t = 0 if u < wA else (1 if u < wAB else 2)
            if t == 0:
                i = big
            else:  # (the two draws written out: an inlined helper for one try is slower)
                while True:  # departure: a unit, a slot of its band, the box's share
                    draws += 1
                    un, lo1 = mul64(bits(rs), nu_o)
                    g = uint64(owner[0, un])
                    q, lo = mul64(bits(rs), uint64(C[0, g]))
                    if q < uint64(start[g + uint64(1)] - start[g]) and (
                            (lo1 >> uint64(1)) < rho[0, g]):
                        iu = uint64(start[g]) + q
                        if (lo >> uint64(1)) < pa[uint64(n[iu]), 0]:
                            i = np.int64(iu)
                            break
            if t == 1:
                j = big
            else:
                while True:  # landing: a uniform empty box, or an occupied one as above
                    u = uniform(rs) * (w_empty + w_env)
                    if u < w_empty:
                        j = min(int(u / w_empty * Z), Z - 1)
                        break
                    un, lo1 = mul64(bits(rs), nu_i)
                    g = uint64(owner[qu, un])
                    q, lo = mul64(bits(rs), uint64(C[qu, g]))
                    if q < uint64(start[g + uint64(1)] - start[g]) and (
                            (lo1 >> uint64(1)) < rho[qu, g]):
                        ju = uint64(start[g]) + q
                        if (lo >> uint64(1)) < pa[uint64(n[ju]), 1]:
                            j = np.int64(ju)
                            break
            if j != i:
                break
        H += 1.0
        T, Tl = tick(T, Tl, 1.0 / lam)
        iu, ju = uint64(i), uint64(j)
        k = n[iu]
        m = n[ju]
        n[iu] = k - 1
        n[ju] = m + 1
        grow = grow2 = 0
        if i != big:
            ku = uint64(k)
            a, b = seg[ku], seg[ku - uint64(1)]
            if a != b:
                if j == _seg_move(n, start, i, a, False):  # j's box took i's place
                    j = i
                au, bu = uint64(a), uint64(b)
                occ_o += E[bu, 0] - E[au, 0]
                occ_i += E[bu, 1] - E[au, 1]
                grow = b
        elif wt[k - 1, 0] < wfloor:
            build = True
        if j != big:
            m_u = uint64(m)
            a, b = seg[m_u], seg[m_u + uint64(1)]
            if a != b:
                _seg_move(n, start, j, a, True)
                au, bu = uint64(a), uint64(b)
                occ_o += E[bu, 0] - E[au, 0]
                occ_i += E[bu, 1] - E[au, 1]
                grow2 = b
        elif wt[m + 1, 0] < wfloor:  # (where o decreases in m)
            build = True
        redo = False
        if m != k - 1:
            kmax = max(kmax, m + 1)
            kx = 0
            if big >= 0:
                db, lb = i == big, j == big
                kb2 = k - 1 if db else (m + 1 if lb else kb)
            else:
                db, lb, kb2, kx, redo = designate(c, k, m, kb, down)
            Ro, Ri, Roi, S_mu = recount(c, k, m, db, lb, H, T, Tl, wt, acc, Ro, Ri, Roi, S_mu)
            kb = kb2
            if kx > 0:  # the designated box before joins the others
                Ro, Ri, Roi = Ro + wt[kx, 0], Ri + wt[kx, 1], Roi + wt[kx, 2]
        elif big >= 0 and (i == big or j == big):  # c unchanged, but the big box changed
            # class with another: the others gain a k-box for a (k-1)-box, or the reverse
            ku = uint64(k)
            sg = 1.0 if i == big else -1.0
            Ro += sg * (wt[ku, 0] - wt[ku - uint64(1), 0])
            Ri += sg * (wt[ku, 1] - wt[ku - uint64(1), 1])
            Roi += sg * (wt[ku, 2] - wt[ku - uint64(1), 2])
            kb = k - 1 if i == big else k
        else:
            continue
        kb, Ro, Ri, Roi, po, pi, poi, pmu, anew = upkeep(c, M, kb, redo, Ro, Ri, Roi, S_mu,
                                                          po, pi, poi, pmu)
        if anew:
            Ro, Ri, Roi, S_mu = rest_sums(c, kmax, kb, wt)
            po, pi, poi, pmu = Ro, Ri, Roi, S_mu
    if big >= 0:  # the big box back among the bands: the state is left plain
        _set_big(n, start, seg, wt[:, 0], E[:, 0], np.inf, big)
    stats[2] += draws
    stats[3] += with_big
    close(clock, state, H, T, Tl, Ro, Ri, Roi, S_mu, po, pi, poi, pmu, kmax, kb)
    return code


BAND_RATIO = 1.25  # occupancy bands: k = 1..4 each alone, then this ratio


def bands(N: int) -> np.ndarray:
    """``seg[k]``, the band of class k = 0..N: 0 for the empty boxes, 1..4 for k = 1..4,
    then bands [lo, ceil(1.25 lo))."""
    lo = [1, 2, 3, 4]
    while lo[-1] < N:
        lo.append(max(lo[-1] + 1, int(np.ceil(lo[-1] * BAND_RATIO))))
    return np.searchsorted(lo, np.arange(N + 1), side="right").astype(np.int64)


class Bands(Sampler):
    """The bands sampler (module docstring) for any separable rates.

    State besides the common one (``_sampler.Sampler``): the occupancies ``n`` sorted by
    band (segments from ``bstart``, band ``seg[k]`` of class k; a box is its place in
    ``n``), the band envelopes ``E``, shares ``pa`` and unit tables (``owner``, ``upos``,
    ``nun``, ``C``, ``rho``, ``wu``; one table when ``nq`` is 1), and ``stats`` (table
    builds, band updates, departure draws, hops with a box out of the bands).
    """

    name = "bands"

    def __init__(self, sr, N: int, M: int, n: np.ndarray):
        # one unit table serves both draws when W_in is W_out's shape times a constant
        # (W_in(N), which never acts, then extended by it, as the kernel's sums take it)
        r = sr.iw[1:N].sum() / sr.o[1:N].sum() if N >= 2 else 1.0
        self.nq = 1 if np.allclose(sr.iw[1:N], r * sr.o[1:N], rtol=1e-12, atol=0) else 2
        iw = sr.iw.copy()
        if self.nq == 1:
            iw[N] = r * sr.o[N]
        super().__init__(sr, N, M, n, iw)
        self.n = np.sort(n).astype(np.int32)  # by band: a box is its place (exchangeable)
        self.seg = seg = bands(N)
        G = int(seg[-1])
        self.bstart = np.zeros(G + 2, dtype=np.int64)
        self.bstart[1:] = np.cumsum(np.bincount(seg[n], minlength=G + 1))
        w = np.column_stack((sr.o, iw))
        self.E = np.zeros((G + 1, 4))  # band envelopes of (o, iw) and their inverses
        self.E[1:, :2] = np.maximum.reduceat(w[1:], np.flatnonzero(np.diff(seg)))
        np.divide(1.0, self.E[:, :2], out=self.E[:, 2:], where=self.E[:, :2] > 0)
        Es = self.E[seg, :2]
        # the shares w / E as thresholds of 63-bit uniforms (_rng.SCALE63)
        pa = np.divide(w, Es, out=np.zeros_like(w), where=Es > 0)
        self.pa = (pa * SCALE63).astype(np.uint64)
        # units: the power of two at or above 16 per band (half used at a build)
        U = 1 << int(np.ceil(np.log2(16 * G)))
        self.owner = np.zeros((2, U), dtype=np.int32)
        self.upos = np.zeros(2, dtype=np.int64)
        self.nun = np.zeros((2, G + 1), dtype=np.int64)
        self.C = np.zeros((2, G + 1), dtype=np.int64)
        self.rho = np.zeros((2, G + 1), dtype=np.uint64)
        self.wu = np.zeros(4)
        self.stats = np.zeros(4, dtype=np.int64)

    def _run(self, hops: int, rs: np.ndarray) -> int:
        segments = Segments(self.n, self.bstart, self.seg, self.E, self.pa, self.owner,
                            self.upos, self.nun, self.C, self.rho, self.wu, self.nq, self.down,
                            self.stats)
        return hop_chunk(self.run, self.rates, segments, hops, rs)

    def check(self):
        """The common checks (the designated box: of the top class, the lowest occupied
        one, or the box the tables took out), then: c is the histogram of n, and n holds
        every box in its band's segment, the empty boxes first."""
        super().check()
        n = self.n
        require(np.array_equal(self.c, np.bincount(n, minlength=self.N + 1)), "c is not n's histogram")
        want = np.repeat(np.arange(self.E.shape[0]), np.diff(self.bstart))
        require(np.array_equal(self.seg[n], want) and self.bstart[-1] == self.M,
                "a box is outside its band's segment")
