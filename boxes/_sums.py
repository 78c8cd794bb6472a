"""What the three samplers share: the rates' separable form, the total hop rate from
running sums, the designated box, and the averages on two clocks.

State: ``c[k]``, the number of boxes holding ``k`` particles (boxes are exchangeable, so
the occupancy histogram is a Markov chain of its own). A hop from a box of class ``k`` to
another box of class ``l`` has rate ``W_out(k) W_in(l)`` per ordered pair of boxes. Rates
are separable: for ``k >= 1``

    W_out(k) = pout[Z] mu^p_out o[k],   W_in(k) = pin[Z] mu^p_in iw[k],   W_in(0) = e[Z] mu^p_e,

with ``Z = c[0]`` and ``mu = 1 / S_mu``, ``S_mu = sum_k c[k] kb[k]``; ``wt[k]`` holds
``(o, iw, o iw, kb)[k]``.

The total hop rate Lambda (:func:`hop_rate`) comes from running sums of ``wt``'s columns
over every box but a designated one (:func:`designate`), updated per hop
(:func:`recount`) and summed anew (:func:`rest_sums`, O(k_max)) when one falls below
``DRIFT`` of its peak (:func:`upkeep`): a sum updated n times carries an error up to
~n 2^-53 of its largest value.

Averages are accumulated lazily on two clocks: hops H (the jump chain) and time T (each
state weighted by its mean holding time 1/Lambda), so nothing is done for the classes
that do not change. The sum over a block of class k's count, ``sum c[k] dH``, is kept as
``acc[k, 0] + c[k] H``: when c[k] changes by d at clock H, ``acc[k, 0] -= d H``; every
term is an integer below 2^53, so those sums are exact. On the time clock, whose steps can
span many decades (a condensate holds for 10^13 times a state next to it), a change adds
c[k] times the time since the class last changed to ``acc[k, 1]`` and keeps that time in
``acc[k, 2:4]``; T is a sum of two doubles (:func:`tick`), so each class's integral has
round-off error relative to itself, not to T (the form ``acc - d T`` of the hop clock
would lose the classes holding < ~1e-13 of the time).

Cost: O(1) per hop, inlined into the samplers' loops: four class changes, a dozen flops
for Lambda, mu^p by products for the integral powers (:func:`powmu`); O(k_max) for a sum
summed anew, which a stable run needs rarely.
"""
from __future__ import annotations

from collections import namedtuple

from numba import njit, types, uint64
from numba.extending import overload

#: The state every kernel advances: ``c[k]`` (boxes of class k), ``acc`` (per class: the
#: two clocks, module docstring), ``clock`` (hops, time, the running sums Ro, Ri, Roi, S_mu,
#: their peaks, time's rounding error Tl) and ``state`` (tree size, k_max, the designated
#: box's class).
Run = namedtuple("Run", "c acc clock state")

#: The rates as the kernels take them (module docstring): ``wt[k] = (o, iw, o iw, kb)[k]``,
#: the tables at Z empty boxes ``e``, ``pin``, ``pout``, the powers of mu ``p_e``, ``p_in``,
#: ``p_out`` and whether mu is used at all.
Rates = namedtuple("Rates", "wt e pin pout p_e p_in p_out use_mu")


def powmu(mu, p):
    """``mu^p`` (compiled by :func:`_powmu_impl`)."""
    return mu ** p


@overload(powmu)
def _powmu_impl(mu, p):
    """An integer ``0 <= p < 8`` (``gillespie.separable`` gives integral exponents as int)
    by at most three products, any other ``p`` by libm's pow: the type decides at compile
    time, so no pow call (nor the spills around one) is left in the hop for integral
    exponents (a branch on a float ``p`` is compiled into a pow call and a select after
    it). Exponents 1 and 0 return mu and 1 before the masked products."""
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
def tick(T, Tl, dt):
    """``T + Tl`` advanced by ``dt > 0`` as a sum of two doubles (Knuth's TwoSum: the
    rounding error of ``T + dt`` is carried in ``Tl``)."""
    s = T + dt
    b = s - T
    return s, Tl + ((T - (s - b)) + (dt - b))


@njit(cache=True, inline="always")
def recount(c, k, l, db, lb, H, T, Tl, wt, acc, Ro, Ri, Roi, S_mu):
    """A hop from a k-box to an l-box: classes k, l lose a box, k-1, l+1 gain one. Returns
    the sums updated: ``(Ro, Ri, Roi)`` of ``wt``'s columns (o, iw, o iw) over every box but
    the designated one, whose moves (``db``: it departed, ``lb``: it landed) they leave
    out, and ``S_mu`` (column kb) over all. The kernels keep them in local variables, in
    registers (in an array, each hop would store and reload them)."""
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
def designate(c, k, l, kb, down):
    """``(db, lb, kb, kx, redo)`` for a hop from class k to class l (c before it), the
    designated box a box of class ``kb`` (boxes of a class are exchangeable, so which one is
    a label), kept where iw is largest. For iw increasing in m (``down`` False) it is in the
    top class: a departure from kb is the designated box's only when it is the class's last
    box, a landing on kb always is. For iw decreasing it is in the lowest occupied class: a
    departure from kb is its own but from class 1, there only when it is the last box (it
    empties: ``redo``, the class and the sums to be found anew), a landing on kb is its own
    when it is the class's last box, and a box landing in an empty one below kb becomes the
    designated one, the old one joining the others from class ``kx`` (else 0). ``down`` is
    None for the first rule (its checks then compiled out)."""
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
def hop_rate(Z, Ro, Ri, Roi, S_mu, ob, ib, e_Z, pin_Z, pout_Z, p_e, p_in, p_out, use_mu):
    """``(lam, w_empty, a_in, Lp)``: the total hop rate Lambda, the landing weight of the
    empty boxes, the landing factor and ``Lp`` = the landing weight of all boxes but the
    designated one, from the sums ``(Ro, Ri, Roi)`` over those boxes (:func:`recount`),
    ``S_mu``, the designated box's weights ``(ob, ib)`` and the rate tables' values at
    ``Z`` (numbers, not the tables: with the tables and branches in here, numba keeps
    their reference counts in every hop). Without mu (whose exponents are then 0) nothing
    is raised. A dozen flops.

    Lambda / a_out = sum_{i != j} o_i w_j = ob Lp + Ro (w_empty + a_in ib) + a_in (Ro Ri - Roi).
    Every term is >= 0, and where ib is the largest iw (the designated box in the top class
    for iw increasing in m, in the lowest occupied one for iw decreasing), Roi <= ib Ro:
    the last two terms are >= a_in Ro Ri, so the rounding of Ro Ri - Roi is a round-off of
    Lambda. (The same sum over all boxes,
    So (w_empty + a_in Si) - a_in S_oi, cancels when one box holds nearly all the weight.)"""
    a_in, a_out, w_empty = pin_Z, pout_Z, e_Z * Z
    if use_mu:  # (else the exponents are 0)
        mu = 1.0 / S_mu
        a_in *= powmu(mu, p_in)
        a_out *= powmu(mu, p_out)
        w_empty *= powmu(mu, p_e)
    Lp = w_empty + a_in * Ri
    lam = a_out * (ob * Lp + Ro * (w_empty + a_in * ib) + a_in * (Ro * Ri - Roi))
    return lam, w_empty, a_in, Lp


DRIFT = 2.0 ** -10  # a running sum below this share of its peak is summed anew (_stale)


@njit(cache=True, inline="always")
def _stale(Ro, Ri, Roi, S_mu, po, pi, poi, pmu):
    """The running sums' peaks since they were last summed anew, and whether one sum fell
    below ``DRIFT`` of its peak. A sum updated n times carries an error up to ~n 2^-53 of
    its peak (each update's terms are the weights of boxes it holds): it is summed anew
    (:func:`rest_sums`) before that can exceed ~n 2^-43 of its value."""
    po, pi, poi, pmu = max(po, Ro), max(pi, Ri), max(poi, Roi), max(pmu, S_mu)
    stale = (Ro < DRIFT * po) | (Ri < DRIFT * pi) | (Roi < DRIFT * poi) | (S_mu < DRIFT * pmu)
    return po, pi, poi, pmu, stale


@njit(cache=True, inline="always")
def lowest(c):
    """The lowest occupied class (k >= 1) of the counts ``c``."""
    k = 1
    while c[k] == 0:
        k += 1
    return k


@njit(cache=True, inline="always")
def upkeep(c, M, kb, redo, Ro, Ri, Roi, S_mu, po, pi, poi, pmu):
    """The sums after a hop: ``(kb, Ro, Ri, Roi, po, pi, poi, pmu, anew)``. Where the
    designated box emptied (``redo``, :func:`designate`) it is one of the lowest occupied
    class and the sums are to be summed anew (``anew``), as where one is stale
    (:func:`_stale`); where it holds every particle they are 0."""
    if redo:
        return lowest(c), Ro, Ri, Roi, po, pi, poi, pmu, True
    if c[0] == M - 1:
        return kb, 0.0, 0.0, 0.0, po, pi, poi, pmu, False
    po, pi, poi, pmu, stale = _stale(Ro, Ri, Roi, S_mu, po, pi, poi, pmu)
    return kb, Ro, Ri, Roi, po, pi, poi, pmu, stale


@njit(cache=True)
def rest_sums(c, top, kb, wt):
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
def close(clock, state, H, T, Tl, Ro, Ri, Roi, S_mu, po, pi, poi, pmu, kmax, kb):
    """A kernel's end: the clocks, sums, their peaks, k_max and the designated box's class
    back into ``clock`` and ``state``."""
    clock[0] = H
    clock[1], clock[10] = T, Tl
    clock[2], clock[3], clock[4], clock[5] = Ro, Ri, Roi, S_mu
    clock[6], clock[7], clock[8], clock[9] = po, pi, poi, pmu
    state[1] = kmax
    state[2] = kb
