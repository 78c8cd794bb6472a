"""What a Gillespie sampler provides (the contract ``gillespie.Hopper`` runs it by), and the
state every sampler keeps.

A sampler draws each hop's pair of boxes by its own method (``_slots``, ``_bands``,
``_fenwick_sampler``); the class counts, the running sums and the averages on the two
clocks are common (``_sums``). Cost: building one is O(N + M); a block's start is
O(k_max), plus what the sampler's own state needs; the hops are the kernel's.
"""
from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ._sums import Rates, Run, rest_sums


class Sampler(ABC):
    """A way to draw the hops of N balls in M boxes, with the state it keeps.

    A sampler is built from the rates in separable form ``sr`` (``gillespie.separable``;
    read, never changed: a sampler that extends a weight extends its own copy) and the
    occupancies ``n[b]`` of the M boxes. It provides:

    1. ``name``: the ``simulate(..., sampler=)`` value that selects it.
    2. The common state (set by :meth:`Sampler.__init__`, read by ``_sums``): ``c[k]``, the
       boxes of class k; ``wt[k] = (o, iw, o iw, kb)[k]``, with W_in(N) (which never acts)
       as the sampler takes it; ``acc`` (per class, the two clocks), ``clock`` (hops, time,
       the running sums and their peaks, time's rounding error), ``state`` (tree size,
       k_max, the designated box's class) and ``down`` (True where W_in decreases in m,
       else None); ``run`` and ``rates``, the same arrays named for the kernels
       (``_sums.Run``, ``_sums.Rates``).
    3. :meth:`start`: open a block (clocks and accumulators reset, the sums summed anew
       around the designated box, and the sampler's own per-block state).
    4. :meth:`advance`: run ``hops`` hops with the kernels' generator state ``rs``;
       returns 0, or -1 where the total hop rate vanished (an absorbing state).
    5. :meth:`averages`: close the block.
    6. :meth:`check`: raise AssertionError where the state disagrees with itself
       (O(N + M); for tests).

    A subclass gives ``name``, :meth:`_run` (its kernel) and, where it needs them,
    :meth:`_designated` (the class of the designated box), :meth:`_sums_anew`,
    :meth:`_open` and more of :meth:`check`.
    """

    name = ""

    def __init__(self, sr, N: int, M: int, n: np.ndarray, iw: np.ndarray | None = None):
        self.sr, self.N, self.M = sr, N, M
        self.c = np.bincount(n, minlength=N + 1).astype(np.int64)
        iw = sr.iw if iw is None else iw
        self.wt = np.column_stack((sr.o, iw, sr.o * iw, sr.kb))
        self.acc = np.zeros((N + 1, 4))
        self.clock = np.zeros(11)
        self.state = np.zeros(3, dtype=np.int64)
        self.run = Run(self.c, self.acc, self.clock, self.state)  # (the same arrays)
        self.rates = Rates(self.wt, sr.e, sr.pin, sr.pout, sr.p_e, sr.p_in, sr.p_out, sr.use_mu)
        # the designated box of the sums (_sums.designate) where iw is largest: in the lowest
        # occupied class where iw decreases in m (1 <= m < N), else in the top class (None:
        # the kernels compile the other rule out)
        step = np.diff(iw[1:N])
        self.down = True if step.size and np.all(step <= 0) and np.any(step < 0) else None
        self.touched = int(np.flatnonzero(self.c)[-1])  # classes above were never occupied

    @property
    def k_max(self) -> int:
        """The largest occupancy seen in the current block."""
        return int(self.state[1])

    def start(self):
        """Open a block: O(k_max), only the classes ever written are reset."""
        c = self.c
        kmax = int(np.flatnonzero(c[: self.touched + 1])[-1])
        kb = self._designated(kmax)
        self.clock[2:6] = self._sums_anew(kmax, kb)
        self.clock[6:10] = self.clock[2:6]
        self._open()
        self.state[1:] = (kmax, kb)
        self.clock[:2] = self.clock[10] = 0.0
        self.acc[: self.touched + 2] = 0.0

    def advance(self, hops: int, rs: np.ndarray) -> int:
        """Run ``hops`` hops (:meth:`_run`); 0, or -1 on an absorbing state."""
        code = self._run(hops, rs)
        self.touched = max(self.touched, self.k_max)
        return code

    @abstractmethod
    def _run(self, hops: int, rs: np.ndarray) -> int:
        """The sampler's kernel (each sampler defines it)."""

    def averages(self) -> tuple[np.ndarray, np.ndarray, float, float]:
        """Close the block: ``(sum_h, sum_t, hops, time)``, the box counts of the classes
        0..k_max summed over hops and integrated over the mean time."""
        top = self.k_max + 1
        H, T, Tl = self.clock[0], self.clock[1], self.clock[10]
        c, acc = self.c[:top], self.acc[:top]
        return acc[:, 0] + c * H, acc[:, 1] + c * ((T - acc[:, 2]) + (Tl - acc[:, 3])), H, T + Tl

    def check(self):
        """The running sums against the state: those of o, iw and o iw over every box but
        one of the designated class (none: -1), and of the mu weights over all, to rtol
        1e-12, exactly 0 where the designated box holds every particle."""
        c, kb, wt = self.c, int(self.state[2]), self.wt
        rest = c.astype(float)
        if kb >= 0:
            require(c[kb] >= 1, f"the designated class {kb} is empty")
            rest[kb] -= 1
        want = np.r_[rest @ wt[:, :3], c @ wt[:, 3]]
        got = self.clock[2:6]
        require(np.allclose(got, want, rtol=1e-12, atol=0)
                 and np.array_equal(got[:3] == 0, want[:3] == 0), f"sums {got}, state {want}")

    def _designated(self, kmax: int) -> int:
        """The designated box's class at a block's start: the top class, or the lowest
        occupied one where iw decreases."""
        return int(np.flatnonzero(self.c[1:])[0]) + 1 if self.down else kmax

    def _sums_anew(self, kmax: int, kb: int) -> tuple[float, float, float, float]:
        """The running sums summed from the classes (``_sums.rest_sums``)."""
        return rest_sums(self.c, kmax, kb, self.wt)

    def _open(self):
        """The sampler's own state at a block's start (none here)."""


def require(ok: bool, what: str):
    """Raise AssertionError(what) unless ``ok`` (kept under ``python -O``)."""
    if not ok:
        raise AssertionError(what)
