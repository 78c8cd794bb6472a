"""The run loop shared by the particle models: burn-in, then production chunks observed.

A failure inside the loop (e.g. :class:`granukin.langevin.base.InelasticCollapse`) keeps what was
measured: the exception is re-raised with ``err.partial`` holding the observables of the
production time completed. ``progress.stop`` (a first Ctrl-C) ends the run at the next
chunk with the observables so far.
"""
from __future__ import annotations

from typing import Callable


class Silent:
    """A progress that draws nothing and never asks to stop (the default of
    :func:`simulate`; ``scenes.progress.Progress`` draws a bar and turns Ctrl-C into
    ``stop``)."""

    stop = False
    total = 0.0

    def update(self, done: float) -> None:
        """Nothing to draw."""


def chunk_steps(sim, sample_every: float) -> int:
    """Steps per chunk so that a chunk lasts ``sample_every`` (at least one step)."""
    return max(1, int(round(sample_every / sim.dt)))


def simulate(sim, observers, *, burn_in: float, duration: float, sample_every: float,
             results: Callable[[], dict], progress=None) -> dict:
    """Run ``sim`` for ``burn_in`` then ``duration`` (model time), calling every observer
    after each production chunk of ``sample_every``; return ``results()``.

    ``observers`` is an iterable of :class:`granukin.langevin.observables.Observer`; ``progress``
    (optional, default :class:`Silent`) has ``total``, ``update(done)`` and ``stop``.
    """
    progress = Silent() if progress is None else progress
    n = chunk_steps(sim, sample_every)
    chunk_time = n * sim.dt
    n_burn = int(round(burn_in / chunk_time))
    n_prod = max(1, int(round(duration / chunk_time)))
    progress.total = (n_burn + n_prod) * chunk_time
    done = 0
    measured = 0                 # production chunks observed
    try:
        for _ in range(n_burn):
            if progress.stop:
                break
            sim.advance(n)
            done += 1
            progress.update(done * chunk_time)
        for _ in range(n_prod):
            if progress.stop:
                break
            chunk = sim.advance(n)
            for obs in observers:
                obs.observe(sim, chunk)
            measured += 1
            done += 1
            progress.update(done * chunk_time)
    except Exception as err:
        err.partial = results() if measured > 1 else {}
        raise
    return results() if measured else {}
