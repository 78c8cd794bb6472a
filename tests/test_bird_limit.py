"""The exact Boltzmann limit of the driven inelastic Maxwell gas (d = 2): the moment
closure behind langevin.bird.maxwell_limit, derived here again with sympy."""
import math

import pytest
import sympy as sp

from granukin.langevin.bird import maxwell_limit


def _closure():
    """Per-collision changes of M2 = <|v|^2>, M4 = <|v|^4> for v' = v - alpha (g.s) s, s uniform
    on the circle, v1, v2 independent and isotropic (2D moments: <x^2> = M2/2,
    <x^4> = 3 M4/8, <x^2 y^2> = M4/8)."""
    a1, a2, b1, b2, th, al, M2, M4 = sp.symbols("a1 a2 b1 b2 theta alpha M2 M4", real=True)
    s = sp.Matrix([sp.cos(th), sp.sin(th)])
    v1, v2 = sp.Matrix([a1, a2]), sp.Matrix([b1, b2])
    v1p = v1 - al * ((v1 - v2).dot(s)) * s

    # isotropic 2D moments of one velocity; every other monomial of degree <= 4 averages to 0
    moments = {(0, 0): 1, (2, 0): M2 / 2, (0, 2): M2 / 2,
               (4, 0): sp.Rational(3, 8) * M4, (0, 4): sp.Rational(3, 8) * M4, (2, 2): M4 / 8}

    def mom(i, j):
        return moments.get((i, j), 0)

    def average(expr):
        over_s = sp.integrate(sp.expand(expr), (th, 0, 2 * sp.pi)) / (2 * sp.pi)
        poly = sp.Poly(sp.expand(over_s), a1, a2, b1, b2)
        return sp.expand(sum(c * mom(i, j) * mom(k, l) for (i, j, k, l), c in poly.terms()))

    d2 = average(v1p.dot(v1p) - v1.dot(v1))
    d4 = average(v1p.dot(v1p) ** 2 - v1.dot(v1) ** 2)
    return al, M2, M4, d2, d4


def test_closure_coefficients_match_the_code_and_the_maxwellian_is_elastic_fixed_point():
    al, M2, M4, d2, d4 = _closure()
    assert sp.simplify(d2 - al * (al - 1) * M2) == 0
    c1 = sp.Rational(3, 4) * al ** 4 - sp.Rational(3, 2) * al ** 3 + sp.Rational(5, 2) * al ** 2 - 2 * al
    c2 = sp.Rational(3, 2) * al ** 4 - 3 * al ** 3 + 2 * al ** 2
    assert sp.simplify(d4 - (c1 * M4 + c2 * M2 ** 2)) == 0
    # elastic collisions keep the 2D Maxwellian (M4 = 2 M2^2)
    assert sp.simplify(d4.subs({al: 1, M4: 2 * M2 ** 2})) == 0


@pytest.mark.parametrize("tau,tau_c,r", [(1.0, 0.5, 0.5), (10.0, 0.5, 0.2), (0.3, 2.0, 0.9)])
def test_stationary_moments_solve_the_moment_equations(tau, tau_c, r):
    """Substituting (T*, a2*) back: dM2/dt = dM4/dt = 0, to round-off."""
    T, a2 = maxwell_limit(tau, tau_c, r, T_F=1.3)
    d, a, nu, T_F = 2, (1 + r) / 2, 2 / tau_c, 1.3
    M2 = d * T
    M4 = (a2 + 1) * (d + 2) * M2 ** 2 / d
    c1 = 3 * a ** 4 / 4 - 3 * a ** 3 / 2 + 5 * a ** 2 / 2 - 2 * a
    c2 = 3 * a ** 4 / 2 - 3 * a ** 3 + 2 * a ** 2
    assert 2 * (d * T_F - M2) / tau + nu * a * (a - 1) * M2 == pytest.approx(0, abs=1e-12)
    assert -4 * M4 / tau + 4 * (d + 2) * T_F * M2 / tau + nu * (c1 * M4 + c2 * M2 ** 2) == pytest.approx(0, abs=1e-11)
    assert a2 > 0    # inelastic Maxwell gas: overpopulated tails
    assert maxwell_limit(tau, tau_c, 1.0, T_F=1.3) == pytest.approx((1.3, 0.0), abs=1e-12)
    assert not math.isnan(a2)
