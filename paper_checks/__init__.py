"""Paper checks: one module per figure or claim of the paper, measured against it.

Each check module (``fig*.py`` or ``sec*.py`` here) defines ``TITLE`` and
``run(size, out) -> Check``: ``size`` is ``"quick"`` (seconds; run by the tests) or
``"full"`` (the paper's sizes, minutes to hours), ``out`` the folder for its PNG.
``python -m granukin.paper_checks [--full] [NAME ...] [-o DIR]`` runs them and prints, for every
quantity, what was measured beside the paper's number.
"""
from __future__ import annotations

import importlib
import pkgutil
from dataclasses import dataclass, field
from pathlib import Path


@dataclass
class Row:
    """One measured quantity beside the paper's value.

    ``agrees`` is the check's verdict: the measurement lies within ``tolerance`` of the
    paper's number (``tolerance`` says how it was derived: k standard errors, or the
    paper's own quoted precision), or ``None`` where no verdict is given (no number in the
    paper, or a size too small to decide); ``tolerance`` then says why.
    """

    quantity: str
    measured: float
    stderr: float | None
    paper: float | str | None
    agrees: bool | None
    tolerance: str = ""

    def __post_init__(self):
        self.measured = float(self.measured)
        self.stderr = None if self.stderr is None else float(self.stderr)
        self.agrees = None if self.agrees is None else bool(self.agrees)


@dataclass
class Check:
    name: str
    title: str
    size: str
    rows: list[Row] = field(default_factory=list)
    figure: Path | None = None
    notes: str = ""

    @property
    def passed(self) -> bool:
        return all(r.agrees is not False for r in self.rows) and bool(self.rows)

    def table(self) -> str:
        lines = [f"{self.name}: {self.title}  [{self.size}]  {'PASS' if self.passed else 'FAIL'}"]
        for r in self.rows:
            err = f" ± {r.stderr:.3g}" if r.stderr is not None else ""
            verdict = {True: "agrees", False: "DISAGREES", None: "not judged:"}[r.agrees]
            lines.append(f"  {r.quantity:<38} measured {r.measured:.4g}{err:<12} paper {r.paper!s:<12}"
                         f" {verdict} {r.tolerance}")
        if self.figure:
            lines.append(f"  figure: {self.figure}")
        if self.notes:
            lines.append(f"  note: {self.notes}")
        return "\n".join(lines)


def names() -> list[str]:
    """All check modules, in figure order."""
    here = Path(__file__).parent
    return sorted(m.name for m in pkgutil.iter_modules([str(here)])
                  if m.name.startswith(("fig", "sec")))


def run(name: str, size: str = "quick", out: str | Path = "paper_checks_out") -> Check:
    """Run one check at ``size`` and write its figure into ``out``."""
    if size not in ("quick", "full"):
        raise ValueError(f"size = {size!r}: must be 'quick' or 'full'")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    module = importlib.import_module(f"granukin.paper_checks.{name}")
    return module.run(size, out)
