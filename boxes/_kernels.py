"""Numba kernels of the balls-in-boxes process (validated and documented in gillespie.py).

State: ``c[k]``, the number of boxes holding ``k`` particles (boxes are exchangeable, so
the occupancy histogram is a Markov chain of its own). A hop from a box of class ``k`` to
another box of class ``l`` has rate ``W_out(k) W_in(l)`` per ordered pair of boxes. Rates
are separable: for ``k >= 1``

    W_out(k) = pout[Z] mu^p_out o[k],   W_in(k) = pin[Z] mu^p_in iw[k],   W_in(0) = e[Z] mu^p_e,

with ``Z = c[0]`` and ``mu = 1 / S_mu``, ``S_mu = sum_k c[k] kb[k]``. Three samplers, all
independent of the number of boxes ``M``: ``hop_chunk`` draws classes from a Fenwick tree
over ``k`` holding ``(c[k] o[k], c[k] iw[k])``, O(log k_max) per hop, for any such rates;
``hop_chunk_bands`` keeps the boxes sorted into occupancy bands and draws in O(1) expected
per hop for any such rates (composition-rejection over the bands, a table of equal units);
``hop_chunk_slots`` keeps labelled boxes and particles and draws in O(1) expected per hop
when o and iw are ``m^beta`` with 0 <= beta <= 1 (rejection under a line, exact for
beta = 0, 1).
Uniforms come from :func:`uniform` (xoshiro256**, inlined), seeded from the run's numpy
Generator.

In the hops, an index is cast to uint64 where it is read: numba wraps a negative signed
index around (a shift, a mask and an add per access, and the array's length kept in a
register or reloaded), an unsigned one it takes as it is; every index here is >= 0. The
casts gave 1.25-1.45x to the bands kernel (on top of its draws from 64-bit words, 1.04-1.21x)
and 1.13-1.43x to slots (benchmarks/boxes.md).

Averages are accumulated lazily on two clocks: hops H (the jump chain) and time T (each
state weighted by its mean holding time 1/Lambda, Lambda = total hop rate), so nothing is
done for the classes that do not change. The sum over a block of class k's count,
``sum c[k] dH``, is kept as ``acc[k, 0] + c[k] H``: when c[k] changes by d at clock H,
``acc[k, 0] -= d H``; every term is an integer below 2^53, so those sums are exact. On the
time clock, whose steps can span many decades (a condensate holds for 10^13 times a state
next to it), a change adds c[k] times the time since the class last changed to
``acc[k, 1]`` and keeps that time in ``acc[k, 2:4]``; T is a sum of two doubles
(:func:`_tick`), so each class's integral has round-off error relative to itself, not to T
(the form ``acc - d T`` of the hop clock lost the classes holding < ~1e-13 of the time).
"""
from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import njit, types, uint64
from numba.core import cgutils
from numba.extending import intrinsic, overload


@njit(cache=True, inline="always")
def _rotl(x, k):
    return (x << uint64(k)) | (x >> uint64(64 - k))


@njit(cache=True, inline="always")
def _word(s1):
    """xoshiro256**'s 64-bit output from the state word s[1]."""
    return _rotl(s1 * uint64(5), 7) * uint64(9)


@njit(cache=True, inline="always")
def _unit(w):
    """The 53 high bits of a 64-bit word as a double on [0, 1)."""
    return (w >> uint64(11)) * (1.0 / 9007199254740992.0)


@njit(cache=True, inline="always")
def _out(s1):
    """xoshiro256**'s output from the state word s[1], as a double on [0, 1) (53 bits)."""
    return _unit(_word(s1))


@njit(cache=True, inline="always")
def _step(s0, s1, s2, s3):
    """xoshiro256**'s state transition."""
    t = s1 << uint64(17)
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    return s0, s1, s2, _rotl(s3, 45)


@njit(cache=True, inline="always")
def _bits(s):
    """xoshiro256**'s next 64-bit output (uint64), the state ``s`` advanced in place."""
    s0, s1, s2, s3 = s[0], s[1], s[2], s[3]
    s[0], s[1], s[2], s[3] = _step(s0, s1, s2, s3)
    return _word(s1)


@njit(cache=True, inline="always")
def uniform(s):
    """A uniform double on [0, 1) from the 53 high bits of xoshiro256** (Blackman & Vigna,
    "Scrambled linear pseudorandom number generators", ACM TOMS 47, 36 (2021)), state
    ``s`` (4 uint64, not all zero) advanced in place. Inlined, it costs 1.25 ns on an AMD
    EPYC and 2.4-4.7 ns on an Intel Xeon at 2 GHz, against 5.7 and 8.7-10.1 ns for numba's
    ``Generator.random()`` (a call through the bit generator)."""
    return _unit(_bits(s))


SCALE63 = 9223372036854775808.0  # 2^63: a probability p as the threshold p 2^63 (uint64)


@intrinsic
def _mul64(typingctx, a, b):
    """``(hi, lo)``, the high and low words of the 128-bit product of two uint64. For a
    uniform 64-bit word ``a`` and ``0 < b < 2^63``, ``hi = floor(a b / 2^64)`` is uniform
    on 0..b-1 and ``lo >> 1`` a uniform 63-bit fraction (on a lattice of spacing b / 2^64),
    kept where it is below a threshold ``p SCALE63``: an index and its acceptance test from
    one word, with no conversion between float and int (the bands draws: benchmarks/boxes.md)."""
    def codegen(context, builder, signature, args):
        i64, i128 = ir.IntType(64), ir.IntType(128)
        p = builder.mul(builder.zext(args[0], i128), builder.zext(args[1], i128))
        hi = builder.trunc(builder.lshr(p, ir.Constant(i128, 64)), i64)
        return context.make_tuple(builder, signature.return_type, (hi, builder.trunc(p, i64)))
    return types.UniTuple(types.uint64, 2)(types.uint64, types.uint64), codegen


@njit(cache=True, inline="always")
def _peek(s):
    """The next three uniforms :func:`uniform` will give, the state ``s`` left as it is
    (the output is a function of the state before the step)."""
    s0, s1, s2, s3 = s[0], s[1], s[2], s[3]
    u1 = _out(s1)
    s0, s1, s2, s3 = _step(s0, s1, s2, s3)
    u2 = _out(s1)
    s0, s1, s2, s3 = _step(s0, s1, s2, s3)
    return u1, u2, _out(s1)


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
def build_tree(c, wt, tree, cap):
    """Fill the Fenwick tree (rows 1..cap, which must be zero) from the counts ``c`` and the
    weights ``wt[k] = (o, iw, ...)[k]``; O(cap). Every node up to cap passes its sum on to
    its parent, the nodes above the last class (N < k <= cap, no class of their own)
    included: else the classes under them would be missing from the total."""
    N = c.size - 1
    for k in range(1, cap + 1):
        if k <= N:
            tree[k, 0] += c[k] * wt[k, 0]
            tree[k, 1] += c[k] * wt[k, 1]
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


def _powmu(mu, p):
    """``mu^p`` (compiled by :func:`_powmu_impl`)."""
    return mu ** p


@overload(_powmu)
def _powmu_impl(mu, p):
    """An integer ``0 <= p < 8`` (``gillespie.separable`` gives integral exponents as int)
    by products, any other ``p`` by libm's pow: the type decides at compile time. Branches
    on a float ``p`` kept pow in the hop: ``1 if p == 0 else (mu if p == 1 else mu ** p)``
    was compiled into a pow call whenever p != 1, the test p == 0 made a select after it
    (pow is free of side effects), for each exponent in every hop; for the unbiased model's
    three, 40 % of a slots hop. With pow left on a branch that is never taken, the spills
    around the call still cost ~10 %. Exponents 1 and 0 return mu and 1 before the masked
    products: 1.01-1.16x for the power models (benchmarks/boxes.md)."""
    if isinstance(p, types.Integer):
        def by_products(mu, p):
            if p == 1:  # the power model's (the same branch every hop: predicted)
                return mu
            if p == 0:
                return 1.0
            m2 = mu * mu
            return (mu if p & 1 else 1.0) * (m2 if p & 2 else 1.0) * (m2 * m2 if p & 4 else 1.0)
        return by_products
    return lambda mu, p: mu ** p


@njit(cache=True, inline="always")
def _change(c, cls, d, H, T, Tl, acc):
    """Class ``cls`` gains ``d`` boxes at the clocks H and T + Tl (module docstring)."""
    old = c[cls]
    c[cls] = old + d
    acc[cls, 0] -= d * H
    acc[cls, 1] += old * ((T - acc[cls, 2]) + (Tl - acc[cls, 3]))
    acc[cls, 2] = T
    acc[cls, 3] = Tl


@njit(cache=True, inline="always")
def _tick(T, Tl, dt):
    """``T + Tl`` advanced by ``dt > 0`` as a sum of two doubles (Knuth's TwoSum: the
    rounding error of ``T + dt`` is carried in ``Tl``)."""
    s = T + dt
    b = s - T
    return s, Tl + ((T - (s - b)) + (dt - b))


@njit(cache=True, inline="always")
def _recount(c, k, l, db, lb, H, T, Tl, wt, acc, Ro, Ri, Roi, S_mu):
    """A hop from a k-box to an l-box: classes k, l lose a box, k-1, l+1 gain one. Returns
    the sums updated: ``(Ro, Ri, Roi)`` of ``wt``'s columns (o, iw, o iw) over every box but
    the designated one, whose moves (``db``: it departed, ``lb``: it landed) they leave
    out, and ``S_mu`` (column kb) over all. The kernels keep them in local variables (in an
    array, their stores and reloads cost 15-25 % of a slots hop)."""
    ku, lu = uint64(k), uint64(l)
    kd, lp = ku - uint64(1), lu + uint64(1)
    _change(c, ku, -1, H, T, Tl, acc)
    _change(c, kd, 1, H, T, Tl, acc)
    _change(c, lu, -1, H, T, Tl, acc)
    _change(c, lp, 1, H, T, Tl, acc)
    fk = 0.0 if db else 1.0  # (exact: the sums of the moves not left out)
    fl = 0.0 if lb else 1.0
    return (Ro + (fk * (wt[kd, 0] - wt[ku, 0]) + fl * (wt[lp, 0] - wt[lu, 0])),
            Ri + (fk * (wt[kd, 1] - wt[ku, 1]) + fl * (wt[lp, 1] - wt[lu, 1])),
            Roi + (fk * (wt[kd, 2] - wt[ku, 2]) + fl * (wt[lp, 2] - wt[lu, 2])),
            S_mu + ((wt[kd, 3] - wt[ku, 3]) + (wt[lp, 3] - wt[lu, 3])))


@njit(cache=True, inline="always")
def _designate(c, k, l, kb, down):
    """``(db, lb, kb, kx, redo)`` for a hop from class k to class l (c before it), the
    designated box a box of class ``kb`` (boxes of a class are exchangeable, so which one is
    a label), kept where iw is largest. For iw increasing in m (``down`` False) it is in the
    top class: a departure from kb is the designated box's only when it is the class's last
    box, a landing on kb always is. For iw decreasing it is in the lowest occupied class: a
    departure from kb is its own but from class 1, there only when it is the last box (it
    empties: ``redo``, the class and the sums to be found anew), a landing on kb is its own
    when it is the class's last box, and a box landing in an empty one below kb becomes the
    designated one, the old one joining the others from class ``kx`` (else 0). ``down`` is
    None for the first rule (compiled out: its checks cost bands 2-4 %)."""
    if down is None:
        db = k == kb and c[uint64(k)] == 1
        lb = l == kb
        return db, lb, (k - 1 if db else (l + 1 if lb else kb)), 0, False
    db = k == kb and (k >= 2 or c[1] == 1)
    kb1 = k - 1 if db else kb
    if kb1 == 0:
        return True, False, 0, 0, True
    left = c[uint64(kb1)] - (1 if kb1 == k else 0) + (1 if kb1 == k - 1 else 0)
    if l == kb1 and left == 1:
        return db, True, l + 1, 0, False
    if l == 0 and kb1 >= 2:
        return db, True, 1, kb1, False
    return db, False, kb1, 0, False


@njit(cache=True, inline="always")
def _hop_rate(Z, Ro, Ri, Roi, S_mu, ob, ib, e_Z, pin_Z, pout_Z, p_e, p_in, p_out, use_mu):
    """``(lam, w_empty, a_in, Lp)``: the total hop rate Lambda, the landing weight of the
    empty boxes, the landing factor and ``Lp`` = the landing weight of all boxes but the
    designated one, from the sums ``(Ro, Ri, Roi)`` over those boxes (:func:`_recount`),
    ``S_mu``, the designated box's weights ``(ob, ib)`` and the rate tables' values at
    ``Z`` (numbers, not the tables: with the tables and branches in here, numba kept their
    reference counts in every hop; benchmarks/boxes.md). Without mu (whose exponents are
    then 0) nothing is raised: the products cost 10-25 % of an unbiased or biased hop.

    Lambda / a_out = sum_{i != j} o_i w_j = ob Lp + Ro (w_empty + a_in ib) + a_in (Ro Ri - Roi).
    Every term is >= 0, and where ib is the largest iw (the designated box in the top class
    for iw increasing in m, in the lowest occupied one for iw decreasing), Roi <= ib Ro:
    the last two terms are >= a_in Ro Ri, so the rounding of Ro Ri - Roi is a round-off of
    Lambda. (The same sum over all boxes,
    So (w_empty + a_in Si) - a_in S_oi, cancels when one box holds nearly all the weight.)"""
    a_in, a_out, w_empty = pin_Z, pout_Z, e_Z * Z
    if use_mu:  # (else the exponents are 0)
        mu = 1.0 / S_mu
        a_in *= _powmu(mu, p_in)
        a_out *= _powmu(mu, p_out)
        w_empty *= _powmu(mu, p_e)
    Lp = w_empty + a_in * Ri
    lam = a_out * (ob * Lp + Ro * (w_empty + a_in * ib) + a_in * (Ro * Ri - Roi))
    return lam, w_empty, a_in, Lp


DRIFT = 2.0 ** -10  # a running sum below this share of its peak is summed anew (_stale)


@njit(cache=True, inline="always")
def _stale(Ro, Ri, Roi, S_mu, po, pi, poi, pmu):
    """The running sums' peaks since they were last summed anew, and whether one sum fell
    below ``DRIFT`` of its peak. A sum updated n times carries an error up to ~n 2^-53 of
    its peak (each update's terms are the weights of boxes it holds): it is summed anew
    (:func:`_rest_sums`) before that can exceed ~n 2^-43 of its value."""
    po, pi, poi, pmu = max(po, Ro), max(pi, Ri), max(poi, Roi), max(pmu, S_mu)
    stale = (Ro < DRIFT * po) | (Ri < DRIFT * pi) | (Roi < DRIFT * poi) | (S_mu < DRIFT * pmu)
    return po, pi, poi, pmu, stale


@njit(cache=True, inline="always")
def _lowest(c):
    """The lowest occupied class (k >= 1) of the counts ``c``."""
    k = 1
    while c[k] == 0:
        k += 1
    return k


@njit(cache=True, inline="always")
def _upkeep(c, M, kb, redo, Ro, Ri, Roi, S_mu, po, pi, poi, pmu):
    """The sums after a hop: ``(kb, Ro, Ri, Roi, po, pi, poi, pmu, anew)``. Where the
    designated box emptied (``redo``, :func:`_designate`) it is one of the lowest occupied
    class and the sums are to be summed anew (``anew``), as where one is stale
    (:func:`_stale`); where it holds every particle they are 0."""
    if redo:
        return _lowest(c), Ro, Ri, Roi, po, pi, poi, pmu, True
    if c[0] == M - 1:
        return kb, 0.0, 0.0, 0.0, po, pi, poi, pmu, False
    po, pi, poi, pmu, stale = _stale(Ro, Ri, Roi, S_mu, po, pi, poi, pmu)
    return kb, Ro, Ri, Roi, po, pi, poi, pmu, stale


@njit(cache=True)
def _rest_sums(c, top, kb, wt):
    """``(Ro, Ri, Roi, S_mu)`` summed anew from the classes 0..top, a box of class kb (the
    designated one) left out of the first three."""
    s0 = s1 = s2 = s3 = 0.0
    for k in range(top + 1):
        ku = uint64(k)
        n = c[ku] - (1 if k == kb else 0)
        s0 += n * wt[ku, 0]
        s1 += n * wt[ku, 1]
        s2 += n * wt[ku, 2]
        s3 += c[ku] * wt[ku, 3]
    return s0, s1, s2, s3


@njit(cache=True, inline="always")
def _close(clock, state, H, T, Tl, Ro, Ri, Roi, S_mu, po, pi, poi, pmu, kmax, kb):
    """A kernel's end: the clocks, sums, their peaks, k_max and the designated box's class
    back into ``clock`` and ``state``."""
    clock[0] = H
    clock[1], clock[10] = T, Tl
    clock[2], clock[3], clock[4], clock[5] = Ro, Ri, Roi, S_mu
    clock[6], clock[7], clock[8], clock[9] = po, pi, poi, pmu
    state[1] = kmax
    state[2] = kb


@njit(cache=True)
def _refresh(c, tree, cap, kmax, kb, wt):
    """The sums summed anew (:func:`_rest_sums`), and, with a tree (``cap`` > 0), the tree
    built anew from the boxes but the designated one."""
    if cap > 0:
        tree[: cap + 1] = 0.0
        c[kb] -= 1
        build_tree(c, wt, tree, cap)
        c[kb] += 1
    return _rest_sums(c, kmax, kb, wt)


@njit(cache=True)
def hop_chunk(c, tree, state, wt, e_tab, pin_tab, pout_tab, p_e, p_in, p_out, use_mu, down,
              hops, rs, acc, clock):
    """Advance ``hops`` hops in place.

    ``state`` = [cap, k_max, kb] (int64): tree size (a power of two, grown as classes
    appear), largest class seen and the designated box's class (:func:`_designate`: the
    top class, or the lowest occupied one where iw decreases, ``down``). The tree holds
    the boxes but the designated one; ``wt[k]`` = (o, iw, o iw, kb)[k]. ``clock`` = [hops,
    time, Ro, Ri, Roi, S_mu, the peaks of those four, time's rounding error Tl] (float64):
    the sums of ``wt``'s columns over the same boxes (S_mu over all; :func:`_recount`),
    summed anew with the tree when one falls far below its peak (:func:`_stale`); ``acc``
    (per class) as in the module docstring. A pair is drawn as designated -> other,
    other -> designated or other -> other by their weights (the last redrawn when i == j):
    the self-pairs of a box holding most of the weight are never proposed. ``rs``: the state of
    :func:`uniform`. Returns 0, or -1 if the total rate vanished (absorbing state).
    """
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
        lam, w_empty, a_in, Lp = _hop_rate(Z, Ro, Ri, Roi, S_mu, ob, ib, e_tab[Z], pin_tab[Z],
                                           pout_tab[Z], p_e, p_in, p_out, use_mu)
        if not lam > 0.0:
            code = -1
            break
        w_occ = a_in * Ri
        wA = ob * Lp
        wAB = wA + Ro * a_in * ib
        wall = wAB + Ro * Lp
        while True:  # pair (departure class k, landing class l), rejecting i == j
            u = uniform(rs) * wall
            if u < wA:
                k = kb
            else:
                k = _find(tree, cap, 0, uniform(rs) * tree[cap, 0])
                if k > nmax or c[k] - (1 if k == kb else 0) <= 0:
                    continue
            if wA <= u < wAB:
                l = kb
                break
            x = uniform(rs) * (w_empty + w_occ)
            if x < w_empty:
                l = 0
                break
            l = _find(tree, cap, 1, (x - w_empty) / w_occ * tree[cap, 1])
            if l > nmax or c[l] - (1 if l == kb else 0) <= 0:
                continue
            if u >= wAB and l == k and uniform(rs) * (c[k] - (1 if k == kb else 0)) < 1.0:
                continue
            break
        H += 1.0
        T, Tl = _tick(T, Tl, 1.0 / lam)
        if l == k - 1:  # a k-box became a (k-1)-box and a (k-1)-box a k-box: c unchanged
            continue
        # four class changes; the tree is updated per pair (k, k-1), (l, l+1) along the
        # union of the two Fenwick update paths, but for the designated box
        kmax = max(kmax, l + 1)
        db, lb, kb2, kx, redo = _designate(c, k, l, kb, down)
        Ro, Ri, Roi, S_mu = _recount(c, k, l, db, lb, H, T, Tl, wt, acc, Ro, Ri, Roi, S_mu)
        kb = kb2
        while kmax > cap:  # grow the tree: nodes above the old cap are still zero
            tree[2 * cap, 0] = tree[cap, 0]
            tree[2 * cap, 1] = tree[cap, 1]
            cap *= 2
        if not db:
            _move(tree, cap, k, -wt[k, 0], -wt[k, 1], k - 1, wt[k - 1, 0], wt[k - 1, 1])
        if not lb:
            if l >= 1:
                _move(tree, cap, l, -wt[l, 0], -wt[l, 1], l + 1, wt[l + 1, 0], wt[l + 1, 1])
            else:
                _move(tree, cap, 1, wt[1, 0], wt[1, 1], 1, 0.0, 0.0)
        if kx > 0:  # the designated box before joins the others
            Ro, Ri, Roi = Ro + wt[kx, 0], Ri + wt[kx, 1], Roi + wt[kx, 2]
            _move(tree, cap, kx, wt[kx, 0], wt[kx, 1], 0, 0.0, 0.0)
        kb, Ro, Ri, Roi, po, pi, poi, pmu, anew = _upkeep(c, M, kb, redo, Ro, Ri, Roi, S_mu,
                                                          po, pi, poi, pmu)
        if anew:  # the sums and the tree
            Ro, Ri, Roi, S_mu = _refresh(c, tree, cap, kmax, kb, wt)
            po, pi, poi, pmu = Ro, Ri, Roi, S_mu
    state[0] = cap
    _close(clock, state, H, T, Tl, Ro, Ri, Roi, S_mu, po, pi, poi, pmu, kmax, kb)
    return code


@njit(cache=True)
def _swap(perm, pos, a, b):
    """Exchange the places of boxes a and b in ``perm`` (``pos`` its inverse)."""
    au, bu = uint64(a), uint64(b)
    pa, pb = uint64(pos[au]), uint64(pos[bu])
    perm[pa], perm[pb] = b, a
    pos[au], pos[bu] = pos[bu], pos[au]


@njit(cache=True)
def hop_chunk_slots(c, n, slot, nxt, head, perm, pos, env, ahead, h_out, h_in, wt, e_tab,
                    pin_tab, pout_tab, p_e, p_in, p_out, use_mu, hops, rs, acc, clock, state):
    """Advance ``hops`` hops in place, O(1) expected per hop, for rates whose m-dependence
    on m >= 1 is bounded by a line: W_out(m) = g o1 h_out(m) with h_out(m) <= A_o + B_o m,
    W_in likewise; ``env = (A_o, B_o, A_i, B_i, 1/A_o, 1/B_o, 1/A_i, 1/B_i)`` (0 for 1/0).
    For m^beta, 0 <= beta <= 1, the line is the tangent at the mean occupancy; ``h_out`` or
    ``h_in`` is None where the line is h itself (beta = 0, 1): no test, compiled out.

    Labelled state: ``n[b]`` particles in box b; ``slot[p]`` the box of particle p;
    ``perm`` the boxes with the ``Z = c[0]`` empty ones first (``pos`` its inverse). The
    line A + B n_b is sampled exactly as a uniform occupied box (weight A) or the box of a
    uniform particle (weight B n_b; where A or B is 0, from one 64-bit word, :func:`_mul64`),
    a landing box among the empty ones uniformly; the pair
    is kept with probability h(n_i)/(A + B n_i) (times the same for an occupied j) and
    j != i, else redrawn. A hop relabels one particle of box i: the drawn one, or, when
    departures are drawn by box, the head of box i's list (``head[b]``, ``nxt[p]``; None
    otherwise): the particles are exchangeable, only the multiset of ``slot`` matters.
    ``ahead``: prefetch the next hop's first reads, for arrays out of the core's cache.
    ``clock``, ``state``, ``wt``, ``rs`` as in :func:`hop_chunk` (``state[0]`` unused), but
    no box is designated (``state[2]`` = -1): the sums are over all boxes. With rates at most
    linear, sum_i o_i sum_j w_j - sum_i o_i w_i keeps all but log2(N / 2) bits (one box
    holding all but M - 1 particles, none empty), and no sum falls far below its peak for
    long (So is N or, for m^beta, within M^(1 - beta) of its largest), so the kernel does
    without the designated box's bookkeeping (0.7x measured).
    Returns 0, or -1 on an absorbing state.
    """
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
        lam, w_empty, a_in, _ = _hop_rate(Z, So, Si, S_oi, S_mu, 0.0, 0.0, e_tab[Zu],
                                          pin_tab[Zu], pout_tab[Zu], p_e, p_in, p_out, use_mu)
        if not lam > 0.0:
            code = -1
            break
        occ = M - Z
        W_o = A_o * occ + B_o * N
        W_i = A_i * occ + B_i * N
        # a pair of proposals (i, j), kept with the product of their acceptances and i != j;
        # occupied landing enters with its envelope weight a_in iw(1) W_i >= w_occ so that
        # a rejection restarts the pair without bias (written out: the same draws in a
        # helper function cost ~25 ns a hop)
        w_env = a_in * wt[1, 1] * W_i
        while True:
            # departure: a uniform occupied box or the box of a uniform particle; for
            # beta = 0 or 1 (one of the two has no weight) from one word (_mul64)
            if B_o == 0.0:
                part = -1
                x, _ = _mul64(_bits(rs), uint64(occ))
                i = perm[Zu + x]
            elif A_o == 0.0:
                x, _ = _mul64(_bits(rs), uint64(N))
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
                    x, _ = _mul64(_bits(rs), uint64(occ))
                    j = perm[Zu + x]
                elif A_i == 0.0:
                    x, _ = _mul64(_bits(rs), uint64(N))
                    j = slot[x]
                else:
                    u = uniform(rs) * W_i
                    if u < A_i * occ:
                        j = perm[uint64(Z + min(int(u * inv[2]), occ - 1))]
                    else:
                        j = slot[uint64(min(int((u - A_i * occ) * inv[3]), N - 1))]
            if j == i:
                continue
            if h_out is not None:
                ni = n[uint64(i)]
                if not uniform(rs) * (A_o + B_o * ni) < h_out[uint64(ni)]:
                    continue
            if h_in is not None and not empty:
                nj = n[uint64(j)]
                if not uniform(rs) * (A_i + B_i * nj) < h_in[uint64(nj)]:
                    continue
            break
        if ahead:  # prefetch what the next hop will read first, from its next uniforms and
            # this hop's weights: a guess (the weights change, a rejection draws more) that
            # changes no value (written out: as a helper, numba kept reference counts)
            u1, u2, u3 = _peek(rs)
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
        T, Tl = _tick(T, Tl, 1.0 / lam)
        iu, ju = uint64(i), uint64(j)
        k = n[iu]
        m = n[ju]
        n[iu] = k - 1
        n[ju] = m + 1
        if head is not None:
            q = head[iu]
            qu = uint64(q)
            head[iu] = nxt[qu]
            nxt[qu] = head[ju]
            head[ju] = q
            slot[qu] = j
        elif part >= 0:
            slot[uint64(part)] = j
        if k == 1:  # box i empties: it joins the empty block at its end
            _swap(perm, pos, i, perm[uint64(Z)])
            Z += 1
        if m == 0:  # box j fills: it leaves the empty block at its end
            _swap(perm, pos, j, perm[uint64(Z - 1)])
        if m == k - 1:
            continue
        kmax = max(kmax, m + 1)
        So, Si, S_oi, S_mu = _recount(c, k, m, False, False, H, T, Tl, wt, acc, So, Si, S_oi,
                                      S_mu)
    _close(clock, state, H, T, Tl, So, Si, S_oi, S_mu, clock[6], clock[7], clock[8], clock[9],
           kmax, -1)
    return code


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


@njit(cache=True)
def hop_chunk_bands(c, n, start, seg, E, pa, owner, upos, nun, C, rho, wu, nq, wt, e_tab,
                    pin_tab, pout_tab, p_e, p_in, p_out, use_mu, down, hops, rs, acc, clock,
                    state, stats):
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
    band and the box in it, if any, with ``pa`` (another word, :func:`_mul64`; ``rho`` and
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
    the call. The big box is the designated one of the sums (:func:`_recount`); without
    one, the designated box is in the top class or, where iw decreases (``down``), the
    lowest occupied one (:func:`_designate`), set there at every build.
    ``stats`` += (table builds, band updates, departure draws, hops with a big box).
    ``clock``, ``state``, ``wt``, ``rs`` as in :func:`hop_chunk` (``state[0]`` unused).
    Returns 0, or -1 on an absorbing state. The table upkeep is written out in the loop, one
    block for builds and updates (helpers taking the arrays cost their reference counts,
    ~75 ns a call, where updates are frequent: benchmarks/boxes.md); it also runs after the
    last hop, so the tables a call leaves match its state.
    """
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
                    top = _lowest(c)
                else:
                    top = kmax
                    while c[top] == 0:
                        top -= 1
                if top != kb:  # the designated box: the big one, or one of the top class
                    kb = top
                    Ro, Ri, Roi, S_mu = _rest_sums(c, kmax, kb, wt)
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
        lam, w_empty, a_in, Lp = _hop_rate(Z, Ro, Ri, Roi, S_mu, ob, ib, e_tab[Zu], pin_tab[Zu],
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
            else:  # (the two draws written out: one try as an inlined helper, 0.27-0.39x)
                while True:  # departure: a unit, a slot of its band, the box's share
                    draws += 1
                    un, lo1 = _mul64(_bits(rs), nu_o)
                    g = uint64(owner[0, un])
                    q, lo = _mul64(_bits(rs), uint64(C[0, g]))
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
                    un, lo1 = _mul64(_bits(rs), nu_i)
                    g = uint64(owner[qu, un])
                    q, lo = _mul64(_bits(rs), uint64(C[qu, g]))
                    if q < uint64(start[g + uint64(1)] - start[g]) and (
                            (lo1 >> uint64(1)) < rho[qu, g]):
                        ju = uint64(start[g]) + q
                        if (lo >> uint64(1)) < pa[uint64(n[ju]), 1]:
                            j = np.int64(ju)
                            break
            if j != i:
                break
        H += 1.0
        T, Tl = _tick(T, Tl, 1.0 / lam)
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
                db, lb, kb2, kx, redo = _designate(c, k, m, kb, down)
            Ro, Ri, Roi, S_mu = _recount(c, k, m, db, lb, H, T, Tl, wt, acc, Ro, Ri, Roi, S_mu)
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
        kb, Ro, Ri, Roi, po, pi, poi, pmu, anew = _upkeep(c, M, kb, redo, Ro, Ri, Roi, S_mu,
                                                          po, pi, poi, pmu)
        if anew:
            Ro, Ri, Roi, S_mu = _rest_sums(c, kmax, kb, wt)
            po, pi, poi, pmu = Ro, Ri, Roi, S_mu
    if big >= 0:  # the big box back among the bands: the state is left plain
        _set_big(n, start, seg, wt[:, 0], E[:, 0], np.inf, big)
    stats[2] += draws
    stats[3] += with_big
    _close(clock, state, H, T, Tl, Ro, Ri, Roi, S_mu, po, pi, poi, pmu, kmax, kb)
    return code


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
