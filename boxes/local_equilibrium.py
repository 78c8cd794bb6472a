"""Velocity pdf from local equilibrium in boxes (paper section IV, eq. (numerica)).

Particles in boxes holding m particles have Gaussian velocities of variance T_M(m); a
particle sits in an m-box with probability ``w_m = m f_M(m) / lambda`` (not f_M(m): there
are m particles in each such box). The global pdf is the normalised mixture

    P(v) = sum_{m>=1} w_m (2 pi T_M(m))^{-1/2} exp(-v^2 / (2 T_M(m))).

Eq. (numerica) writes ``sum_m exp(-v^2 m^beta / 2) e^{-alpha m}`` for f_M = e^{-alpha m}/m
and T_M = m^-beta: it has the weight m f_M but leaves out each Gaussian's normalisation
(T_M(m)^{-1/2}); :func:`velocity_pdf` with ``form="paper"`` keeps that form, normalised
as a whole so that it is a pdf.
"""
from __future__ import annotations

import numpy as np

from granukin.langevin.params import ParameterError


def _weights(f, T):
    f = np.asarray(f, dtype=float)
    m = np.arange(f.size, dtype=float)
    T = np.asarray(T(m[1:]) if callable(T) else T, dtype=float)
    if T.shape != (f.size - 1,):
        raise ValueError(f"T: must give T_M(m) for m = 1..{f.size - 1} ({f.size - 1} values), "
                         f"got shape {T.shape}")
    if np.any(f < 0) or np.any(T <= 0):
        raise ValueError("f must be >= 0 and T_M(m) > 0")
    w = m[1:] * f[1:]
    if w.sum() <= 0:
        raise ValueError("f: no occupied box (sum_m m f_M(m) = 0)")
    return w / w.sum(), T


def velocity_pdf(v, f, T, form: str = "mixture") -> np.ndarray:
    """Velocity pdf of eq. (numerica) from f_M(m) (m = 0..n) and T_M(m) (m = 1..n).

    Parameters
    ----------
    v : array
        Velocities.
    f : array (n+1,)
        Box-occupancy law f_M(m).
    T : array (n,) or callable
        T_M(m) for m = 1..n, or a function of m (e.g. ``lambda m: T0 * m**-beta``).
    form : "mixture" | "paper"
        The correct normalised mixture, or the paper's form (Gaussians without their
        normalisation), normalised as a whole.
    """
    w, T = _weights(f, T)
    v = np.asarray(v, dtype=float)[..., None]
    g = np.exp(-v ** 2 / (2 * T))
    if form == "mixture":
        return (g * (w / np.sqrt(2 * np.pi * T))).sum(axis=-1)
    if form == "paper":
        return (g * w).sum(axis=-1) / np.dot(w, np.sqrt(2 * np.pi * T))
    raise ParameterError(f"form = {form!r}: must be 'mixture' or 'paper'")


def variance(f, T, form: str = "mixture") -> float:
    """Variance of the velocity pdf: ``sum_m w_m T_M(m)`` for the mixture; for the paper's
    form ``sum_m w_m T_M(m)^{3/2} / sum_m w_m T_M(m)^{1/2}``."""
    w, T = _weights(f, T)
    if form == "mixture":
        return float(np.dot(w, T))
    if form == "paper":
        return float(np.dot(w, T ** 1.5) / np.dot(w, T ** 0.5))
    raise ParameterError(f"form = {form!r}: must be 'mixture' or 'paper'")


def rescaled_pdf(x, f, T, form: str = "mixture") -> np.ndarray:
    """``sigma P(sigma x)``: the pdf of v/sigma (paper's Fig. 8 axes), sigma^2 its variance."""
    s = np.sqrt(variance(f, T, form))
    return s * velocity_pdf(s * np.asarray(x, dtype=float), f, T, form)


def inelastic(alpha: float, beta: float, n: int, T0: float = 1.0):
    """The paper's clustered case: ``f_M(m) ~ e^{-alpha m}/m`` (m >= 1; f_M(0) = 0 as the
    paper considers occupied boxes) and ``T_M(m) = T0 m^-beta``, on m = 0..n."""
    if not (alpha > 0 and beta >= 0 and T0 > 0 and n >= 1):
        raise ParameterError(f"alpha = {alpha}, beta = {beta}, T0 = {T0}, n = {n}: need alpha > 0, "
                         "beta >= 0, T0 > 0, n >= 1")
    m = np.arange(n + 1, dtype=float)
    f = np.zeros(n + 1)
    f[1:] = np.exp(-alpha * m[1:]) / m[1:]
    return f / f.sum(), T0 * m[1:] ** -beta
