"""Work arrays kept between calls, one set per thread.

A fresh array of 10^5-10^6 doubles at every call of a hot function costs page faults and
unmapping (the allocator hands large blocks back to the system when they are freed): ~40 %
of a sorted mean-field step at N = 1e5, ~60 % of a moment pass of the boxes' mean-field law
at N = 1e6. :func:`work` hands out the same memory again.
"""
from __future__ import annotations

import math
import threading

import numpy as np

_local = threading.local()


def work(name: str, shape: tuple[int, ...], dtype=np.float64) -> np.ndarray:
    """This thread's work array ``name`` of ``shape`` (contents undefined), kept between
    calls: valid until the thread asks for ``name`` again."""
    store = _local.__dict__.setdefault("arrays", {})
    size = math.prod(shape)
    a = store.get(name)
    if a is None or a.dtype != dtype or not size <= a.size <= 4 * size + 4096:
        a = store[name] = np.empty(size, dtype)
    return a[:size].reshape(shape)
