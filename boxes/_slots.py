"""The slots sampler: labelled boxes and particles, O(1) expected per hop, for W_out and
W_in of the form ``g m^beta`` on m >= 1 with 0 <= beta <= 1.

The boxes are labelled (``n[b]``, the box of every particle, the empty boxes first in a
permutation). A box of weight ``m^beta`` is drawn by rejection under a line ``A + B m``
(the tangent at the mean occupancy of the occupied boxes), sampled exactly as a uniform
occupied box (weight A) or the box of a uniform particle (weight B m). For beta = 0 or 1
the line is the weight itself: no test. Where the arrays a draw reads exceed a core's L2,
each hop prefetches the places the next hop will read first. No box is designated: with
rates at most linear the sums over all boxes keep their precision (``_sums``).

Array indices are cast to uint64 where they are read: numba wraps a negative signed index
around (a shift, a mask and an add per access, and the array's length kept live), an
unsigned one it takes as it is; every index here is >= 0.

Cost: O(1) expected per hop, 2-3 uniforms for beta = 0, 1 (exact) and ~6 for power(0.5)
(acceptance ~0.89 per draw at heavy filling); memory 4(N + 3M) bytes of int32 arrays.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np
from llvmlite import ir
from numba import njit, types, uint64
from numba.core import cgutils
from numba.extending import intrinsic, overload

from ._rng import bits, mul64, peek, uniform
from ._sampler import Sampler, require
from ._sums import close, hop_rate, recount, tick


@intrinsic
def _prefetch(typingctx, arr, i):
    """Ask the CPU to bring ``arr[i]`` into its caches (LLVM's prefetch: no load to wait
    for, no fault on any address, no effect on any value)."""
    def codegen(context, builder, signature, args):
        aryty = signature.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, [args[1]],
                                       wraparound=False)
        i8p, i32 = ir.IntType(8).as_pointer(), ir.IntType(32)
        fn = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32]),
            "llvm.prefetch.p0")
        builder.call(fn, [builder.bitcast(ptr, i8p), i32(0), i32(3), i32(1)])  # read, keep
        return context.get_dummy_value()
    return types.void(arr, i), codegen


@njit(cache=True)
def _swap(perm, pos, a, b):
    """Exchange the places of boxes a and b in ``perm`` (``pos`` its inverse)."""
    au, bu = uint64(a), uint64(b)
    pa, pb = uint64(pos[au]), uint64(pos[bu])
    perm[pa], perm[pb] = b, a
    pos[au], pos[bu] = pos[bu], pos[au]


#: The labelled state of :func:`hop_chunk`: ``n[b]``, ``slot[p]`` (the box of particle p),
#: the particle lists ``nxt``, ``head`` (None where departures are drawn by particle),
#: ``perm``, its inverse ``pos``, the envelope lines ``env``, the shapes ``h_out``, ``h_in``
#: (None where the line is exact) and ``ahead`` (prefetch).
Labels = namedtuple("Labels", "n slot nxt head perm pos env h_out h_in ahead")


def _rejects(h, rs, A, B, n, b):
    """Whether box ``b``, drawn under the line ``A + B m``, is rejected (compiled by
    :func:`_rejects_impl`)."""


@overload(_rejects, inline="always")
def _rejects_impl(h, rs, A, B, n, b):
    """No test where the line is the weight itself (``h`` None: beta = 0, 1), else a
    uniform against ``h(n_b) / (A + B n_b)``: the type decides at compile time."""
    if h is types.none:
        return lambda h, rs, A, B, n, b: False

    def test(h, rs, A, B, n, b):
        nb = n[uint64(b)]
        return not uniform(rs) * (A + B * nb) < h[uint64(nb)]
    return test


def _relabel(head, nxt, slot, iu, ju, j, part):
    """A particle of box ``iu`` now in box ``j`` (compiled by :func:`_relabel_impl`)."""


@overload(_relabel, inline="always")
def _relabel_impl(head, nxt, slot, iu, ju, j, part):
    """Where departures are drawn by box (``head`` an array), the head of box i's list
    moves to box j's; else the drawn particle ``part`` (if one was drawn) is relabelled."""
    if head is types.none:
        def by_particle(head, nxt, slot, iu, ju, j, part):
            if part >= 0:
                slot[uint64(part)] = j
        return by_particle

    def by_box(head, nxt, slot, iu, ju, j, part):
        q = head[iu]
        qu = uint64(q)
        head[iu] = nxt[qu]
        nxt[qu] = head[ju]
        head[ju] = q
        slot[qu] = j
    return by_box


@njit(cache=True)
def hop_chunk(run, rates, labels, hops, rs):
    """Advance ``hops`` hops in place, O(1) expected per hop, for rates whose m-dependence
    on m >= 1 is bounded by a line: W_out(m) = g o1 h_out(m) with h_out(m) <= A_o + B_o m,
    W_in likewise; ``env = (A_o, B_o, A_i, B_i, 1/A_o, 1/B_o, 1/A_i, 1/B_i)`` (0 for 1/0).
    For m^beta, 0 <= beta <= 1, the line is the tangent at the mean occupancy; ``h_out`` or
    ``h_in`` is None where the line is h itself (beta = 0, 1): no test, compiled out.

    Labelled state: ``n[b]`` particles in box b; ``slot[p]`` the box of particle p;
    ``perm`` the boxes with the ``Z = c[0]`` empty ones first (``pos`` its inverse). The
    line A + B n_b is sampled exactly as a uniform occupied box (weight A) or the box of a
    uniform particle (weight B n_b; where A or B is 0, from one 64-bit word, :func:`mul64`),
    a landing box among the empty ones uniformly; the pair
    is kept with probability h(n_i)/(A + B n_i) (times the same for an occupied j) and
    j != i, else redrawn. A hop relabels one particle of box i: the drawn one, or, when
    departures are drawn by box, the head of box i's list (``head[b]``, ``nxt[p]``; None
    otherwise): the particles are exchangeable, only the multiset of ``slot`` matters.
    ``ahead``: prefetch the next hop's first reads, for arrays out of the core's cache.
    ``run``, ``rates`` (``_sums.Run``, ``_sums.Rates``; ``run.state[0]`` unused), ``rs``
    as in ``_fenwick_sampler.hop_chunk``, and ``labels`` (:data:`Labels`), but no box is
    designated (``state[2]`` = -1): the sums are over all boxes. With rates at most
    linear, sum_i o_i sum_j w_j - sum_i o_i w_i keeps all but log2(N / 2) bits (one box
    holding all but M - 1 particles, none empty), and no sum falls far below its peak for
    long (So is N or, for m^beta, within M^(1 - beta) of its largest), so the kernel does
    without the designated box's bookkeeping.
    Returns 0, or -1 on an absorbing state.
    """
    c, acc, clock, state = run
    wt, e_tab, pin_tab, pout_tab, p_e, p_in, p_out, use_mu = rates
    n, slot, nxt, head, perm, pos, env, h_out, h_in, ahead = labels
    M = n.size
    N = slot.size
    A_o, B_o, A_i, B_i = env[0], env[1], env[2], env[3]
    inv = env[4:]  # 1/A_o, 1/B_o, 1/A_i, 1/B_i (0 for a zero weight)
    kmax = state[1]
    H = clock[0]
    T, Tl = clock[1], clock[10]
    So, Si, S_oi, S_mu = clock[2], clock[3], clock[4], clock[5]
    code = 0
    for _ in range(hops):
        Z = c[0]
        Zu = uint64(Z)
        lam, w_empty, a_in, _ = hop_rate(Z, So, Si, S_oi, S_mu, 0.0, 0.0, e_tab[Zu],
                                          pin_tab[Zu], pout_tab[Zu], p_e, p_in, p_out, use_mu)
        if not lam > 0.0:
            code = -1
            break
        occ = M - Z
        W_o = A_o * occ + B_o * N
        W_i = A_i * occ + B_i * N
        # a pair of proposals (i, j), kept with the product of their acceptances and i != j;
        # occupied landing enters with its envelope weight a_in iw(1) W_i >= w_occ so that
        # a rejection restarts the pair without bias (written out: in a helper function
        # numba keeps the arrays' reference counts)
        w_env = a_in * wt[1, 1] * W_i
        while True:
            # departure: a uniform occupied box or the box of a uniform particle; for
            # beta = 0 or 1 (one of the two has no weight) from one word (mul64)
            if B_o == 0.0:
                part = -1
                x, _ = mul64(bits(rs), uint64(occ))
                i = perm[Zu + x]
            elif A_o == 0.0:
                x, _ = mul64(bits(rs), uint64(N))
                part = np.int64(x)
                i = slot[x]
            else:
                u = uniform(rs) * W_o
                if u < A_o * occ:
                    part = -1
                    i = perm[uint64(Z + min(int(u * inv[0]), occ - 1))]
                else:
                    part = min(int((u - A_o * occ) * inv[1]), N - 1)
                    i = slot[uint64(part)]
            u = uniform(rs) * (w_empty + w_env)
            empty = u < w_empty
            if empty:
                j = perm[uint64(min(int(u / w_empty * Z), Z - 1))]
            else:
                if B_i == 0.0:
                    x, _ = mul64(bits(rs), uint64(occ))
                    j = perm[Zu + x]
                elif A_i == 0.0:
                    x, _ = mul64(bits(rs), uint64(N))
                    j = slot[x]
                else:
                    u = uniform(rs) * W_i
                    if u < A_i * occ:
                        j = perm[uint64(Z + min(int(u * inv[2]), occ - 1))]
                    else:
                        j = slot[uint64(min(int((u - A_i * occ) * inv[3]), N - 1))]
            if j == i:
                continue
            if _rejects(h_out, rs, A_o, B_o, n, i):
                continue
            if not empty and _rejects(h_in, rs, A_i, B_i, n, j):
                continue
            break
        if ahead:  # prefetch what the next hop will read first, from its next uniforms and
            # this hop's weights: a guess (the weights change, a rejection draws more) that
            # changes no value (written out: as a helper, numba kept reference counts)
            u1, u2, u3 = peek(rs)
            x = u1 * W_o
            if A_o > 0.0:
                _prefetch(perm, Z + max(min(int(x * inv[0]), occ - 1), 0))
            if B_o > 0.0:
                _prefetch(slot, max(min(int((x - A_o * occ) * inv[1]), N - 1), 0))
            x = u2 * (w_empty + w_env)
            if x < w_empty:
                _prefetch(perm, min(int(x / w_empty * Z), Z - 1))
            else:
                x = u3 * W_i
                if A_i > 0.0:
                    _prefetch(perm, Z + max(min(int(x * inv[2]), occ - 1), 0))
                if B_i > 0.0:
                    _prefetch(slot, max(min(int((x - A_i * occ) * inv[3]), N - 1), 0))
        H += 1.0
        T, Tl = tick(T, Tl, 1.0 / lam)
        iu, ju = uint64(i), uint64(j)
        k = n[iu]
        m = n[ju]
        n[iu] = k - 1
        n[ju] = m + 1
        _relabel(head, nxt, slot, iu, ju, j, part)
        if k == 1:  # box i empties: it joins the empty block at its end
            _swap(perm, pos, i, perm[uint64(Z)])
            Z += 1
        if m == 0:  # box j fills: it leaves the empty block at its end
            _swap(perm, pos, j, perm[uint64(Z - 1)])
        if m == k - 1:
            continue
        kmax = max(kmax, m + 1)
        So, Si, S_oi, S_mu = recount(c, k, m, False, False, H, T, Tl, wt, acc, So, Si, S_oi,
                                      S_mu)
    close(clock, state, H, T, Tl, So, Si, S_oi, S_mu, clock[6], clock[7], clock[8], clock[9],
           kmax, -1)
    return code


PREFETCH_BYTES = 2 ** 20  # prefetch beyond this size of the arrays the draws read (a core's L2)


def exponent(w: np.ndarray) -> float | None:
    """``beta`` when ``w[k] = w[1] k^beta`` for k >= 1 (``w[0]`` ignored), else None; 0 when
    only k = 1 is given."""
    if w.size <= 2:
        return 0.0
    if not (w[1] > 0 and w[2] > 0):
        return None
    beta = float(np.log2(w[2] / w[1]))
    for exact in (0.0, 1.0):  # constant and linear exactly: no rejection test in the kernel
        if abs(beta - exact) < 1e-12:
            beta = exact
    k = np.arange(1, w.size, dtype=float)
    return beta if np.allclose(w[1:], w[1] * k ** beta, rtol=1e-12, atol=0) else None


def exponents(sr) -> tuple[float | None, float | None]:
    """Exponents of W_out and W_in on m >= 1 (:func:`exponent`). W_in(N) never acts (a box
    holding every particle has no other box to receive from), so it is left out."""
    return exponent(sr.o), exponent(sr.iw[:-1])


class Slots(Sampler):
    """The slots sampler (module docstring) for W_out, W_in = g m^beta, 0 <= beta <= 1.

    State besides the common one (``_sampler.Sampler``): ``n[b]``, the box of every particle
    ``slot``, the boxes with the empty ones first ``perm`` and its inverse ``pos``, and,
    when departures are drawn by box (``lists``), each box's particle list
    ``head``/``nxt``; the envelope lines ``env`` (set at each block's start), the shapes
    ``h_out``, ``h_in`` (None where the line is exact) and ``ahead`` (prefetch). No box is
    designated. int32 arrays: the random reads of ``slot`` set the cost at large N.
    """

    name = "slots"

    def __init__(self, sr, N: int, M: int, n: np.ndarray):
        self.beta_out, self.beta_in = exponents(sr)
        iw = sr.iw.copy()
        if N >= 2:  # W_in(N), never acting, by the same shape, as the kernel's sums take it
            iw[N] = iw[1] * float(N) ** self.beta_in
        super().__init__(sr, N, M, n, iw)
        self.n = n.astype(np.int32)
        self.slot = np.repeat(np.arange(M, dtype=np.int32), n)  # particles sorted by box
        self.perm = np.argsort(n > 0, kind="stable").astype(np.int32)
        self.pos = np.empty(M, dtype=np.int32)
        self.pos[self.perm] = np.arange(M, dtype=np.int32)
        # departures drawn by box need the box's particle list to relabel one of them
        self.lists = self.beta_out < 1.0 and (self.beta_out > 0.0 or self.beta_in > 0.0)
        self.head = self.nxt = None
        if self.lists:
            ends = np.cumsum(n)
            self.head = np.where(n > 0, ends - n, -1).astype(np.int32)
            self.nxt = np.arange(1, N + 1, dtype=np.int32)
            self.nxt[ends[n > 0] - 1] = -1  # the last particle of each box
        exact = (0.0, 1.0)  # the kernel's rejection tests, None where h is the line itself
        self.h_out = None if self.beta_out in exact else sr.o / sr.o[1]
        self.h_in = None if self.beta_in in exact else iw / iw[1]
        self.env = np.zeros(8)
        # prefetch the next hop's reads when the arrays the draws read (perm, pos, n, and
        # slot if a draw picks a particle) exceed a core's L2
        drawn = 4 * (3 * M + (N if self.beta_out > 0.0 or self.beta_in > 0.0 else 0))
        self.ahead = drawn > PREFETCH_BYTES

    def _designated(self, kmax: int) -> int:
        return -1  # rates at most linear: the sums over all boxes keep their precision

    def _open(self):
        """The envelopes A + B m of m^beta: tangents at the mean occupancy of the occupied
        boxes."""
        n0 = self.N / (self.M - self.c[0])
        for q, beta in ((0, self.beta_out), (2, self.beta_in)):
            self.env[q: q + 2] = (1.0 - beta) * n0 ** beta, beta * n0 ** (beta - 1.0)
        w = self.env[:4]
        self.env[4:] = np.divide(1.0, w, out=np.zeros(4), where=w > 0)

    def _run(self, hops: int, rs: np.ndarray) -> int:
        labels = Labels(self.n, self.slot, self.nxt, self.head, self.perm, self.pos, self.env,
                        self.h_out, self.h_in, self.ahead)
        return hop_chunk(self.run, self.rates, labels, hops, rs)

    def check(self):
        """The common checks, then the labelled state: c is the histogram of n, every
        particle's box holds it, the empty boxes lead perm and pos inverts it, and each
        box's list holds exactly its particles."""
        super().check()
        require(self.state[2] == -1, "slots designates no box")
        n, M = self.n, self.M
        require(np.array_equal(self.c, np.bincount(n, minlength=self.N + 1)), "c is not n's histogram")
        require(np.array_equal(np.bincount(self.slot, minlength=M), n), "slot disagrees with n")
        require(np.array_equal(self.pos[self.perm], np.arange(M)), "pos does not invert perm")
        Z = self.c[0]
        require(np.all(n[self.perm[:Z]] == 0) and np.all(n[self.perm[Z:]] > 0),
                "the empty boxes do not lead perm")
        if self.lists:
            for b in range(M):
                members, p = [], self.head[b]
                while p >= 0:
                    members.append(p)
                    p = self.nxt[p]
                require(len(members) == n[b] and np.all(self.slot[members] == b),
                        f"box {b}'s list does not hold its particles")
