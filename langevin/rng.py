"""One randomness convention for every model (numpy's NEP 19).

Every model and simulation function takes ``rng``: ``None`` (fresh entropy from the
operating system), an ``int`` >= 0, a ``numpy.random.SeedSequence`` or a
``numpy.random.Generator``. An int means ``SeedSequence(int)``, and a scene's ``seed`` is
passed as that same SeedSequence, so the same int gives the same numbers through the
Python API and through a scene. A model that needs several independent streams spawns
them from the SeedSequence; a Generator contributes a fresh child of its own seed
sequence each time it is passed, so passing one Generator to two models gives them
independent streams.
"""
from __future__ import annotations

import numpy as np

from .params import ParameterError


def seed_sequence(rng=None) -> np.random.SeedSequence:
    """The root SeedSequence of ``rng`` (None, int >= 0, SeedSequence or Generator)."""
    if rng is None or isinstance(rng, np.random.SeedSequence):
        return np.random.SeedSequence() if rng is None else rng
    if isinstance(rng, np.random.Generator):
        return rng.bit_generator.seed_seq.spawn(1)[0]
    if isinstance(rng, (int, np.integer)) and not isinstance(rng, bool) and rng >= 0:
        return np.random.SeedSequence(int(rng))
    raise ParameterError(f"rng = {rng!r}: must be None, an integer >= 0, a numpy SeedSequence "
                         "or a numpy Generator")


def generator(rng=None) -> np.random.Generator:
    """A Generator for ``rng``: the Generator itself, else one on ``seed_sequence(rng)``
    (for an int the same stream as ``np.random.default_rng(int)``)."""
    return rng if isinstance(rng, np.random.Generator) else np.random.default_rng(seed_sequence(rng))
