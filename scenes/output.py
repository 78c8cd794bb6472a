"""PNG plots of curve-valued observables.

A curve observable carries a ``"plot"`` entry::

    {"x": "v", "y": ["pdf", "gaussian"], "yerr": {"pdf": "stderr"},
     "logx": False, "logy": True, "xlabel": "v", "ylabel": "P(v)", "step": False}

``y`` columns may be 2-D (one row per curve, e.g. density snapshots); ``step`` draws
histograms as steps.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np


def pyplot():
    """matplotlib.pyplot on the file-only Agg backend (no display needed)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save(fig, path: Path) -> Path:
    """Lay out, write as PNG and close a figure; returns the path."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    pyplot().close(fig)
    return path


def plot_curve(name: str, obs: dict, path: Path, result: dict | None = None) -> Path:
    plt = pyplot()
    spec = obs["plot"]
    x = np.asarray(obs[spec["x"]], dtype=float)
    fig, ax = plt.subplots(figsize=(6, 4.2))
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
