"""Output folders and the PNG plots of curve-valued observables.

An output folder (``granular run -o``, ``granular sweep -o``, ``granular plot DIR``) is
checked before any work by :func:`check_folder`; :func:`earlier_result` applies the rule that
a run never silently mixes with or overwrites an earlier one (README, "Reliability").

A curve observable carries a ``"plot"`` entry::

    {"x": "v", "y": ["pdf", "gaussian"], "yerr": {"pdf": "stderr"},
     "logx": False, "logy": True, "xlabel": "v", "ylabel": "P(v)", "step": False}

``y`` columns may be 2-D (one row per curve, e.g. density snapshots); ``step`` draws
histograms as steps. Figures come from :mod:`granukin.langevin.plotting`, which never sets or switches
the matplotlib backend.
"""
from __future__ import annotations

import errno
import json
import os
from pathlib import Path

import numpy as np

from granukin.langevin.plotting import save, subplots

from .spec import SceneError


class OutputError(SceneError):
    """An output folder that cannot or may not be written (the message names the option)."""


def check_folder(option: str, path) -> Path:
    """Refuse, before any work, a folder that cannot take output; return it as a Path.

    ``path`` need not exist: then its nearest existing parent is tried, as ``mkdir -p`` would
    need it. A probe file is created, written (4 KiB, synced) and removed there, so a folder
    without write permission, on a read-only filesystem or on a full disk is refused now
    rather than after the run. Raises :class:`OutputError` naming ``option``, the path and why.
    """
    path = Path(path)
    base = path
    while not base.exists() and base != base.parent:
        base = base.parent
    if not base.is_dir():
        where = "" if base == path else f"{str(base)!r} "
        raise OutputError(f"{option} {str(path)!r}: {where}is a file, not a folder")
    probe = base / f".granular-probe-{os.getpid()}"
    try:
        fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        try:
            os.write(fd, bytes(4096))
            os.fsync(fd)
        finally:
            os.close(fd)
            probe.unlink()
    except OSError as err:
        why = "the disk is full" if err.errno == errno.ENOSPC else (err.strerror or str(err)).lower()
        raise OutputError(f"{option} {str(path)!r}: cannot write in {str(base)!r}: {why}") from None
    return path


def earlier_result(option: str, out, overwrite: bool) -> dict | None:
    """The result an ``-o`` folder of ``granular run`` already holds, or None if it holds none.

    A folder with a ``result.json`` is refused unless ``overwrite``; then the earlier result
    is returned (``{}`` if its result.json cannot be read) for :func:`granukin.scenes.scene.write` to
    replace. A sweep folder (``sweep.json``) is always refused.
    """
    out = Path(out)
    if (out / "sweep.json").exists():
        raise OutputError(f"{option} {str(out)!r}: holds a sweep (sweep.json); a run never writes "
                          "into a sweep folder: use another folder")
    record = out / "result.json"
    if not record.exists():
        return None
    if not overwrite:
        raise OutputError(f"{option} {str(out)!r}: holds the result of an earlier run "
                          "(result.json); use another folder, or --overwrite to replace it")
    try:
        return json.loads(record.read_text())
    except (OSError, ValueError):
        return {}


def result_files(result: dict) -> list[str]:
    """Names of the files :func:`granukin.scenes.scene.write` writes for ``result``: result.json,
    arrays.npz (when there is a curve) and NAME.png for each curve with a plot."""
    curves = {name: obs for name, obs in result.get("observables", {}).items()
              if isinstance(obs, dict) and "value" not in obs}
    return (["result.json"] + (["arrays.npz"] if curves else [])
            + [f"{name}.png" for name, obs in curves.items() if "plot" in obs])


def plot_curve(name: str, obs: dict, path: Path, result: dict | None = None) -> Path:
    """Draw the curve observable ``obs`` as its ``"plot"`` entry says, titled with ``name``
    (and the model and main parameters of ``result``), into the PNG ``path``."""
    spec = obs["plot"]
    x = np.asarray(obs[spec["x"]], dtype=float)
    fig, ax = subplots(figsize=(6, 4.2))
    yerr = spec.get("yerr", {})
    for col in spec["y"]:
        y = np.asarray(obs[col], dtype=float)
        rows = y if y.ndim == 2 else y[None, :]
        for k, row in enumerate(rows):
            label = col if rows.shape[0] == 1 else f"{col} {k}"
            style = spec.get("style", {}).get(col, "-")
            if spec.get("step"):
                ax.step(x, row, where="mid", label=label)
            elif col in yerr:
                ax.errorbar(x, row, yerr=np.asarray(obs[yerr[col]], dtype=float), fmt=style,
                            ms=3, capsize=1.5, label=label)
            else:
                ax.plot(x, row, style, ms=3, label=label)
    if spec.get("logx"):
        ax.set_xscale("log")
    if spec.get("logy"):
        ax.set_yscale("log")
        # the measured columns set the range: a model curve (e.g. the Gaussian) would
        # otherwise stretch it over decades where there is no data
        measured = [np.asarray(obs[c], dtype=float).ravel() for c in (yerr or spec["y"])]
        positive = np.concatenate(measured)
        positive = positive[positive > 0]
        if positive.size:
            ax.set_ylim(positive.min() / 3, positive.max() * 3)
    ax.set_xlabel(spec.get("xlabel", spec["x"]))
    ax.set_ylabel(spec.get("ylabel", name))
    title = spec.get("title", name)
    if result is not None:
        p = result.get("scene", {}).get("params", {})
        shown = ", ".join(f"{k}={p[k]}" for k in ("N", "tau", "r", "M", "beta") if k in p)
        title = f"{title}  ({result.get('model', '')}: {shown})"
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8)
    return save(fig, path)
