"""langevin.workspace.work: per-thread arrays kept between calls."""
import threading

import numpy as np

from granukin.langevin.workspace import work


def test_the_same_name_gives_the_same_memory_until_it_must_grow():
    a = work("test a", (1000,))
    a[:] = 7.0
    b = work("test a", (800,))                   # smaller: the same memory, a view
    assert np.shares_memory(a, b) and b.shape == (800,) and np.all(b == 7.0)
    c = work("test a", (10 ** 5,))               # larger: a new array
    assert not np.shares_memory(a, c) and c.shape == (10 ** 5,)
    assert work("test a", (10, 20)).shape == (10, 20)
    assert work("test a", (5,), np.int64).dtype == np.int64   # another dtype: a new array
    assert not np.shares_memory(work("test b", (100,)), work("test c", (100,)))


def test_each_thread_has_its_own_arrays():
    here = work("test t", (100,))
    there = []
    t = threading.Thread(target=lambda: there.append(work("test t", (100,))))
    t.start()
    t.join()
    assert not np.shares_memory(here, there[0])
