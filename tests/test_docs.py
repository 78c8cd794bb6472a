"""The API reference (docs/api) builds from the docstrings with no warning, as CI builds it:
``python3 -m sphinx -W --keep-going -b html -q docs/api OUT`` from the repository root (sphinx
is in the test extra). About 30 s: it imports the packages; no numba kernel is compiled."""
import html
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _text(path):
    return html.unescape(re.sub(r"<[^>]+>", "", path.read_text(encoding="utf-8")))


def test_api_reference_builds_without_warnings(tmp_path):
    out = tmp_path / "html"
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-b", "html",
                           "-q", "docs/api", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, f"sphinx failed ({proc.returncode}):\n{proc.stderr}{proc.stdout}"
    pages = {name: _text(out / f"{name}.html")
             for name in ("index", "genindex", "langevin", "boxes", "meanfield", "scenes")}
    # the packages' own names, then their modules' (one entry each in the index)
    assert "granukin.langevin.Ring" in pages["langevin"] and "granukin.langevin.ring.Ring" in pages["langevin"]
    assert "granukin.boxes.simulate" in pages["boxes"] and "granukin.boxes.gillespie.simulate" in pages["boxes"]
    assert "granukin.meanfield.solve" in pages["meanfield"] and "granukin.scenes.run" in pages["scenes"]
    index = pages["genindex"]
    assert "Ring (class in granukin.langevin.ring)" in index
    assert "simulate() (in module granukin.boxes.gillespie)" in index
    # public names only: no private module or name starting with "_"
    entries = re.findall(r"^\s*(\S+?)(?:\(\))? \(", index, flags=re.M)
    assert entries and not [e for e in entries if e.startswith("_")]
    assert not re.search(r"\b(langevin|boxes|meanfield|scenes)(\.\w+)*\._", index)
