"""Coarse-graining of box-occupancy laws (paper section IV, eqs. (poisson) and (comb)).

Grouping R small boxes into one big box, with independent small boxes, gives the R-fold
convolution ``P*_m = sum_{m_1 + ... + m_R = m} prod_i P_{m_i}``. The geometric law of the
unbiased model coarse-grains to the negative binomial ``C(m+R-1, m) A^R e^{-c m}``, which
tends to Poisson(lambda*) as R -> infinity at fixed lambda* = R lambda, i.e.
``e^{-lambda*} lambda*^m / m!`` (the paper's eq. (gauss) writes e^{-m}: a typo).
"""
from __future__ import annotations

import numpy as np
import sympy as sp
from scipy.stats import nbinom, poisson

from granukin.langevin.params import ParameterError


def _fft_convolve(a: np.ndarray, b: np.ndarray, n: int) -> np.ndarray:
    size = 1 << int(np.ceil(np.log2(a.size + b.size - 1)))
    out = np.fft.irfft(np.fft.rfft(a, size) * np.fft.rfft(b, size), size)[:n]
    return np.maximum(out, 0.0)  # round-off leaves |negatives| ~ 1e-17


def convolve(a: np.ndarray, b: np.ndarray, n: int, method: str = "auto") -> np.ndarray:
    """``(a * b)[0..n]`` of non-negative sequences: direct sums (exact for positive terms)
    or FFT (absolute error ~1e-16 of the largest term); "auto" takes FFT for n > 2000."""
    if method == "fft" or (method == "auto" and n > 2000):
        return _fft_convolve(a, b, n + 1)
    return np.convolve(a, b)[: n + 1]


def coarse_grain(P, R: int, n: int | None = None, method: str = "auto") -> np.ndarray:
    """The law of the sum of R independent occupancies of law ``P`` (eq. (poisson)).

    Parameters
    ----------
    P : array (n0,)
        One-box law on m = 0..n0-1 (e.g. a measured f_M(m)); it need not sum to one exactly.
    R : int
        Small boxes per big box (>= 1).
    n : int, optional
        Largest m kept (default n0 - 1: the particle number bounds it).
    method : "direct" | "fft" | "auto"
        Repeated squaring with direct sums (exact for positive terms, O(n^2 log R)) or
        with FFT products (O(n log n log R), absolute error ~1e-16); "auto" takes FFT for
        n > 2000.
    """
    P = np.asarray(P, dtype=float)
    if P.ndim != 1 or P.size < 1 or np.any(P < 0) or not np.all(np.isfinite(P)):
        raise ValueError("P: must be a 1-D array of finite values >= 0")
    if not isinstance(R, (int, np.integer)) or R < 0:
        raise ParameterError(f"R = {R!r}: must be an integer >= 1 (0 gives the empty sum, delta_0)")
    n = P.size - 1 if n is None else n
    if n < 0:
        raise ParameterError(f"n = {n}: must be >= 0")
    if method not in ("auto", "direct", "fft"):
        raise ParameterError(f"method = {method!r}: must be 'auto', 'direct' or 'fft'")
    def conv(a, b):
        return convolve(a, b, n, method)

    base = np.zeros(n + 1)
    base[: min(P.size, n + 1)] = P[: n + 1]
    out = np.zeros(n + 1)
    out[0] = 1.0
    while R:
        if R & 1:
            out = conv(out, base)
        R >>= 1
        if R:
            base = conv(base, base)
    return out


def geometric(lam: float, n: int) -> np.ndarray:
    """The unbiased model's law ``(1 - e^{-c}) e^{-c m}``, c = ln(1 + 1/lam), on 0..n."""
    q = lam / (1.0 + lam)
    return (1.0 - q) * q ** np.arange(n + 1)


def geometric_to_poisson(lam_star: float, R: int, n: int) -> dict:
    """Coarse-grain the geometric law of mean lam_star/R over R boxes and compare.

    Returns ``{"m", "coarse", "negative_binomial", "poisson", "tv_poisson"}``: the
    convolution, its closed form (negative binomial, eq. (comb)), Poisson(lam_star), and the
    total-variation distance to Poisson (-> 0 as R grows, like 1/R).
    """
    lam = lam_star / R
    m = np.arange(n + 1)
    # the geometric tail beyond n is below the precision kept when n >> lam_star
    coarse = coarse_grain(geometric(lam, n), R, n)
    nb = nbinom.pmf(m, R, 1.0 / (1.0 + lam))
    poi = poisson.pmf(m, lam_star)
    return {"m": m, "coarse": coarse, "negative_binomial": nb, "poisson": poi,
            "tv_poisson": 0.5 * float(np.abs(coarse - poi).sum())}


def poisson_limit(m_values=range(6)) -> dict:
    """Sympy: ``lim_{R->oo} C(m+R-1, m) (1+lam/R)^-R (lam/R / (1+lam/R))^m`` for each m;
    returns ``{m: (limit, limit == Poisson pmf)}``."""
    R = sp.Symbol("R", positive=True)
    lam = sp.Symbol("lambda_star", positive=True)
    out = {}
    for m in m_values:
        q = (lam / R) / (1 + lam / R)
        nb = sp.binomial(m + R - 1, m) * (1 - q) ** R * q ** m
        lim = sp.limit(sp.expand_func(nb), R, sp.oo)
        out[m] = (lim, sp.simplify(lim - sp.exp(-lam) * lam ** m / sp.factorial(m)) == 0)
    return out
