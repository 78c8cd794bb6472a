"""Pure functions of one configuration of the particle models (paper sections II and III):
positions ``x`` of shape (N,) (the ring) or (N, d) (the Bird process) on a torus of side L,
velocities ``v`` of the same shape. Nothing here keeps state or draws random numbers; the
observers of :mod:`granukin.langevin.spatial.observers` average these over the samples of a run.

* :func:`correlation_integral` C(R) (eq. co_fun; ordered pairs i != j, minimum image) on a
  grid of R (:func:`log_grid`), from :func:`pair_counts`: O(N log N) per configuration in
  1D (sorting), cell lists in 2D/3D, never all pairs; :func:`fit_d2` the correlation
  dimension d2, the slope of log C against log R over a stated or detected range.
* :func:`box_counts` the occupancies m_j of M equal boxes (the grid :func:`box_grid`,
  k_1 x ... x k_d = M as close to cubic as M's divisors allow, so M need not be a d-th
  power: the paper's M = 3200 in 2D); :func:`entropy_h` h_M = -sum_j (m_j/N) log(m_j/N)
  and :func:`entropy_uniform` its exact expectation for N independent uniform particles;
  :func:`density_pdf_uniform` the homogeneous f_M(m) (binomial, and Poisson(N/M)).
* :func:`box_temperature` T_M(m) per occupied box, about the box's own mean or about zero.
* :func:`neighbour_counts` the number of others within radius R of each particle (the
  restricted velocity pdfs of Fig. 20).
* :func:`sonine_a2` a2 = d <|v|^4> / ((d+2) <|v|^2>^2) - 1, 0 for a Maxwellian.
"""
from __future__ import annotations

import math

import numpy as np

from .. import _spatial_kernels as SK
from ..params import ParameterError


def as_points(x) -> np.ndarray:
    """Positions as a float (N, d) array ((N,) becomes (N, 1))."""
    x = np.asarray(x, dtype=float)
    return x[:, None] if x.ndim == 1 else x


def log_grid(R_min: float, R_max: float, points: int) -> np.ndarray:
    """``points`` radii evenly spaced in log R from R_min to R_max."""
    if not 0 < R_min < R_max:
        raise ParameterError(f"R_min = {R_min!r}, R_max = {R_max!r}: need 0 < R_min < R_max")
    return np.geomspace(R_min, R_max, points)


def _cells(L: float, d: int, N: int, R: float) -> int:
    """Cells per side for radius R: side >= R, about one particle per cell at most."""
    n = min(int(math.floor(L / R)), max(1, int(math.floor(N ** (1.0 / d) + 1e-9))))
    return n if n >= 3 else 1


def pair_counts(x, L: float, R) -> np.ndarray:
    """Number of unordered pairs closer than each R_k (minimum image), R ascending.

    1D: sort the folded positions, then for each R one searchsorted over the positions
    continued by one period (O(K N log N)). 2D/3D: a cell list of side >= R_max
    (O(N (1 + n R_max^d)), n = N/L^d).
    """
    x = as_points(x)
    R = np.asarray(R, dtype=float)
    N, d = x.shape
    if d == 1:
        xs = np.sort(np.mod(x[:, 0], L))
        ext = np.concatenate([xs, xs + L])
        counts = np.empty(R.size, np.int64)
        for k, Rk in enumerate(R):
            if Rk > L / 2:  # every minimum-image distance is <= L/2
                counts[k] = N * (N - 1) // 2
                continue
            # j ahead of i (cyclically) with 0 <= x_j - x_i < R: each close pair once
            ahead = np.searchsorted(ext, xs + Rk, side="left") - np.arange(1, N + 1)
            counts[k] = int(np.minimum(ahead, N - 1).sum())
        return counts
    R2 = R * R
    return np.cumsum(SK.pair_histogram(x, float(L), R2, _cells(L, d, N, float(R[-1]))))


def correlation_integral(x, L: float, R) -> np.ndarray:
    """C(R_k): the fraction of ordered pairs i != j closer than R_k (eq. co_fun without the
    diagonal i = j; minimum image). ``x`` (N,) or (N, d), ``R`` ascending."""
    N = as_points(x).shape[0]
    return 2.0 * pair_counts(x, L, R) / (N * (N - 1.0))


def fit_d2(R, C, fit_range=None, min_decades: float = 1.0, R_floor: float = 0.0):
    """Correlation dimension: the least-squares slope of log C against log R.

    ``fit_range = (R_lo, R_hi)`` uses the grid points inside it; ``None`` detects it: among
    windows of consecutive grid points with C > 0 spanning at least ``min_decades``
    decades (or the whole usable grid if shorter) and starting at R >= ``R_floor``, the
    one whose points lie closest to a straight line (smallest RMS residual). The Bird
    process passes R_floor = l: no fractal scaling is expected below the collision range
    (paper section III). Returns ``(d2, (R_lo, R_hi))``.
    """
    R = np.asarray(R, dtype=float)
    C = np.asarray(C, dtype=float)
    ok = (C > 0) & ((R >= R_floor) | (fit_range is not None))
    lr, lc = np.log(R[ok]), np.log(C[ok])
    if fit_range is not None:
        sel = (R[ok] >= fit_range[0]) & (R[ok] <= fit_range[1])
        if sel.sum() < 2:
            raise ParameterError(f"fit_range = {tuple(fit_range)}: fewer than 2 grid points with C > 0")
        slope = np.polyfit(lr[sel], lc[sel], 1)[0]
        return float(slope), (float(R[ok][sel][0]), float(R[ok][sel][-1]))
    n = lr.size
    if n < 2:
        return float("nan"), (float("nan"), float("nan"))
    span = min_decades * math.log(10.0)
    windows = [(a, int(np.searchsorted(lr, lr[a] + span - 1e-12))) for a in range(n)]
    windows = [(a, b) for a, b in windows if b < n] or [(0, n - 1)]
    best = None
    for a, b in windows:
        p = np.polyfit(lr[a:b + 1], lc[a:b + 1], 1)
        rms = float(np.sqrt(np.mean((np.polyval(p, lr[a:b + 1]) - lc[a:b + 1]) ** 2)))
        if best is None or rms < best[0]:
            best = (rms, p[0], a, b)
    _, slope, a, b = best
    return float(slope), (float(math.exp(lr[a])), float(math.exp(lr[b])))


def box_grid(M: int, d: int) -> tuple[int, ...]:
    """Boxes per side (k_1, ..., k_d) with product M, as close to equal as the divisors of
    M allow (largest first)."""
    if M < 1:
        raise ParameterError(f"M = {M!r}: must be an integer >= 1")
    if d == 1:
        return (M,)
    best = None
    for k in range(1, M + 1):
        if M % k:
            continue
        rest = box_grid(M // k, d - 1)
        sides = tuple(sorted((k,) + rest, reverse=True))
        if best is None or sides[0] / sides[-1] < best[0] / best[-1]:
            best = sides
    return best


def box_index(x, L: float, M: int) -> np.ndarray:
    """Box (0..M-1) of each particle for M equal boxes of the torus (grid :func:`box_grid`)."""
    x = as_points(x)
    sides = box_grid(M, x.shape[1])
    idx = np.zeros(x.shape[0], np.int64)
    for k, n in enumerate(sides):
        q = np.floor(np.mod(x[:, k], L) * (n / L)).astype(np.int64)
        idx = idx * n + np.minimum(q, n - 1)
    return idx


def box_counts(x, L: float, M: int) -> np.ndarray:
    """Occupancies m_j of the M boxes."""
    return np.bincount(box_index(x, L, M), minlength=M)


def entropy_h(counts) -> float:
    """h_M = -sum_j (m_j/N) log(m_j/N) of box occupancies (empty boxes give 0)."""
    m = np.asarray(counts, dtype=float)
    q = m[m > 0] / m.sum()
    return float(-(q * np.log(q)).sum())


def entropy_uniform(N: int, M: int) -> float:
    """<h_M*>: exact expectation of h_M for N independent uniform particles in M boxes,
    -M sum_m Binom(m; N, 1/M) (m/N) log(m/N). H_M* = exp of it (N=200, M=80: 64.16;
    the Poisson approximation of eq. poissonh gives 64.00)."""
    from scipy.stats import binom

    m = np.arange(1, N + 1)
    q = m / N
    return float(-M * np.sum(binom.pmf(m, N, 1.0 / M) * q * np.log(q)))


def density_pdf_uniform(N: int, M: int, m) -> tuple[np.ndarray, np.ndarray]:
    """f_M(m) of independent uniform particles: (binomial(N, 1/M), Poisson(N/M))."""
    from scipy.stats import binom, poisson

    return binom.pmf(m, N, 1.0 / M), poisson.pmf(m, N / M)


BOX_MEANS = ("box", "zero")


def box_temperature(x, v, L: float, M: int, about: str = "box") -> tuple[np.ndarray, np.ndarray]:
    """Per occupied box: (m, T_M).

    ``about = "box"``: T = (1/(m d)) sum |v_j - <v>_box|^2, the paper's formula read with
    <v>_m the box's own mean (its expectation for independent velocities of variance T_g is
    T_g (m-1)/m); ``"zero"``: T = (1/(m d)) sum |v_j|^2, the variance of the zero-mean
    Gaussians that eq. (numerica) mixes (<v>_m read as the mean over all boxes holding m,
    zero by symmetry; unbiased, m = 1 included).
    """
    if about not in BOX_MEANS:
        raise ParameterError(f"about = {about!r}: must be one of {', '.join(BOX_MEANS)}")
    m, T_box, T_zero = _box_temperatures(x, v, L, M)
    return m, T_box if about == "box" else T_zero


def _box_temperatures(x, v, L: float, M: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per occupied box: (m, T about the box's mean, T about zero) (:func:`box_temperature`)."""
    v = as_points(v)
    d = v.shape[1]
    idx = box_index(x, L, M)
    m = np.bincount(idx, minlength=M)
    occ = m > 0
    s2 = np.bincount(idx, weights=(v * v).sum(axis=1), minlength=M)[occ]
    s1sq = sum(np.bincount(idx, weights=v[:, k], minlength=M)[occ] ** 2 for k in range(d))
    m = m[occ]
    return m, np.maximum((s2 - s1sq / m) / (m * d), 0.0), s2 / (m * d)


def neighbour_counts(x, L: float, R: float) -> np.ndarray:
    """For each particle, the number of others within minimum-image distance R (< L/2)."""
    x = as_points(x)
    N, d = x.shape
    if d == 1:
        xs_order = np.argsort(np.mod(x[:, 0], L))
        xs = np.mod(x[:, 0], L)[xs_order]
        ext = np.concatenate([xs - L, xs, xs + L])
        hi = np.searchsorted(ext, xs + R, side="left")
        lo = np.searchsorted(ext, xs - R, side="right")
        out = np.empty(N, np.int64)
        out[xs_order] = np.minimum(hi - lo - 1, N - 1)
        return out
    return SK.neighbour_counts(x, float(L), float(R), _cells(L, d, N, R))


def sonine_a2(v) -> float:
    """a2 = d <|v|^4> / ((d+2) <|v|^2>^2) - 1 over the particles (moments about 0).
    For N independent Maxwellian velocities its expectation is exactly -2/(N d + 2)."""
    v = as_points(v)
    d = v.shape[1]
    q = (v * v).sum(axis=1)
    return float(d * np.mean(q * q) / ((d + 2) * np.mean(q) ** 2) - 1.0)
