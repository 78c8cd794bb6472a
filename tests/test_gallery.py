"""The gallery (issue 22): figures, records and the page written per check, and a rerun that
resumes instead of running a finished check again."""
import json

import pytest

from granukin.paper_checks import gallery as G


def test_the_gallery_writes_the_page_and_resumes(tmp_path, monkeypatch):
    left = tmp_path / ".partial" / "sec4_unbiased" / "quick-0"   # pieces of an interrupted run
    left.mkdir(parents=True)
    verdicts = G.gallery(tmp_path, ["sec4_unbiased"], "quick", progress=lambda line: None)
    assert not (tmp_path / ".partial" / "sec4_unbiased").exists()  # removed with the record written
    assert verdicts == {"sec4_unbiased": "passed"}
    record = json.loads((tmp_path / "sec4_unbiased.json").read_text())
    assert record["size"] == "quick" and record["rows"] and (tmp_path / record["figure"]).is_file()
    page = (tmp_path / "README.md").read_text()
    assert "## sec4_unbiased" in page and "![sec4_unbiased](sec4_unbiased.png)" in page
    assert "1 of 1 checks done: 1 passed" in page

    def refuse(*args):
        raise AssertionError("a finished check was run again")
    monkeypatch.setattr(G, "run", refuse)
    assert G.gallery(tmp_path, ["sec4_unbiased"], "quick", progress=lambda line: None) == verdicts
    # another size is not the same record: it would run (and here refuses)
    with pytest.raises(AssertionError, match="run again"):
        G.gallery(tmp_path, ["sec4_unbiased"], "full", progress=lambda line: None)


def test_a_gallery_in_progress_lists_what_is_left(tmp_path):
    G.gallery(tmp_path, ["sec4_unbiased"], "quick", progress=lambda line: None)
    page = G.page(tmp_path, ["sec4_unbiased", "sec4_biased"], "quick")
    assert "1 of 2 checks done" in page and "Still to run: sec4_biased." in page
