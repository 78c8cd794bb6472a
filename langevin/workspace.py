"""Work arrays kept between calls, one set per thread.

A fresh array of 10^5-10^6 doubles at every call of a hot function costs page faults and
unmapping (the allocator hands large blocks back to the system when they are freed): ~40 %
of a sorted mean-field step at N = 1e5, ~60 % of a moment pass of the boxes' mean-field law
at N = 1e6. :func:`work` hands out the same memory again.
"""
from __future__ import annotations

import math
import os
import threading

import numpy as np

# OpenMP threads (numba's parallel regions: meanfield's particles, Bird from 32768 particles)
# that spin while they wait take the cores from the working ones on a shared machine (a
# parallel region measured 3.6 ms instead of 12 us on 2 cores at load 7), and threads that
# sleep at once pay a wake-up at every region (Bird 2D, N = 1e5, 2 threads: 5.5 ms a step
# against 3.4-4.1 spinning): they spin about 1e5 times (tens of microseconds), then sleep,
# unless the user chose (libgomp reads these when numba first starts its threads)
os.environ.setdefault("OMP_WAIT_POLICY", "passive")
os.environ.setdefault("GOMP_SPINCOUNT", "100000")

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
