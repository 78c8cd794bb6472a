"""The code passes ruff with the project's rules (ruff.toml: pyflakes, syntax errors, import
order), as CI runs it: ``python3 -m ruff check .`` from the repository root."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_ruff_check_passes():
    done = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "."], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, (f"ruff check . exited with {done.returncode}:\n"
                                  f"{done.stdout}{done.stderr}")
