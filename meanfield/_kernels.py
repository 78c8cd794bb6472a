"""Numba kernels of the mean-field model: plain arrays in, outputs written in place.

The validated, documented API is in :mod:`granukin.meanfield.particles` and
:mod:`granukin.meanfield.fokker_planck`; these functions assume valid input.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def linear_force(v, gamma, out):
    """out_i = (1/N) sum_j -gamma (v_i - v_j) = -gamma (v_i - mean v). O(N)."""
    n = v.size
    m = 0.0
    for i in range(n):
        m += v[i]
    m /= n
    for i in range(n):
        out[i] = -gamma * (v[i] - m)


@njit(cache=True)
def _binomial(n, k):
    c = 1.0
    for j in range(k):
        c = c * (n - j) / (j + 1)
    return c


@njit(cache=True)
def sorted_force(v, order, u_c, inner, outer, out):
    """out_i = (1/N) sum_j g(v_i - v_j) for g(u) = -sign(u) sum_k c_k |u|^k, exactly.

    ``order`` sorts ``v``; c = ``inner`` for |u| < u_c and ``outer`` beyond (both of
    length K + 1). With prefix sums S_l of w^l over the sorted velocities w, each of the
    four groups of partners (below or above v_i, nearer or farther than u_c) contributes
    sum_k c_k sum_l binom(k, l) (+-w_i)^(k-l) (-+1)^l (S_l[b] - S_l[a]), and the group
    boundaries move monotonically with i (two pointers): O(N K^2) after the sort. Ties
    (u = 0, where g = 0) are taken out of the constant term c_0 (a sign(u) part of g).
    """
    n = v.size
    kk = inner.size
    w = np.empty(n)
    sign_term = inner[0] != 0.0  # only a sign(u) part of g near u = 0 needs the ties
    # sorted v, for the ties: they are judged on v itself, centring may merge distinct values
    vs = np.empty(n if sign_term else 0)
    shift = 0.0
    for i in range(n):
        shift += v[i]
    shift /= n  # centring keeps the prefix sums small: less cancellation
    for i in range(n):
        w[i] = v[order[i]] - shift
        if sign_term:
            vs[i] = v[order[i]]
    s = np.zeros((n + 1, kk))  # s[m, l] = sum_{j < m} w_j^l
    for i in range(n):
        p = 1.0
        for l in range(kk):
            s[i + 1, l] = s[i, l] + p
            p *= w[i]
    binom = np.zeros((kk, kk))
    for k in range(kk):
        for l in range(k + 1):
            binom[k, l] = _binomial(k, l)
    pw = np.empty(kk)  # wi^e
    mw = np.empty(kk)  # (-wi)^e
    lo = 0  # first j with w_i - w_j < u_c
    hi = 0  # first j with w_j - w_i >= u_c
    tie_lo = 0  # first j with w_j == w_i
    tie_hi = 0  # first j with w_j > w_i
    for i in range(n):
        wi = w[i]
        while w[lo] <= wi - u_c:
            lo += 1
        if hi < i + 1:
            hi = i + 1
        while hi < n and w[hi] - wi < u_c:
            hi += 1
        if sign_term:
            while vs[tie_lo] < vs[i]:
                tie_lo += 1
            if tie_hi < i + 1:
                tie_hi = i + 1
            while tie_hi < n and vs[tie_hi] == vs[i]:
                tie_hi += 1
        pw[0] = 1.0
        mw[0] = 1.0
        for e in range(1, kk):
            pw[e] = pw[e - 1] * wi
            mw[e] = -mw[e - 1] * wi
        total = 0.0
        # partners below (u = wi - wj > 0, g = -poly(u)) and above (u < 0, g = +poly(|u|)):
        # (wi - wj)^k = sum_l binom(k,l) wi^(k-l) (-wj)^l, (wj - wi)^k = sum_l binom(k,l) (-wi)^(k-l) wj^l
        for k in range(kk):
            cin = inner[k]
            cout = outer[k]
            if cin == 0.0 and cout == 0.0:
                continue
            below_far = 0.0
            below_near = 0.0
            above_near = 0.0
            above_far = 0.0
            sign = 1.0
            for l in range(k + 1):
                cb = binom[k, l] * pw[k - l] * sign
                ca = binom[k, l] * mw[k - l]
                sign = -sign
                below_far += cb * (s[lo, l] - s[0, l])
                below_near += cb * (s[i, l] - s[lo, l])
                above_near += ca * (s[hi, l] - s[i + 1, l])
                above_far += ca * (s[n, l] - s[hi, l])
            total += -cout * below_far - cin * below_near + cin * above_near + cout * above_far
        if sign_term:  # tied partners have u = 0 and g(0) = 0, but the |u|^0 term counted them
            total += inner[0] * ((i - tie_lo) - (tie_hi - 1 - i))
        out[order[i]] = total / n


@njit(cache=True)
def deposit(v, lo, delta, rho):
    """Cloud-in-cell: rho[m] += (1/N) times the linear-interpolation weight of v_i at node m."""
    rho[:] = 0.0
    n = v.size
    last = rho.size - 1
    for i in range(n):
        x = (v[i] - lo) / delta
        m = min(int(math.floor(x)), last - 1)
        f = x - m
        rho[m] += (1.0 - f) / n
        rho[m + 1] += f / n


@njit(cache=True)
def interpolate(v, lo, delta, field, out):
    """out_i = field linearly interpolated at v_i (the transpose of :func:`deposit`)."""
    last = field.size - 1
    for i in range(v.size):
        x = (v[i] - lo) / delta
        m = min(int(math.floor(x)), last - 1)
        f = x - m
        out[i] = (1.0 - f) * field[m] + f * field[m + 1]


@njit(cache=True)
def axpy(y, a, x, out):
    """out = y + a x (the stage of the explicit force step)."""
    for i in range(y.size):
        out[i] = y[i] + a * x[i]


@njit(cache=True)
def relax_to_mean(v, c):
    """v <- mean + c (v - mean): the exact flow of the linear mean-field force."""
    n = v.size
    m = 0.0
    for i in range(n):
        m += v[i]
    m /= n
    for i in range(n):
        v[i] = m + c * (v[i] - m)


@njit(cache=True)
def ou_given(v, a, s, xi):
    """v <- a v + s xi with the given standard normals ``xi`` (coupled-path tests)."""
    for i in range(v.size):
        v[i] = a * v[i] + s * xi[i]


@njit(cache=True)
def bernoulli(w):
    """B(w) = w / (e^w - 1), B(0) = 1 (the Chang-Cooper / Scharfetter-Gummel weight)."""
    if abs(w) < 1e-8:
        return 1.0 - 0.5 * w
    return w / math.expm1(w)


@njit(cache=True)
def implicit_fp_step(p, drift_faces, diff, delta, dt, out):
    """One backward-Euler step of dP/dt = -dJ/dv on the cells, zero flux at both ends.

    Face flux (Chang-Cooper / Scharfetter-Gummel): with w = A delta / D at face i + 1/2,
    J = (D / delta) (B(-w) P_i - B(w) P_{i+1}), exact for a constant drift A and giving
    P_{i+1} / P_i = exp(w) where J = 0. The matrix I - dt L has non-positive
    off-diagonals and unit column sums, so P stays >= 0 and sum P delta is conserved to
    round-off. Solved by the Thomas algorithm (stable: column diagonally dominant).
    ``drift_faces`` has the M - 1 interior faces.
    """
    m = p.size
    alpha = np.empty(m - 1)
    beta = np.empty(m - 1)
    for f in range(m - 1):
        w = drift_faces[f] * delta / diff
        alpha[f] = diff / delta * bernoulli(-w)
        beta[f] = diff / delta * bernoulli(w)
    r = dt / delta
    cprime = np.empty(m)
    dprime = np.empty(m)
    for i in range(m):
        diag = 1.0
        if i < m - 1:
            diag += r * alpha[i]
        if i > 0:
            diag += r * beta[i - 1]
        lower = -r * alpha[i - 1] if i > 0 else 0.0
        upper = -r * beta[i] if i < m - 1 else 0.0
        if i == 0:
            denom = diag
            dprime[i] = p[i] / denom
        else:
            denom = diag - lower * cprime[i - 1]
            dprime[i] = (p[i] - lower * dprime[i - 1]) / denom
        cprime[i] = upper / denom
    out[m - 1] = dprime[m - 1]
    for i in range(m - 2, -1, -1):
        out[i] = dprime[i] - cprime[i] * out[i + 1]


@njit(cache=True)
def sorted_exponentials(v, order, u_c, s_nodes, c_nodes, out):
    """out_i += (1/N) sum_k c_k (sum_{w_j <= w_i - u_c} e^{-s_k (w_i - w_j)}
    - sum_{w_j >= w_i + u_c} e^{-s_k (w_j - w_i)}), w the sorted v.

    The exponential part of a power law |u|^p split by :func:`granukin.meanfield.particles.power_split`.
    Per node one forward and one backward pass with the running sums
    E_m = sum_{j <= m} e^{-s (w_m - w_j)} = 1 + e^{-s (w_m - w_{m-1})} E_{m-1} (all exponents
    <= 0: no overflow), and the far-partner boundary moving monotonically: O(N) per node.
    """
    n = v.size
    w = np.empty(n)
    for i in range(n):
        w[i] = v[order[i]]
    acc = np.zeros(n)
    for k in range(s_nodes.size):
        s = s_nodes[k]
        c = c_nodes[k]
        m = -1  # last j with w_i - w_j >= u_c
        e = 0.0
        for i in range(n):
            while m + 1 < i and w[i] - w[m + 1] >= u_c:
                e = 1.0 + (math.exp(-s * (w[m + 1] - w[m])) * e if m >= 0 else 0.0)
                m += 1
            if m >= 0:
                acc[i] += c * math.exp(-s * (w[i] - w[m])) * e
        m = n  # first j with w_j - w_i >= u_c
        e = 0.0
        for i in range(n - 1, -1, -1):
            while m - 1 > i and w[m - 1] - w[i] >= u_c:
                e = 1.0 + (math.exp(-s * (w[m] - w[m - 1])) * e if m < n else 0.0)
                m -= 1
            if m < n:
                acc[i] -= c * math.exp(-s * (w[m] - w[i])) * e
    for i in range(n):
        out[order[i]] += acc[i] / n
