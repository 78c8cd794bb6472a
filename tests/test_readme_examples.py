"""Every ```python block of the READMEs runs as written.

The blocks of one file run in order in one fresh namespace (a later block may use what an
earlier one defined), in a temporary working directory (a block may write files). A failure
names the file, the block's number and its first line in the file, with the traceback.
The examples are sized to run in seconds; all of them together take under a minute.
"""
import re
import traceback
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
#: the package READMEs, each with Python examples (the main README shows the command line)
READMES = ["langevin/README.md", "boxes/README.md", "meanfield/README.md"]
FENCE = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.MULTILINE | re.DOTALL)


def python_blocks(text: str) -> list[tuple[int, str]]:
    """(line number of the block's first code line, code) for every ```python block."""
    return [(text.count("\n", 0, m.start(1)) + 1, m.group(1)) for m in FENCE.finditer(text)]


def test_fence_extraction():
    text = "intro\n```python\na = 1\n```\n\n```toml\nb = 2\n```\n```python\nprint(a)\n```\n"
    assert python_blocks(text) == [(3, "a = 1\n"), (10, "print(a)\n")]


@pytest.mark.parametrize("name", READMES)
def test_readme_examples_run(name, tmp_path, monkeypatch):
    path = ROOT / name
    blocks = python_blocks(path.read_text(encoding="utf-8"))
    assert blocks, f"{name}: no ```python block found"
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "__readme__"}
    for k, (line, code) in enumerate(blocks, start=1):
        where = f"{name}, python block {k} of {len(blocks)} (line {line})"
        try:
            exec(compile(code, f"{name}:block{k}", "exec"), namespace)
        except Exception:
            pytest.fail(f"{where} failed:\n{traceback.format_exc()}", pytrace=False)
