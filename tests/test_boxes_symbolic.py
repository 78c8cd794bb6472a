"""Sympy derivations of section IV, substituted back into the master equation."""
from granukin.boxes import coarse, symbolic


def test_unbiased_law():
    d = symbolic.unbiased()
    assert d["c_is_paper"] and d["A_is_paper"] and d["solves_master"]


def test_biased_law():
    d = symbolic.biased()
    assert d["z_is_one"] and d["A_is_paper"] and d["implicit_is_paper"] and d["solves_master"]
    assert d["S_in"] == 1 and d["S_out"] == 1


def test_power_law_form():
    d = symbolic.power()
    assert d["detailed_balance"] and d["amplitude_constant"]


def test_paper_stationary_equation_typo():
    paper, correct = symbolic.biased_paper_equation()
    assert correct == 0 and paper != 0


def test_negative_binomial_tends_to_poisson():
    assert all(ok for _, ok in coarse.poisson_limit(range(4)).values())
