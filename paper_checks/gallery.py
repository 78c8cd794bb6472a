"""The gallery: every paper check's figure, claim, numbers and verdict on one page.

``python -m granukin.paper_checks --full --gallery docs/paper/`` runs the checks at the
paper's sizes into ``docs/paper/``: each check's PNG, its record ``NAME.json`` (rows,
verdict, notes, size, run time, version) and ``README.md``, the page, rewritten after every
check. It resumes: a check whose record exists at the same size and from the same source
(the SHA-256 of its module) is not run again, so an interrupted gallery (full sizes take
hours on two cores) goes on where it stopped, a changed check runs anew, and the page lists
the checks still to run.
"""
from __future__ import annotations

import hashlib
import importlib
import json
import os
import shutil
import time
from dataclasses import asdict
from pathlib import Path

from . import FAILED, NOT_JUDGED, PASSED, names, run

VERDICT_WORDS = {PASSED: "**passed**", FAILED: "**failed**", NOT_JUDGED: "not judged at this size"}


def record_path(folder: Path, name: str) -> Path:
    return folder / f"{name}.json"


def source(name: str) -> str:
    """SHA-256 of the check's module file."""
    module = importlib.import_module(f"granukin.paper_checks.{name}")
    return hashlib.sha256(Path(module.__file__).read_bytes()).hexdigest()


def done(folder: Path, name: str, size: str) -> bool:
    """Whether ``folder`` holds a finished record of ``name`` at ``size`` from its current source."""
    path = record_path(folder, name)
    if not path.is_file():
        return False
    try:
        record = json.loads(path.read_text())
    except (OSError, ValueError):
        return False
    return record.get("size") == size and record.get("source") == source(name)


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def run_one(folder: Path, name: str, size: str) -> dict:
    """Run one check into ``folder`` and write its record (only once it has finished)."""
    from granukin.scenes.scene import version

    t0 = time.perf_counter()
    check = run(name, size, folder)
    record = {**asdict(check), "figure": check.figure.name if check.figure else None,
              "verdict": check.verdict, "judged": list(check.judged()),
              "wall_s": round(time.perf_counter() - t0, 1), "version": version(),
              "claim": claim_of(name), "source": source(name)}
    _write_atomic(record_path(folder, name), json.dumps(record, indent=1, default=float))
    shutil.rmtree(folder / ".partial" / name, ignore_errors=True)   # its pieces (pieces.py)
    return record


def claim_of(name: str) -> str:
    """The first paragraph of the check's docstring: the caption's claim and what is measured."""
    doc = importlib.import_module(f"granukin.paper_checks.{name}").__doc__ or ""
    return " ".join(doc.strip().split("\n\n")[0].split())


def _cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def page(folder: Path, chosen: list[str], size: str) -> str:
    """The gallery page: a summary line, then per check its figure, claim, rows and notes."""
    records = {n: json.loads(record_path(folder, n).read_text()) for n in chosen if done(folder, n, size)}
    missing = [n for n in chosen if n not in records]
    counts = {v: sum(r["verdict"] == v for r in records.values()) for v in (PASSED, FAILED, NOT_JUDGED)}
    lines = ["# The paper's figures and claims, measured", "",
             f"Written by `python -m granukin.paper_checks{' --full' if size == 'full' else ''} --gallery "
             f"{folder.as_posix()}/` ({size} sizes; rerun it to resume). Each check: our figure, the "
             "claim, every number with its standard error beside the paper's, the verdict, and the "
             "reading or departure it depends on (the row's last column). A check *passed* when every "
             "claim of the paper it lists was judged and agrees, *failed* when a row disagrees, and is "
             "*not judged* otherwise; side rows (our identities, the other reading) carry no verdict.", "",
             f"{len(records)} of {len(chosen)} checks done: {counts[PASSED]} passed, {counts[FAILED]} failed, "
             f"{counts[NOT_JUDGED]} not judged."]
    if missing:
        lines.append(f"Still to run: {', '.join(missing)}.")
    lines.append("")
    for name in chosen:
        if name not in records:
            continue
        r = records[name]
        judged, claims = r.get("judged", (0, 0))
        lines += [f"## {name}: {r['title']}", "",
                  f"Verdict: {VERDICT_WORDS[r['verdict']]} ({judged} of {claims} claims judged; "
                  f"{r['wall_s']:g} s, version {r['version']}).", "",
                  r.get("claim", ""), ""]
        if r.get("figure"):
            lines += [f"![{name}]({r['figure']})", ""]
        lines += ["| quantity | measured | paper | verdict | how judged, reading, departure |",
                  "|---|---|---|---|---|"]
        for row in r["rows"]:
            err = "" if row["stderr"] is None else f" ± {row['stderr']:.3g}"
            verdict = {True: "agrees", False: "**disagrees**", None: "not judged" if row["claim"] else "side"}
            lines.append(f"| {_cell(row['quantity'])} | {row['measured']:.4g}{err} | {_cell(row['paper'])} | "
                         f"{verdict[row['agrees']]} | {_cell(row['tolerance'])} |")
        if r.get("notes"):
            lines += ["", f"Note: {r['notes']}"]
        lines.append("")
    return "\n".join(lines)


def gallery(folder, chosen: list[str] | None = None, size: str = "full", progress=print) -> dict:
    """Run every check of ``chosen`` (default all) not yet done at ``size`` into ``folder``,
    rewriting the page after each; returns {name: verdict} of the checks done."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    chosen = names() if chosen is None else chosen
    for name in chosen:
        if done(folder, name, size):
            continue
        progress(f"gallery: running {name} ({size})")
        rec = run_one(folder, name, size)
        progress(f"gallery: {name} {rec['verdict']} in {rec['wall_s']:g} s")
        _write_atomic(folder / "README.md", page(folder, chosen, size))
    _write_atomic(folder / "README.md", page(folder, chosen, size))
    return {n: json.loads(record_path(folder, n).read_text())["verdict"]
            for n in chosen if done(folder, n, size)}
