"""Scene validation errors, and what a scene will cost.

Parameters are declared in the backend (:mod:`granukin.langevin.params`, re-exported here); the scene
loader checks every key, type and range against them before any work starts, and a failure
is a :class:`SceneError` naming the key, the value given and what is allowed.
"""
from __future__ import annotations

import functools
import os
from dataclasses import dataclass

from granukin.langevin.params import REQUIRED, Param, ParameterError, positive, validate_table

__all__ = ["REQUIRED", "Budget", "Param", "ParameterError", "SceneError", "positive", "validate_table"]


class SceneError(ParameterError):
    """A scene is malformed: the message names the key, the value and what is allowed."""


def scene_errors(load):
    """``load`` with the backend's :class:`ParameterError` raised as :class:`SceneError`
    (the scene layer's entry points raise only the latter)."""
    @functools.wraps(load)
    def wrapped(*args, **kwargs):
        try:
            return load(*args, **kwargs)
        except SceneError:
            raise
        except ParameterError as err:
            raise SceneError(str(err)) from None
    return wrapped


@dataclass(frozen=True)
class Budget:
    """What a scene will cost, estimated before it runs (a model's ``plan``).

    ``memory`` (bytes, peak) and ``seconds`` (one core; 0 where there is no estimate);
    ``basis`` and ``time_basis`` name the keys and per-unit figures each comes from, e.g.
    ``"params.N = 200 rods at ~100 bytes each"``.
    """

    memory: float
    seconds: float
    basis: str
    time_basis: str = ""


def physical_memory() -> float:
    """Bytes of memory of this machine."""
    return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))


def size(n_bytes: float) -> str:
    """``n_bytes`` in words: '3.1 GB'."""
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if n_bytes >= scale:
            return f"{n_bytes / scale:.3g} {unit}"
    return f"{n_bytes / 1e3:.3g} kB"


def duration_words(seconds: float) -> str:
    """``seconds`` in words: '2.5 h'."""
    for unit, scale in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= scale:
            return f"{seconds / scale:.3g} {unit}"
    return f"{seconds:.3g} s"


def refuse_beyond_duration(duration: float, intervals) -> None:
    """Raise :class:`SceneError` for the first ``(key, value)`` of ``intervals`` (a time
    step, a sampling interval; None: not used) longer than the run's ``duration``."""
    for key, value in intervals:
        if value is not None and value > duration:
            raise SceneError(f"{key} = {value!r}: must not exceed time.duration = {duration!r}")


def refuse_beyond_memory(budget: Budget, fraction: float = 0.8) -> None:
    """Raise :class:`SceneError` where ``budget`` needs more than ``fraction`` of this
    machine's memory."""
    have = physical_memory()
    if budget.memory > fraction * have:
        raise SceneError(f"{budget.basis}: the run needs about {size(budget.memory)} of memory, "
                         f"more than {fraction:.0%} of this machine's {size(have)}")
