"""Thermostats shared by every particle model.

Each thermostat acts on velocities over a time h as the linear map ``v -> a v + s xi``
(xi standard normal, independent per component), optionally followed by removing the
centre-of-mass velocity. So one kernel serves all of them:

=============  =========================  ===============================  ==============
thermostat     a                          s                                 remove c.o.m.
=============  =========================  ===============================  ==============
langevin       exp(-h/tau)                sqrt(T_F (1 - a^2))               no
white_noise    1                          sqrt(2 (T_F/tau) h)               no
kicks          1                          sqrt(2 (T_F/tau) h)               yes
none           1                          0                                 no
euler          1 - h/tau                  sqrt(2 T_F h / tau)               no
=============  =========================  ===============================  ==============

``langevin`` is the exact Ornstein-Uhlenbeck transition of dv = -v/tau dt + sqrt(2 T_F/tau) dW
(paper eq. lang1) for any h/tau, tau << h included (then v is redrawn from the bath).
``white_noise`` is its tau -> infinity limit at fixed T_F/tau (velocity diffusion
coefficient T_F/tau, no friction). ``kicks`` is the Williams-MacKintosh thermostat: a
Gaussian kick of the same strength each step, then the centre-of-mass velocity removed.
``euler`` is the Euler-Maruyama step of the Langevin equation, kept only as the baseline of
the work-precision benchmark: its stationary variance is T_F / (1 - h/(2 tau)), not T_F.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .params import Param, ParameterError

THERMOSTATS = ("langevin", "white_noise", "kicks", "none", "euler")

#: the bath's parameters, shared by the models it drives (ring, bird); euler is for benchmarks
BATH = {
    "tau": Param(float, 1.0, low=0, low_open=True, infinite=True, doc="bath relaxation time (inf: no bath)"),
    "T_F": Param(float, 1.0, low=0, low_open=True, doc="bath temperature"),
    "thermostat": Param(str, "langevin", choices=THERMOSTATS[:4], doc="driving"),
    "T0": Param(float, None, low=0, doc="initial temperature (default T_F)"),
}


def check_bath(params: dict) -> None:
    """The rule across the bath's keys: without a thermostat the gas must start moving."""
    if params["thermostat"] == "none" and params["T0"] == 0.0:
        raise ParameterError("params.T0 = 0.0: with thermostat = 'none' the gas would stay at rest; "
                             "T0 must be > 0")


def coefficients(thermostat: str, h: float, tau: float, T_F: float) -> tuple[float, float, bool]:
    """``(a, s, remove_com)`` of the velocity map over a time ``h`` (see module table)."""
    if thermostat == "langevin":
        a = math.exp(-h / tau)
        # 1 - a^2 = -expm1(-2h/tau), accurate when h << tau
        return a, math.sqrt(T_F * -math.expm1(-2.0 * h / tau)), False
    if thermostat in ("white_noise", "kicks"):
        return 1.0, math.sqrt(2.0 * T_F / tau * h), thermostat == "kicks"
    if thermostat == "none":
        return 1.0, 0.0, False
    if thermostat == "euler":
        return 1.0 - h / tau, math.sqrt(2.0 * T_F * h / tau), False
    raise ParameterError(f"thermostat = {thermostat!r}: must be one of {', '.join(THERMOSTATS)}")


def ou_free_flight(h: float, tau: float, T_F: float) -> tuple[float, float, np.ndarray]:
    """Exact joint Gaussian transition of (x, v) for a free Langevin particle over ``h``.

    Given (x, v) at time 0: v(h) = a v + noise, x(h) = x + b v + noise, with
    a = exp(-h/tau), b = tau (1 - a), and the noise covariance ``[[Var x, Cov], [Cov, Var v]]``
    of the integrated OU process:
    Var v = T_F (1 - a^2), Cov = T_F tau (1 - a)^2,
    Var x = 2 T_F tau (h - 2 tau (1 - a) + tau (1 - a^2) / 2).
    Returns ``(a, b, L)`` with ``L`` the lower Cholesky factor of that covariance in the
    order (x, v).
    """
    a = math.exp(-h / tau)
    one_a = -math.expm1(-h / tau)
    one_a2 = -math.expm1(-2.0 * h / tau)
    var_v = T_F * one_a2
    cov = T_F * tau * one_a ** 2
    # h - 2 tau (1-a) + tau (1-a^2)/2 loses all digits for h << tau: use its series there
    x = h / tau
    if x < 1e-3:
        bracket = tau * (x ** 3 / 3 - x ** 4 / 4 + 7 * x ** 5 / 60)
    else:
        bracket = h - 2 * tau * one_a + 0.5 * tau * one_a2
    return a, tau * one_a, _cholesky2(2.0 * T_F * tau * bracket, cov, var_v)


def free_flight(thermostat: str, h: float, tau: float, T_F: float) -> tuple[float, float, np.ndarray]:
    """``(a, b, L)`` of the exact joint (x, v) transition of a free particle over ``h``, as in
    :func:`ou_free_flight`, for every thermostat without collisions: ``langevin`` (finite
    tau), ``white_noise`` (velocity diffusion D = T_F/tau: Var x = 2 D h^3/3, Cov = D h^2,
    Var v = 2 D h) and ``none`` (ballistic)."""
    if thermostat == "langevin" and math.isfinite(tau):
        return ou_free_flight(h, tau, T_F)
    if thermostat not in ("langevin", "white_noise", "none"):
        raise ParameterError(f"thermostat = {thermostat!r}: free particles take 'langevin', "
                         "'white_noise' or 'none'")
    D = T_F / tau if thermostat == "white_noise" else 0.0     # langevin with tau = inf: no bath
    return 1.0, h, _cholesky2(2 * D * h ** 3 / 3, D * h ** 2, 2 * D * h)


def _cholesky2(var_x: float, cov: float, var_v: float) -> np.ndarray:
    """Lower Cholesky factor of [[var_x, cov], [cov, var_v]] (zero rows where a variance is 0)."""
    l11 = math.sqrt(var_x)
    l21 = cov / l11 if l11 > 0 else 0.0
    return np.array([[l11, 0.0], [l21, math.sqrt(max(var_v - l21 ** 2, 0.0))]])


@njit(cache=True)
def apply(v, a, s, remove_com, rng):
    """In place: v <- a v + s xi, then subtract the mean of each component if asked.

    ``v`` has shape (N,) or (N, d). Returns the kinetic energy injected, sum of
    (v'^2 - v^2)/2 over all components (mass 1).
    """
    flat = v.reshape(-1)
    before = 0.0
    after = 0.0
    if s == 0.0:
        for k in range(flat.size):
            before += flat[k] * flat[k]
            flat[k] *= a
            after += flat[k] * flat[k]
    else:
        for k in range(flat.size):
            before += flat[k] * flat[k]
            flat[k] = a * flat[k] + s * rng.standard_normal()
            after += flat[k] * flat[k]
    if remove_com:
        n = v.shape[0]
        vv = v.reshape(n, -1)
        after = 0.0
        for c in range(vv.shape[1]):
            m = 0.0
            for i in range(n):
                m += vv[i, c]
            m /= n
            for i in range(n):
                vv[i, c] -= m
                after += vv[i, c] * vv[i, c]
    return 0.5 * (after - before)
