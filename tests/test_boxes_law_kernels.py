"""The mean-field law's passes (boxes/_law_kernels.py, mean_field._moments and _coarse) and the
rates kept by bind (RateModel.reference, the landing sums from them)."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granukin import boxes
from granukin.boxes import _law_kernels, mean_field


def _blocked_cumsum(x, c, start, B=1024):
    """numpy's blocked cumulative sum (the form the kernel replaced): the reference."""
    n = x.size
    padded = np.zeros(n + -n % B)
    padded[:n] = x - c
    blocks = np.cumsum(padded.reshape(-1, B), axis=1)
    offsets = start + np.concatenate(([0.0], np.cumsum(blocks[:-1, -1])))
    return np.r_[start, (blocks + offsets[:, None]).ravel()[:n]]


@pytest.mark.parametrize("n", [1, 5, 1024, 1025, 5000])
def test_the_blocked_cumsum_is_numpys_bit_for_bit(n):
    """The same operations in the same order: equal bits, -inf (unreachable) carried on.
    Seed 3."""
    rng = np.random.default_rng(3)
    x = rng.normal(-1.0, 3.0, n)
    x[rng.random(n) < 0.01] = -np.inf
    out = np.empty(n + 1)
    _law_kernels.cumsum(x, 0.25, 7.5, out)
    assert np.array_equal(out, _blocked_cumsum(x, 0.25, 7.5))


def test_the_last_finite_value():
    assert _law_kernels.last_finite(np.array([1.0, 2.0, -np.inf, -np.inf])) == 2.0
    assert _law_kernels.last_finite(np.array([-np.inf])) == 0.0
    assert _law_kernels.last_finite(np.array([3.0])) == 3.0


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 3000), st.floats(-0.05, 0.05), st.integers(0, 2 ** 32 - 1))
def test_a_moment_pass_is_the_exact_sums_to_round_off(n, t, seed):
    """log sum w, <m>, var m, <mb> and cov(m, mb) of w = e^(b + t m) against math.fsum of the
    same weights (relative ~20 ulp; the variance and covariance, differences of moments, to
    1e-12 of their scale); the shift is numpy's argmax and the floor e^-708."""
    rng = np.random.default_rng(seed)
    m = np.sort(rng.choice(10 * n, n, replace=False)).astype(float)
    b = rng.normal(0.0, 20.0, n)
    mb = m ** 1.5
    y = b + t * m
    j = int(np.argmax(y))
    shifted = np.empty(n)
    assert _law_kernels.shifted(b, t, m, mean_field.FLOOR, shifted) == (j, y[j])
    assert np.array_equal(shifted, np.maximum(y - y[j], mean_field.FLOOR))
    w = np.exp(shifted)
    Q = math.fsum(w)
    mean = math.fsum(w * m) / Q
    var = math.fsum(w * (m - mean) ** 2) / Q
    b1 = math.fsum(w * mb) / Q
    cov = math.fsum(w * (m - mean) * (mb - b1)) / Q
    got = mean_field._moments(b, t, m, mb)
    assert abs(got[0] - (y[j] + math.log(Q))) <= 1e-14 * max(1.0, abs(got[0]))
    assert abs(got[1] - mean) <= 1e-14 * m.max()
    assert abs(got[2] - var) <= 1e-12 * m.max() ** 2
    assert abs(got[3] - b1) <= 1e-14 * mb.max()
    assert abs(got[4] - cov) <= 1e-12 * m.max() * mb.max()
    assert mean_field._moments(b, t, m) == got[:3]


@pytest.mark.parametrize("n", [4 * 4096 + 1, 50_000, 123_457, 10 ** 6 + 1])
def test_the_coarse_points_sum_a_smooth_law_to_the_fourth_order(n):
    """Every point below WINDOW and the last < 2h, Simpson's nodes between (ends at n - 1,
    increasing); a linear f is summed exactly (to round-off), a Gaussian of width w to
    Simpson's h^4 int |f(4)| / 180 <= (h/w)^4 / 100 of the sum, plus Euler-Maclaurin's
    dropped end terms (|f'(a)| + |f'(e)|) / 12 <= 1 / (25 w^2) (each taken twice: the bound)."""
    keep, lw = mean_field._coarse(n)
    assert keep[0] == 0 and keep[-1] == n - 1 and np.all(np.diff(keep) > 0)
    assert np.array_equal(keep[:4096], np.arange(4096))
    w, m = np.exp(lw), np.arange(n, dtype=float)
    assert abs(w @ (3.0 + 0.5 * m[keep]) / (3.0 * n + 0.25 * n * (n - 1)) - 1) < 1e-13
    for width in (300.0, 3000.0, 30000.0):
        f = np.exp(-0.5 * ((m - n / 3) / width) ** 2)
        exact, est = math.fsum(f), w @ f[keep]
        bound = (32 / width) ** 4 / 50 + 1 / (12.5 * width ** 2)
        assert abs(est / exact - 1) < bound
        mean = math.fsum(m * f) / exact   # m f: the same orders, relative to the mean
        assert abs(w @ (m[keep] * f[keep]) / est / mean - 1) < 2 * bound


def test_the_newton_at_the_largest_window_takes_two_passes(monkeypatch):
    """From the coarse points' solution two passes over all n points end the solve (the
    second finds |G| <= 1e-14): the point of _coarse's order."""
    sizes = []
    moments = mean_field._moments
    monkeypatch.setattr(mean_field, "_moments", lambda b, *a: sizes.append(b.size) or moments(b, *a))
    for rates, beta in (("unbiased", None), ("biased", None), ("power", 0.5), ("power", 1.95)):
        sizes.clear()
        law = boxes.stationary(rates, 200_000, 10, beta=beta)
        n = int(np.flatnonzero(law.P)[-1])
        assert n > 4 * mean_field.WINDOW
        assert sizes.count(max(sizes)) == 2, (rates, beta, sizes)


@pytest.mark.parametrize("rates, beta", [("unbiased", None), ("biased", None), ("power", 0.5),
                                         ("power", 1.95), ({"W_in": "Piecewise((1/M, Eq(m, 0)), ((1 - P0)*m/N, True))", "W_out": "2*m/N"}, None),
                                         ({"W_in": "Piecewise((1/M, Eq(m, 0)), ((1 - P0)*m/N, True))",
                                           "W_out": "m/N + P0*m**2/N**2"}, None)])
def test_the_kept_rates_are_binds_and_give_the_landing_sums(rates, beta):
    """bind keeps the rates at its first state (P0 = 0) on m = 0..N, read-only; the geometric
    test law's landing sum from them, scaled by W_in(1)'s ratio, equals the rates evaluated
    at that law's state to round-off (separable rates; others are evaluated)."""
    N, M = 5000, 50
    model = boxes.make(rates, beta).bind(N, M)
    assert model.reference(N, M + 1) is None
    P0, mu, win, wout = model.reference(N, M)
    m = np.arange(N + 1.0)
    assert P0 == 0.0 and not win.flags.writeable and not wout.flags.writeable
    assert np.array_equal(win, model.w_in(m, P0, mu, N, M)) and np.array_equal(wout, model.w_out(m, P0, mu, N, M))
    q = 0.9
    P = (1 - q) * q ** m[:3001]
    P /= P.sum()
    mu_P = model.mu(P, M)
    direct = np.dot(model.w_in(m[:3001], P[0], mu_P, N, M), P)
    assert abs(model._landing(P, mu_P, N, M, win) / direct - 1) < 1e-14
