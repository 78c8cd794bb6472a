"""``granular plot DIR``: each scalar observable of a sweep against one axis, one curve per
value of the other axes (as the paper's Figs. 2, 6, 7: T_g against r, a curve per tau).

Replicas are averaged: the error bar is the standard error of their mean,
std(ddof=1)/sqrt(n), over the n replicas that finished; with one replica it is the run's
own (block-averaged) standard error.
"""
from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from granukin.langevin.plotting import save, subplots

from .collect import Table, collect
from .output import check_folder
from .spec import SceneError


def replica_mean(table: Table, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Mean over the replica axis and its standard error (arrays over the other axes)."""
    value, err = table.values[name], table.stderr[name]
    if "replica" not in table.dims:
        return value, err
    axis = table.dims.index("replica")
    n = np.sum(np.isfinite(value), axis=axis)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.nansum(value, axis=axis) / n
        spread = np.sqrt(np.nansum((value - np.expand_dims(mean, axis)) ** 2, axis=axis)
                         / (n - 1) / n)
        single = np.nanmax(np.where(np.isfinite(value), err, -np.inf), axis=axis)
    return np.where(n > 0, mean, np.nan), np.where(n >= 2, spread, np.where(n == 1, single, np.nan))


def _wide(values) -> bool:
    """Log axis for positive values spanning at least two decades."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    return v.size > 1 and np.all(v > 0) and v.max() / v.min() >= 100


def plot(out, x: str | None = None) -> list[Path]:
    """Draw ``DIR/plots/NAME.png`` for each scalar observable; return the paths.

    ``x`` is the axis along the abscissa (default: the last axis, replica aside, with more
    than one value). ``DIR/plots`` belongs to this function: any other PNG there (of an
    observable the sweep no longer has) is removed, so the folder shows only this sweep.
    """
    table = collect(out)
    axes = [a for a in table.sweep.axes if a.name != "replica"]
    if not axes:
        raise SceneError("plot: the sweep has no axis other than replica to plot against")
    names = [a.name for a in axes]
    if x is None:
        x = next((a.name for a in reversed(axes) if len(a.values) > 1), names[-1])
    if x not in names:
        raise SceneError(f"--x {x!r}: not an axis of this sweep; axes: " + ", ".join(names))
    xaxis = axes[names.index(x)]
    others = [a for a in axes if a.name != x]
    folder = check_folder("DIR", Path(out) / "plots")
    folder.mkdir(exist_ok=True)
    fixed = ", ".join(f"{a.name} = {a.values[0]!r}" for a in others if len(a.values) == 1)
    varying = [a for a in others if len(a.values) > 1]
    paths = []
    for name in table.values:
        mean, err = replica_mean(table, name)
        fig, ax = subplots(figsize=(6, 4.2))
        for combo in itertools.product(*(range(len(a.values)) for a in varying)):
            index = []
            for a in axes:
                if a.name == x:
                    index.append(slice(None))
                elif len(a.values) == 1:
                    index.append(0)
                else:
                    index.append(combo[varying.index(a)])
            y, e = mean[tuple(index)], err[tuple(index)]
            label = ", ".join(f"{a.name} = {a.values[k]!r}" for a, k in zip(varying, combo))
            ax.errorbar(xaxis.values, y, e, marker="o", ms=3, capsize=2, label=label or None)
        if _wide(xaxis.values):
            ax.set_xscale("log")
        if _wide(mean):
            ax.set_yscale("log")
        ax.set_xlabel(x)
        ax.set_ylabel(name)
        title = f"{table.sweep.base['model']}: {name}" + (f" ({fixed})" if fixed else "")
        if "replica" in table.dims:
            title += f", mean of {len(table.sweep.axes[-1].values)} replicas"
        ax.set_title(title, fontsize=9)
        if varying:
            ax.legend(fontsize=7)
        path = save(fig, folder / f"{name}.png")
        paths.append(path)
    for stale in set(folder.glob("*.png")) - set(paths):
        stale.unlink()
    return paths
