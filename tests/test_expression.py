"""langevin.expression: the one parser of expression keys, read as data.

Valid text gives the sympy expression sympy itself would read (the reference, used here in
the tests only, on text we generate); refused text names the key, the text and the reason.
"""
import pytest
import sympy as sp
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from granukin.langevin.expression import MAX_DEPTH, MAX_EXPONENT, MAX_LENGTH, ExpressionError, parse

m, P0, N, M = sp.symbols("m P0 N M", real=True)
SYMBOLS = {"m": m, "P0": P0, "N": N, "M": M}


def reference(text):
    """What sympy makes of ``text`` (trusted text only: this evaluates it)."""
    return sp.sympify(text, locals=dict(SYMBOLS))


@pytest.mark.parametrize("text, value", [
    ("-2**2", -4), ("2**-1", sp.Rational(1, 2)), ("2**3**2", 512), ("2^3", 8), ("(1 + 2)*3", 9),
    ("1/M", 1 / M), ("m/N*M", m * M / N), ("-m + +m", 0), ("1e-3", sp.Float(0.001)), (".5", sp.Float(0.5)),
    ("pi", sp.pi), ("exp(1)", sp.E), ("E", sp.E), ("log(8, 2)", 3), ("Max(m, 1, 2)", sp.Max(m, 2)),
    ("Piecewise((1/M, Eq(m, 0)), ((1 - P0)*m/N, True))",
     sp.Piecewise((1 / M, sp.Eq(m, 0)), ((1 - P0) * m / N, True))),
    ("Piecewise((1, m <= 2), (0, True))", sp.Piecewise((1, m <= 2), (0, True))),
    ("Piecewise((1, And(m > 0, m < 3)), (0, True))", sp.Piecewise((1, sp.And(m > 0, m < 3)), (0, True))),
    ("Piecewise((1, m != 2), (0, True))", sp.Piecewise((1, sp.Ne(m, 2)), (0, True))),
])
def test_values_and_precedence(text, value):
    assert parse(text, SYMBOLS, "W_in") == value


@pytest.mark.parametrize("text, words", [
    ("m.x", "character '.' at position 1"),
    ("x", "unknown symbol 'x' at position 0"),
    ("foo(m)", "unknown function 'foo'"),
    ("exp", "must be called"),
    ("m <", "expected a number"),
    ("m < 1", "a condition is allowed only inside"),
    ("(m, True)", "a pair (value, condition)"),
    ("Piecewise(m)", "each argument of Piecewise"),
    ("Eq(m)", "Eq takes exactly 2"),
    ("And(m, True)", "must be conditions"),
    ("m*True", "a condition is allowed only inside"),
    ("m**1001", f"exceeds {MAX_EXPONENT}"),
    ("1/0", "a constant part evaluates to"),
    ("sqrt(-1)", "a constant part evaluates to"),
    ("10**308*10", "a constant part evaluates to inf"),
    ("floor(exp(exp(100)))", "a constant part evaluates to inf"),
    ("-" * (MAX_DEPTH + 1) + "m", f"nested more than {MAX_DEPTH}"),
    ("m+" * MAX_LENGTH + "m", f"longer than {MAX_LENGTH}"),
    ("1" * 41, "more than 40 characters"),
    ("(m", "expected ')'"),
    ("m)", "unexpected ')'"),
])
def test_refusals_say_why_in_one_line(text, words):
    with pytest.raises(ExpressionError) as info:
        parse(text, SYMBOLS, "rates.W_in")
    message = str(info.value)
    assert message.startswith("rates.W_in = ")
    assert words in message
    assert "\n" not in message
    assert "an expression may contain" in message


def test_text_must_be_a_string():
    with pytest.raises(ExpressionError, match="must be a string"):
        parse(3, SYMBOLS, "g")


# -- generated expressions: the same sympy value as sympy's own reading -----------------
_NUMBER = st.one_of(st.integers(0, 50).map(str),
                    st.floats(0.01, 100.0, allow_nan=False).map(lambda x: repr(round(x, 3))))
_LEAF = st.one_of(st.sampled_from(sorted(SYMBOLS)), _NUMBER, st.sampled_from(["pi", "E"]))
_UNARY = ["exp", "sqrt", "Abs", "sign", "tanh", "floor", "ceiling", "sin", "cos", "atan", "erf"]


def _grow(children):
    return st.one_of(
        st.tuples(children, st.sampled_from(["+", "-", "*"]), children).map(lambda t: f"({t[0]} {t[1]} {t[2]})"),
        st.tuples(children, st.sampled_from(sorted(SYMBOLS))).map(lambda t: f"({t[0]})/{t[1]}"),
        st.tuples(children, st.integers(0, 3)).map(lambda t: f"({t[0]})**{t[1]}"),
        st.tuples(st.sampled_from(_UNARY), children).map(lambda t: f"{t[0]}({t[1]})"),
        children.map(lambda t: f"-{t}"),
        st.tuples(st.sampled_from(["Min", "Max"]), children, children).map(lambda t: f"{t[0]}({t[1]}, {t[2]})"),
        st.tuples(children, st.sampled_from(["<", "<=", ">", ">="]), children, children)
          .map(lambda t: f"Piecewise(({t[2]}, {t[0]} {t[1]} {t[0]} + 1), ({t[3]}, True))"),
    )


EXPRESSIONS = st.recursive(_LEAF, _grow, max_leaves=12)


@settings(max_examples=400, deadline=None)
@given(EXPRESSIONS)
def test_generated_expressions_read_as_sympy_reads_them(text):
    try:
        ours = parse(text, SYMBOLS, "W_in")
    except ExpressionError as err:   # only constants outside the doubles are ours to refuse
        assert "a constant part evaluates to" in str(err)
        assume(False)
    assert ours == reference(text)
