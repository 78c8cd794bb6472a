"""Figures drawn without pyplot, for every PNG the toolkit writes.

:func:`subplots` makes a :class:`matplotlib.figure.Figure` directly and :func:`save` writes
it with ``Figure.savefig``, which picks the PNG canvas itself: no figure is registered with
pyplot and no matplotlib backend is ever set or switched, so writing results from a Jupyter
session or a GUI program leaves its backend as it was.

:func:`plot_snapshot` draws one configuration of a particle model (paper Figs. 4 and 11).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .spatial.measures import as_points


def subplots(nrows: int = 1, ncols: int = 1, *, figsize=None, **kwargs):
    """``(fig, axes)`` as ``pyplot.subplots`` returns them, on a new Figure with tight layout
    (``kwargs`` go to :meth:`matplotlib.figure.Figure.subplots`: sharex, squeeze, ...)."""
    # imported here: matplotlib takes about a second to import, and most runs draw nothing
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="tight")
    return fig, fig.subplots(nrows, ncols, **kwargs)


def save(fig, path) -> Path:
    """Write a figure as PNG (110 dpi); returns the path."""
    fig.savefig(path, dpi=110)
    return path


def plot_snapshot(x, L: float, path, title: str = "", bins: int = 50) -> Path:
    """PNG of one configuration: scatter of the first two coordinates (d >= 2, Fig. 11)
    or a histogram of the positions (d = 1, Fig. 4); returns the path."""
    x = np.mod(as_points(x), L)
    fig, ax = subplots(figsize=(5, 5) if x.shape[1] > 1 else (6, 3.5))
    if x.shape[1] == 1:
        ax.hist(x[:, 0], bins=bins, range=(0, L), histtype="step")
        ax.axhline(x.shape[0] / bins, ls="--", c="k", lw=0.8)
        ax.set_xlabel("x")
        ax.set_ylabel("particles per bin")
    else:
        if x.shape[0] > 20000:  # pixels: a scatter of that many markers is slow and a blot
            ax.plot(x[:, 0], x[:, 1], ",", c="k")
        else:
            ax.scatter(x[:, 0], x[:, 1], s=1, c="k")
        ax.set_xlim(0, L)
        ax.set_ylim(0, L)
        ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    return save(fig, path)
