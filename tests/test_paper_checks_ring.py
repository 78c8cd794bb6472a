"""The quick sizes of the ring and wall-model paper checks (Figs. 1-10) pass and draw their
figures; the full sizes are run by hand: python -m granukin.paper_checks --full."""
import pytest

from granukin import paper_checks

SECTION_II = ["fig01_kadanoff", "fig02_temperature_vs_r", "fig03_energy_balance",
              "fig04_density_profiles", "fig05_correlation_1d", "fig06_d2_vs_r", "fig07_entropy",
              "fig08_velocity_pdf", "fig09_density_pdf", "fig10_box_temperature"]


@pytest.mark.parametrize("name", SECTION_II)
def test_quick_check_passes(name, tmp_path):
    check = paper_checks.run(name, "quick", tmp_path)
    assert check.rows, name
    assert check.passed, check.table()
    assert check.figure.exists() and check.figure.stat().st_size > 1000


def test_registry_and_bad_size(tmp_path):
    assert set(SECTION_II) <= set(paper_checks.names())
    with pytest.raises(ValueError, match="size = 'medium'"):
        paper_checks.run("fig01_kadanoff", "medium", tmp_path)
