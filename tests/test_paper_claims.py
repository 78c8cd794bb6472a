"""The paper checks of claims stated in the text (issue 22, "Claims of the paper not yet
checked"), at their quick size: each verdict as it stands, and that every claim the quick
size can decide is a claim row with a verdict (True or False), never a pass without one.
Seeds are stated in each module's docstring. Full sizes are run by hand:
python -m granukin.paper_checks --full NAME."""
from functools import lru_cache

import pytest

from granukin import paper_checks
from granukin.paper_checks import NOT_JUDGED


@lru_cache(maxsize=None)
def quick(name, out):
    return paper_checks.run(name, "quick", out)


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    return str(tmp_path_factory.mktemp("paper_claims"))


def rows(check, start):
    found = [r for r in check.rows if r.quantity.startswith(start)]
    assert found, (start, check.table())
    return found


def test_thermodynamic_limit(out):
    """T_g and d2 at N = 400 and 800 agree within their tolerance, each a claim with a
    verdict; the flatness needs the full size (its tolerance is over half its excess)."""
    check = quick("sec2_thermodynamic_limit", out)
    assert check.verdict == NOT_JUDGED, check.table()
    for q in ("T_g", "d2"):
        (row,) = rows(check, f"{q}(N=800) - {q}(N=400)")
        assert row.claim and row.agrees is True, check.table()
    (flat,) = rows(check, "flatness(N=800)")
    assert flat.claim and flat.agrees is None and "cannot resolve" in flat.tolerance
    assert all(not r.claim and r.agrees is None for r in rows(check, "T_g at N ="))
    assert check.figure.exists() and check.figure.stat().st_size > 1000
