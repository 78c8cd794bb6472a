"""Symbolic stationary laws of the mean-field master equation (sympy; paper section IV).

Derivations, each checked by substituting the result back into the master equation of
master.py (``dP_m/dt = a_{m-1} P_{m-1} + b_{m+1} P_{m+1} - (a_m + b_m) P_m`` with
``a_m = M W_in(m)/S_in``, ``b_m = M W_out(m)/S_out``), in the limit N -> infinity at
fixed ``lambda = N/M`` (the paper's setting):

* unbiased, eq. (expo): ``P_m = A e^{-c m}``, ``A = 1 - e^{-c}``, ``c = ln(1 + 1/lambda)``;
* biased, eq. (expo2): ``P_m = A e^{-alpha m}/m`` (m >= 1), ``P_0 = 1 - e^{-alpha}``,
  ``A = lambda (e^alpha - 1)``, and the implicit equation
  ``1 - e^{-alpha} - A ln(1 - e^{-alpha}) = 1`` for alpha;
* the power model: ``P_m = A e^{-alpha m}/m^beta`` with ``e^{-alpha} = 1 - P0``.

The paper's stationary equations under eq. (expo2) are garbled as well: the diagonal term
is ``(2 - P_0) m P_m``, not ``P_0 m P_m`` (:func:`biased_paper_equation` shows it).
"""
from __future__ import annotations

import sympy as sp

from .rates import M_, N_, P0_, RateModel, m_, make, mu_

lam = sp.Symbol("lambda", positive=True)
alpha = sp.Symbol("alpha", positive=True)
c = sp.Symbol("c", positive=True)
z = sp.Symbol("z", positive=True)
j = sp.Symbol("j", integer=True, positive=True)  # generic occupancy >= 1
k = sp.Symbol("k", integer=True, positive=True)


def _large_N(expr):
    """Rates at fixed lambda = N/M: substitute N = lambda M."""
    return expr.subs(N_, lam * M_)


def ratios(rates: RateModel):
    """``(W_in(0)/W_out(1), W_in(k)/W_out(k+1))`` for generic k >= 1, simplified."""
    if rates.expr_in is None or rates.expr_out is None:
        raise ValueError(f"rates {rates.name!r}: no sympy form (a callable sympy cannot trace)")
    win, wout = _large_N(rates.expr_in), _large_N(rates.expr_out)
    first = sp.simplify(win.subs(m_, 0) / wout.subs(m_, 1))
    generic = sp.simplify(win.subs(m_, k) / wout.subs(m_, k + 1))
    return first, generic


def law(rates: RateModel):
    """``P_j`` for generic ``j >= 1`` by detailed balance: ``P0 z^j r0 prod_{k=1}^{j-1} r(k)``."""
    first, generic = ratios(rates)
    prod = sp.combsimp(sp.simplify(sp.product(generic, (k, 1, j - 1))))
    return sp.simplify(P0_ * z ** j * first * prod)


def _sum(expr):
    """``sum_{j >= 1} expr`` (the convergent branch when sympy returns a Piecewise)."""
    s = sp.summation(sp.expand(expr), (j, 1, sp.oo))
    s = s.replace(lambda e: isinstance(e, sp.Piecewise), lambda e: e.args[0][0])
    return sp.simplify(s)


def master_residual(rates: RateModel, P_of, S_in, S_out, at, P0=P0_):
    """``dP_m/dt`` of the mean-field master equation at occupancy ``at`` for the law
    ``P_of(m)`` (a function returning P_m for m >= 0) with totals ``S_in``, ``S_out`` and
    the rates' ``P0`` set to the law's ``P0``."""
    win = _large_N(rates.expr_in).subs(P0_, P0)
    wout = _large_N(rates.expr_out).subs(P0_, P0)

    def a(x):
        return M_ * win.subs(m_, x) / S_in

    def b(x):
        return M_ * wout.subs(m_, x) / S_out

    if at == 0:
        return b(1) * P_of(1) - a(0) * P_of(0)
    return a(at - 1) * P_of(at - 1) + b(at + 1) * P_of(at + 1) - (a(at) + b(at)) * P_of(at)


def unbiased():
    """Derive eq. (expo) and check it. Returns a dict of the results and of the checks."""
    rates = make("unbiased")
    P_j = law(rates)  # P0 z^j (the sums converge for z < 1)
    P0_val = sp.solve(sp.Eq(P0_ + _sum(P_j), 1), P0_)[0]  # normalisation
    z_val = sp.solve(sp.Eq(_sum(j * P_j).subs(P0_, P0_val), lam), z)[0]  # mean lambda
    c_val = sp.simplify(-sp.log(z_val))
    A_val = sp.simplify(P0_val.subs(z, z_val))
    S_in, S_out = sp.Integer(1), 1 - A_val  # M sum W_in P, M sum_{m>=1} W_out P

    def P_of(x):
        return A_val * z_val ** x

    residuals = [sp.simplify(master_residual(rates, P_of, S_in, S_out, x)) for x in (0, 1, j + 1)]
    return {
        "P0": A_val, "z": z_val, "c": c_val, "A": A_val,
        "c_is_paper": sp.simplify(sp.expand_log(c_val - sp.log(1 + 1 / lam), force=True)) == 0,
        "A_is_paper": sp.simplify(A_val - (1 - sp.exp(-c_val))) == 0,
        "master_residuals": residuals,
        "solves_master": all(r == 0 for r in residuals),
    }


def biased():
    """Derive eq. (expo2), its amplitude and the implicit equation for alpha, and check them."""
    rates = make("biased")
    w = sp.Symbol("w", positive=True)  # w = (1 - P0) z: the sums converge for w < 1
    P_j = sp.simplify(law(rates).subs(z, w / (1 - P0_)))
    w_val = sp.solve(sp.Eq(_sum(j * P_j), lam), w)[0]  # mean lambda
    z_val = sp.simplify(w_val / (1 - P0_))
    q = sp.exp(-alpha)
    P0_val = 1 - q
    A_val = sp.simplify((P_j * j / w ** j).subs(P0_, P0_val))  # P_j = A w^j / j, w = e^{-alpha}
    implicit = sp.simplify((P0_ + _sum(P_j)).subs(w, w_val).subs(P0_, P0_val))  # = 1 fixes alpha
    paper_implicit = 1 - q - lam * (sp.exp(alpha) - 1) * sp.log(1 - q)
    mean = sp.simplify(_sum(j * P_j).subs(w, w_val).subs(P0_, P0_val))
    S_in = sp.simplify(P0_val + (1 - P0_val) / lam * mean)
    S_out = sp.simplify(mean / lam)

    def P_of(x):
        return P0_val if x == 0 else A_val * q ** x / x

    residuals = [sp.simplify(master_residual(rates, P_of, S_in, S_out, x, P0_val))
                 for x in (0, 1, j + 1)]
    return {
        "z": z_val, "P0": P0_val, "A": A_val, "implicit": sp.Eq(implicit, 1),
        "z_is_one": z_val == 1,
        "A_is_paper": sp.simplify(A_val - lam * (sp.exp(alpha) - 1)) == 0,
        "implicit_is_paper": sp.simplify(implicit - paper_implicit) == 0,
        "S_in": S_in, "S_out": S_out,
        "master_residuals": residuals,
        "solves_master": all(r == 0 for r in residuals),
    }


def power(beta=sp.Symbol("beta", positive=True)):
    """The generalised model's law ``P_j = A e^{-alpha j}/j^beta`` with ``e^{-alpha} = (1-P0) z``,
    checked against detailed balance ``a_j P_j = b_{j+1} P_{j+1}`` (the sums that fix A and
    alpha are polylogarithms, solved numerically in exact.py)."""
    rates = make("power", beta=1.0)
    first, _ = ratios(rates)  # (1/M)/mu
    if not isinstance(beta, (sp.Expr, int, float)) or isinstance(beta, bool):
        raise TypeError(f"beta = {beta!r}: must be a number or a sympy expression")
    b = beta if isinstance(beta, sp.Expr) else (sp.Integer(beta) if isinstance(beta, int)
                                                else sp.Float(beta))
    q = sp.Symbol("q", positive=True)  # q = 1 - P0
    win = mu_ * q * k ** b
    wout = mu_ * (k + 1) ** b
    P_j = (1 - q) * z ** j * first * q ** (j - 1) / j ** b
    ratio = sp.simplify(P_j.subs(j, k + 1) / P_j.subs(j, k) - z * win / wout)
    form = sp.simplify(sp.powsimp(P_j * j ** b * (q * z) ** (-j), force=True))  # A, constant in j
    return {"law": P_j, "detailed_balance_residual": ratio,
            "detailed_balance": ratio == 0, "amplitude": form, "amplitude_constant": form.diff(j) == 0}


def biased_paper_equation():
    """The paper's stationary equation under eq. (expo2) against the correct one for m >= 2,
    both evaluated on the law ``A q^m/m`` (q = 1 - P0): returns ``(paper, correct)``,
    residuals divided by ``A q^m``; the correct one vanishes."""
    q, A = 1 - P0_, sp.Symbol("A", positive=True)

    def P(x):
        return A * q ** x / x

    paper = (j + 1) * P(j + 1) + (1 - P0_) * (j - 1) * P(j - 1) - P0_ * j * P(j)
    correct = (j + 1) * P(j + 1) + (1 - P0_) * (j - 1) * P(j - 1) - (2 - P0_) * j * P(j)
    return sp.simplify(paper / (A * q ** j)), sp.simplify(correct / (A * q ** j))
