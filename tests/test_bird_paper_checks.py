"""The Bird paper checks (Figs. 11-25) at their quick size pass (about 60 s in all)."""
import pytest

from granukin import paper_checks

BIRD_CHECKS = [n for n in paper_checks.names()
               if n[:5] in ("fig11", "fig12", "fig13", "fig14", "fig15", "fig16", "fig17", "fig18",
                            "fig19", "fig20", "fig21", "fig22", "fig23", "fig24", "fig25")]


def test_all_bird_checks_found():
    assert len(BIRD_CHECKS) == 15


@pytest.mark.parametrize("name", BIRD_CHECKS)
def test_quick_check_passes(name, tmp_path):
    check = paper_checks.run(name, "quick", tmp_path)
    assert check.passed, check.table()
    assert check.figure is not None and check.figure.exists()
