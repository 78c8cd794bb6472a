"""Tests of the exact Boltzmann-limit law of the driven inelastic Maxwell gas
(langevin.boltzmann; paper eq. boltzmann, section III)."""
import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.polynomial import chebyshev as C
from scipy import integrate, stats

from granukin.langevin.bird import Bird, maxwell_limit
from granukin.langevin.boltzmann import stationary_pdf, taylor_coefficients


def gaussian(v, T):
    return np.exp(-v * v / (2 * T)) / math.sqrt(2 * math.pi * T)


@pytest.mark.parametrize("d,tau,tau_c,T_F", [(1, 1.0, 0.5, 1.0), (2, 3.0, 0.2, 0.7), (3, 0.1, 2.0, 2.5)])
def test_elastic_collisions_keep_the_bath_gaussian(d, tau, tau_c, T_F):
    """r = 1: the Maxwellian at T_F solves the equation; the solver returns it to round-off,
    amplified by the condition number of its Newton Jacobian (1.3e3 at d = 2, gamma = 30:
    Phi is then off by up to 4.6e-13 at k ~ 1.6, and by how much depends on the BLAS).
    Bound: 8 eps cond for Phi; (k_max/pi) times that for f = (1/pi) int Phi cos(kv) dk."""
    R = stationary_pdf(d, tau, tau_c, 1.0, T_F)
    tol = 8 * np.finfo(float).eps * R.condition
    k = np.linspace(0, R.k_max, 2001)
    np.testing.assert_allclose(R.phi(k), np.exp(-T_F * k ** 2 / 2), rtol=0, atol=tol)
    v = np.linspace(-8, 8, 161) * math.sqrt(T_F)
    np.testing.assert_allclose(R.pdf(v), gaussian(v, T_F), rtol=0, atol=R.k_max / math.pi * tol)
    assert R.T == pytest.approx(T_F, rel=1e-14)
    assert R.a2 == pytest.approx(0.0, abs=1e-13)


@settings(max_examples=6)
@given(d=st.sampled_from([1, 2, 3]), gamma=st.floats(0.05, 40.0), r=st.floats(0.0, 1.0),
       T_F=st.floats(0.2, 5.0))
def test_pdf_is_normalised_and_positive(d, gamma, r, T_F):
    """int f = 1 (trapezoid on a wide grid, spectrally accurate for a smooth decaying f),
    F(-inf) = 0, F(inf) = 1, bin means sum to 1, f >= 0 to round-off, variance = T*."""
    R = stationary_pdf(d, gamma / 2, 1.0, r, T_F)
    v = np.linspace(-30, 30, 6001) * math.sqrt(R.T)
    f = R.pdf(v)
    h = v[1] - v[0]
    assert f.sum() * h == pytest.approx(1.0, abs=1e-12)
    assert f.min() > -1e-14
    assert (f * v * v).sum() * h == pytest.approx(R.T, rel=1e-10)
    np.testing.assert_allclose(R.cdf(v[[0, -1]]), [0.0, 1.0], atol=1e-14)
    assert list(R.cdf([-np.inf, np.inf])) == [0.0, 1.0]
    edges = np.linspace(-30, 30, 61) * math.sqrt(R.T)
    # to round-off: F at the two ends (each within 1e-14 of 0 and 1, above) and one ulp per
    # bin for the quotient, the product and the sum
    bound = 2e-14 + 3 * edges.size * np.finfo(float).eps
    assert (R.bin_means(edges) * np.diff(edges)).sum() == pytest.approx(1.0, abs=bound)


def _numeric_taylor(R):
    """phi_1, phi_2 of the computed Phi (Chebyshev series in y = 2 k^2/k_max^2 - 1) at k = 0."""
    s = 2.0 / R.k_max ** 2
    return (s * C.chebval(-1.0, C.chebder(R.coef)),
            0.5 * s * s * C.chebval(-1.0, C.chebder(R.coef, 2)))


@pytest.mark.parametrize("tau,tau_c,r", [(1.0, 0.5, 0.5), (10.0, 0.5, 0.2), (0.3, 2.0, 0.9), (1.0, 1.0, 0.0)])
def test_moments_equal_maxwell_limit_in_2d(tau, tau_c, r):
    """d = 2: T* and a2* of the recursion equal langevin.bird.maxwell_limit, and the Taylor
    coefficients of the numerically solved Phi equal the exact ones."""
    R = stationary_pdf(2, tau, tau_c, r, 1.3)
    T, a2 = maxwell_limit(tau, tau_c, r, 1.3)
    assert R.T == pytest.approx(T, rel=1e-13)
    assert R.a2 == pytest.approx(a2, rel=1e-11, abs=1e-14)
    p1, p2 = _numeric_taylor(R)
    assert -2 * p1 == pytest.approx(T, rel=1e-11)
    assert 2 * p2 / p1 ** 2 - 1 == pytest.approx(a2, abs=1e-9)


def _sphere_average(mono_exps, d):
    """<prod x_i^e_i> over the uniform unit sphere in d dimensions (0 if an e_i is odd)."""
    if any(e % 2 for e in mono_exps):
        return sp.Integer(0)
    b = [e // 2 for e in mono_exps]
    out = sp.gamma(sp.Rational(d, 2)) / sp.gamma(sp.Rational(d, 2) + sum(b))
    for bi in b:
        out *= sp.gamma(bi + sp.Rational(1, 2)) / sp.gamma(sp.Rational(1, 2))
    return sp.simplify(out)


def _closure(d):
    """Per-collision changes of M2 = <|v|^2>, M4 = <|v|^4> of particle 1 for
    v1' = v1 - alpha (g.s) s, s uniform on the sphere (d = 1: s = 1), v1, v2 independent and
    isotropic: an isotropic vector's moments are <prod v_i^e_i> = M_|e| <prod s_i^e_i>."""
    al, M2, M4 = sp.symbols("alpha M2 M4", positive=True)
    a = sp.symbols(f"a0:{d}", real=True)
    b = sp.symbols(f"b0:{d}", real=True)
    s = sp.symbols(f"s0:{d}", real=True)
    v1, v2, S = sp.Matrix(a), sp.Matrix(b), sp.Matrix(s)
    gs = (v1 - v2).dot(S)
    new2 = v1.dot(v1) - 2 * al * gs * v1.dot(S) + al ** 2 * gs ** 2     # |s| = 1 used
    M = {0: 1, 2: M2, 4: M4}

    def average(expr):
        poly = sp.Poly(sp.expand(expr), *s, *a, *b)
        out = 0
        for exps, c in poly.terms():
            es, ea, eb = exps[:d], exps[d:2 * d], exps[2 * d:]
            w = 1 if d == 1 else _sphere_average(es, d)     # d = 1: s = 1 in the Bird kernel
            if w == 0:
                continue
            wa, wb = _sphere_average(ea, d), _sphere_average(eb, d)
            if wa == 0 or wb == 0:
                continue
            out += c * w * M[sum(ea)] * wa * M[sum(eb)] * wb
        return sp.expand(out)

    return al, M2, M4, average(new2 - v1.dot(v1)), average(new2 ** 2 - v1.dot(v1) ** 2)


@pytest.mark.parametrize("d", [1, 2, 3])
def test_moment_closure_derived_with_sympy_matches_the_recursion(d):
    """The stationary moment equations dM2/dt = 2 (d T_F - M2)/tau + nu dM2_coll = 0 and
    dM4/dt = -4 M4/tau + 4 (d+2) T_F M2/tau + nu dM4_coll = 0 (nu = 2/tau_c), solved with
    sympy, give the recursion's T* and a2* (d = 1, 2, 3), and those of the numerical Phi."""
    al, M2, M4, d2, d4 = _closure(d)
    if d == 2:      # the coefficients tests/test_bird_limit.py derived by angle integration
        c1 = sp.Rational(3, 4) * al ** 4 - sp.Rational(3, 2) * al ** 3 + sp.Rational(5, 2) * al ** 2 - 2 * al
        c2 = sp.Rational(3, 2) * al ** 4 - 3 * al ** 3 + 2 * al ** 2
        assert sp.simplify(d4 - (c1 * M4 + c2 * M2 ** 2)) == 0
    tau, tau_c, T_F = sp.symbols("tau tau_c T_F", positive=True)
    nu = 2 / tau_c
    sol = sp.solve([2 * (d * T_F - M2) / tau + nu * d2,
                    -4 * M4 / tau + 4 * (d + 2) * T_F * M2 / tau + nu * d4], [M2, M4], dict=True)
    sol = [x for x in sol if x[M2] != 0]
    assert len(sol) == 1
    T_expr = sol[0][M2] / d
    a2_expr = d * sol[0][M4] / ((d + 2) * sol[0][M2] ** 2) - 1
    for tv, tcv, rv, tf in ((1.0, 0.5, 0.5, 1.0), (10.0, 0.5, 0.2, 0.7), (0.3, 2.0, 0.9, 2.0)):
        sub = {tau: tv, tau_c: tcv, al: (1 + rv) / 2, T_F: tf}
        T_sym, a2_sym = float(T_expr.subs(sub)), float(a2_expr.subs(sub))
        phi = taylor_coefficients(d, 2 * tv / tcv, (1 + rv) / 2, tf, 2)
        assert -2 * phi[1] == pytest.approx(T_sym, rel=1e-13)
        assert 2 * phi[2] / phi[1] ** 2 - 1 == pytest.approx(a2_sym, rel=1e-11)
        assert T_sym == pytest.approx(tf / (1 + tv * (1 - rv * rv) / (2 * d * tcv)), rel=1e-13)
        R = stationary_pdf(d, tv, tcv, rv, tf)
        p1, p2 = _numeric_taylor(R)
        assert -2 * p1 == pytest.approx(T_sym, rel=1e-11)
        assert 2 * p2 / p1 ** 2 - 1 == pytest.approx(a2_sym, abs=1e-9)


@pytest.mark.parametrize("d,tau,tau_c,r", [(1, 1.0, 0.5, 0.5), (2, 1.0, 0.5, 0.5), (3, 10.0, 0.5, 0.2)])
def test_the_solution_is_a_fixed_point(d, tau, tau_c, r):
    """Residual of the collocation at round-off, and the fixed-point integral evaluated
    independently (adaptive quadrature in s and u, the exact u law of each d) reproduces Phi."""
    R = stationary_pdf(d, tau, tau_c, r)
    assert R.residual < 1e-14
    gam, al = 2 * tau / tau_c, (1 + r) / 2

    def gain(k):
        def at(u):
            return R.phi(k * math.sqrt(1 - al * (2 - al) * u * u)) * R.phi(al * k * abs(u))
        if d == 1:
            return at(1.0)
        if d == 2:    # u = cos(theta), theta uniform on [0, pi/2] by symmetry
            return integrate.quad(lambda th: at(math.cos(th)), 0, math.pi / 2,
                                  epsabs=1e-15, epsrel=1e-13)[0] / (math.pi / 2)
        return integrate.quad(at, 0, 1, epsabs=1e-15, epsrel=1e-13)[0]

    for k in np.array([0.3, 1.0, 2.0, 4.0]) / math.sqrt(R.T):
        def integrand(s):
            return gam * s ** (gam - 1) * math.exp(-k * k * (1 - s * s) / 2) * gain(s * k)
        rhs = integrate.quad(integrand, 0, 1, epsabs=1e-15, epsrel=1e-13, limit=200)[0]
        assert rhs == pytest.approx(float(R.phi(k)), abs=1e-12)


@pytest.mark.parametrize("kw,words", [
    (dict(d=4), "d = 4"), (dict(tau=0.0), "tau = 0.0"), (dict(tau=math.inf), "tau = inf"),
    (dict(tau_c=-1.0), "tau_c = -1.0"), (dict(r=1.5), "r = 1.5"), (dict(T_F=math.nan), "T_F = nan"),
    (dict(tau=200.0, tau_c=1.0), "tau/tau_c = 200"), (dict(n_x=3), "n_x = 3")])
def test_bad_input_refused(kw, words):
    args = dict(d=2, tau=1.0, tau_c=0.5, r=0.5)
    args.update(kw)
    with pytest.raises(ValueError, match=words.replace("/", ".")):
        stationary_pdf(**args)


def test_bird_velocity_histogram_matches_the_reference_pdf():
    """Bird ``maxwell`` run, d = 2, tau = 1, tau_c = 0.5, r = 0.5, l > L/2 (no space):
    N = 1000, dt = 0.0025, seed 2026; after 3 time units, 100 samples of v_x (one component,
    so the counts of one sample are independent up to O(1/N)) 2 time units apart (a tagged
    particle's slowest mode is its velocity, E[v'|v] = (1 - alpha/d) v per collision: rate
    1/tau + nu alpha/d = 2.5, higher polynomial modes faster; correlation e^-5 = 0.007
    between samples). Chi-square of the 1e5 values in 32 bins on
    +-4 sqrt(T*) and the two tails against the reference, p > 1e-3.
    Biases: dt: T_g - T* = -0.27 dt (benchmarks/bird.md, dt leg) = -0.0007, i.e. 0.09 % of T*,
    against the sample's resolution sqrt(2/1e5) = 0.45 %; 1/N: T_g - T* = -0.00013 +- 0.00051
    at N = 250, dt = 0.0025 (t = 6400, seed 77), so the 1/N part is +0.0006 +- 0.0005 at
    N = 250, i.e. 0.0001 (0.02 %) at N = 1000. A relative scale error e adds about 1e5 e^2/2
    to the expected chi-square (0.04 for e = 0.09 %), far below its standard deviation
    sqrt(2 x 33) = 8."""
    R = stationary_pdf(2, 1.0, 0.5, 0.5)
    N = 1000
    sim = Bird(d=2, N=N, L=N ** 0.5, tau=1.0, T_F=1.0, r=0.5, dt=0.0025, tau_c=0.5,
               l=10 * N ** 0.5, kernel="maxwell", T0=R.T, rng=2026)
    sim.advance(1200)
    vx = []
    for _ in range(100):
        sim.advance(800)
        vx.append(sim.v[:, 0].copy())
    vx = np.concatenate(vx)
    edges = np.concatenate([[-np.inf], np.linspace(-4, 4, 33) * math.sqrt(R.T), [np.inf]])
    counts = np.histogram(vx, edges)[0]
    P = np.diff(R.cdf(edges))
    assert P.sum() == pytest.approx(1.0, abs=1e-14)
    expected = P * vx.size
    assert expected.min() > 5
    chi2 = float(((counts - expected) ** 2 / expected).sum())
    p = stats.chi2.sf(chi2, df=counts.size - 1)
    assert p > 1e-3, f"chi2 = {chi2:.1f} on {counts.size - 1} df, p = {p:.2e}"
