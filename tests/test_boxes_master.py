"""Mean-field master equation: analytic Jacobian, invariants, convergence to the exact law."""
import numpy as np
import pytest

from granukin import boxes
from granukin.boxes import master

CASES = [("unbiased", None), ("biased", None), ("power", 0.7),
         ({"W_in": "Piecewise((1/M, Eq(m, 0)), ((1 - P0)**2*m/N + P0*(1 - P0)*m/N, True))", "W_out": "m/N"}, None)]


@pytest.mark.parametrize("rates, beta", CASES)
def test_jacobian_matches_finite_differences(rates, beta):
    eq = master._equation(rates, 30, 10, beta, None)
    y = 0.8 * master.initial_poisson(eq) + 0.2 * np.exp(-eq.m) / np.exp(-eq.m).sum()
    J = eq.jacobian(0.0, y)
    h = 1e-6
    Jn = np.array([(eq.rhs(0, y + h * e) - eq.rhs(0, y - h * e)) / (2 * h) for e in np.eye(y.size)]).T
    assert np.abs(J - Jn).max() < 1e-7 * np.abs(J).max()


@pytest.mark.parametrize("rates, beta", CASES)
def test_invariants_and_convergence(rates, beta):
    N, M = 40, 10
    sol = boxes.integrate(rates, N, M, 400.0, beta=beta, t_eval=np.linspace(0, 400, 9))
    for P in sol.P:
        s, mean = sol.equation.invariants(P)
        assert abs(s - 1) < 1e-12 and abs(mean - N / M) < 1e-11
    law = boxes.stationary(rates, N, M, beta=beta)
    assert np.abs(sol.P[-1] - law.P).max() < 1e-6
    direct, iterations = boxes.master_stationary(rates, N, M, beta=beta)
    assert np.abs(direct - law.P).max() < 1e-12 and iterations < 30


def test_bad_arguments():
    with pytest.raises(ValueError, match="t_max"):
        boxes.integrate("biased", 30, 10, -1.0)
    with pytest.raises(ValueError, match="method"):
        boxes.integrate("biased", 30, 10, 1.0, method="RK45")
    with pytest.raises(boxes.RateError, match="M = 1"):
        boxes.master_stationary("biased", 30, 1)
    with pytest.raises(ValueError, match="n_max"):
        boxes.master_stationary("biased", 30, 10, n_max=2)


def test_truncated_state_space_keeps_the_law():
    """Large N: the equation is cut where the law is zero in double precision."""
    P, _ = boxes.master_stationary("unbiased", 6000, 3000)
    law = boxes.stationary("unbiased", 6000, 3000)
    n = master._equation("unbiased", 6000, 3000, None, None).n_max
    assert n < 6000 and P.size == 6001 and np.all(P[n + 1:] == 0)
    assert np.abs(P - law.P).max() < 1e-12 and law.P[n + 1:].sum() < 1e-290
