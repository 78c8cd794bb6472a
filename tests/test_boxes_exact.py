"""Exact stationary laws: detailed balance, normalisation, mean, closed forms, finite system."""
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.special import comb

from granukin import boxes
from granukin.boxes import master


def _balance(rates, N, M, beta=None):
    """Largest |a_m P_m - b_{m+1} P_{m+1}| of the mean-field law (detailed balance)."""
    law = boxes.stationary(rates, N, M, beta=beta)
    eq = master._equation(rates, N, M, beta, N)
    P0, mu, win, wout, S_in, S_out = eq._parts(law.P)
    a, b = M * win / S_in, M * wout / S_out
    return law, np.abs(a[:-1] * law.P[:-1] - b[1:] * law.P[1:]).max()


@pytest.mark.parametrize("rates, beta", [("unbiased", None), ("biased", None), ("power", 0.5), ("power", 1.95)])
def test_detailed_balance_normalisation_mean(rates, beta):
    law, err = _balance(rates, 300, 100, beta)
    assert err < 1e-15
    assert abs(law.P.sum() - 1) < 1e-13 and abs(law.mean - 3.0) < 1e-12
    assert law.P0 == law.P[0]


def test_unbiased_closed_form():
    """eq. (expo): P_m = (1 - e^-c) e^-c m, c = ln(1 + 1/lambda) (N large: no truncation)."""
    lam = 2.5
    law = boxes.stationary("unbiased", 2500, 1000)
    c = np.log(1 + 1 / lam)
    m = law.m[:200]
    assert np.allclose(law.P[:200], (1 - np.exp(-c)) * np.exp(-c * m), rtol=1e-10, atol=0)


def test_biased_closed_form_and_implicit_equation():
    """eq. (expo2): P_m = A e^-alpha m/m, P0 = 1 - e^-alpha, A = lambda (e^alpha - 1)."""
    N, M = 30000, 10000
    lam = N / M
    law = boxes.stationary("biased", N, M)
    alpha = -np.log(1 - law.P0)
    A = lam * (np.exp(alpha) - 1)
    m = law.m[1:400]
    assert np.allclose(law.P[1:400], A * np.exp(-alpha * m) / m, rtol=1e-11, atol=0)
    assert abs(law.z - 1) < 1e-12
    implicit = 1 - np.exp(-alpha) - A * np.log(1 - np.exp(-alpha))
    assert abs(implicit - 1) < 1e-12
    assert abs(alpha - 0.130315) < 1e-6  # N = 300, M = 100 of the paper: lambda = 3


def test_power_form():
    law = boxes.stationary("power", 10000, 3200, beta=0.5)
    keep = law.P > 1e-12
    f = boxes.fit(law.m[keep], law.P[keep], "power")
    assert abs(f.beta - 0.5) < 1e-9 and abs(f.alpha + np.log((1 - law.P0) * law.z)) < 1e-9


@given(beta=st.floats(0.0, 2.5), N=st.integers(1, 500), M=st.integers(2, 200),
       rates=st.sampled_from(["unbiased", "biased", "power"]))
def test_laws_are_normalised_positive_with_mean_lambda(beta, N, M, rates):
    law = boxes.stationary(rates, N, M, beta=beta)
    assert np.all(law.P >= 0) and abs(law.P.sum() - 1) < 1e-12
    assert abs(law.mean - N / M) < 1e-10 * max(1.0, N / M)


def test_edge_cases_one_particle_and_one_box():
    for rates in ("unbiased", "biased", "power"):
        one = boxes.finite_law(rates, 1, 5, beta=0.5)
        assert np.allclose(one.P, [0.8, 0.2], atol=1e-14)
        assert np.allclose(boxes.stationary(rates, 1, 5, beta=0.5).P, [0.8, 0.2], atol=1e-14)
        box = boxes.stationary(rates, 7, 1, beta=0.5)
        assert box.P[7] == 1.0 and box.P[:7].sum() == 0.0
        assert boxes.finite_law(rates, 7, 1, beta=0.5).P[7] == 1.0


@pytest.mark.parametrize("average", ["time", "hop"])
def test_enumeration_agrees_with_product_measure(average):
    """Two independent exact routes to the finite law, for state-independent rates."""
    for rates in ("unbiased", {"W_in": "1/M", "W_out": "Piecewise((0, Eq(m, 0)), (1/M, True))"}):
        a = boxes.finite_law(rates, 9, 4, average)
        b = boxes.product_law(rates, 9, 4, average)
        assert np.abs(a.P - b.P).max() < 1e-13
    user = boxes.RateModel("sqrt", lambda m, P0, N, M: 1 / M + 0 * m, lambda m, P0, N, M: np.sqrt(m) / M)
    a = boxes.finite_law(user, 9, 4, average)
    b = boxes.product_law(user, 9, 4, average)
    assert np.abs(a.P - b.P).max() < 1e-13


@pytest.mark.parametrize("average", ["time", "hop"])
def test_enumeration_resolves_every_bin_however_small(average):
    """W_in = 1/M, W_out = m^12 at N = 30, M = 3: f spans 150 decades and Lambda 17. The
    enumeration (GTH, no subtraction) agrees with the product measure in every bin to rtol
    1e-12; a linear solve gives the small bins only to ~1e-16 absolute."""
    rates = {"W_in": "1/M", "W_out": "m**12"}
    a = boxes.finite_law(rates, 30, 3, average).P
    b = boxes.product_law(rates, 30, 3, average).P
    assert b.min() < 1e-140 and np.all(b > 0)
    assert np.allclose(a, b, rtol=1e-12, atol=0)


def test_unbiased_finite_law_is_uniform_over_compositions():
    N, M = 40, 7
    m = np.arange(N + 1)
    ref = comb(N - m + M - 2, M - 2) / comb(N + M - 1, M - 1)
    assert np.abs(boxes.product_law("unbiased", N, M).P - ref).max() < 1e-14


def test_finite_law_tends_to_mean_field_as_M_grows():
    tv = [0.5 * np.abs(boxes.product_law("unbiased", 3 * M, M).P - boxes.stationary("unbiased", 3 * M, M).P).sum()
          for M in (100, 1000)]
    assert 8 < tv[0] / tv[1] < 12  # O(1/M)


def test_product_law_refuses_state_dependent_rates():
    with pytest.raises(boxes.RateError, match="product measure does not apply"):
        boxes.product_law("biased", 10, 4)


def test_large_system_law():
    law = boxes.stationary("biased", 10 ** 6, 10 ** 5)
    assert abs(law.mean - 10) < 1e-9 and abs(law.P.sum() - 1) < 1e-12


def test_enumeration_refuses_a_huge_chain_before_work():
    with pytest.raises(ValueError, match="states exceed max_states"):
        boxes.finite_law("biased", 200, 100)
