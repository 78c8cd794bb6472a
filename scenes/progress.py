"""A progress bar for long runs, and the cooperative interrupt that keeps finished work.

The bar is drawn on stderr only when stderr is a terminal. While a run is in progress the
first Ctrl-C (SIGINT) or SIGTERM (what SLURM and PBS send before killing a job) does not kill
it: it sets :attr:`Progress.stop`, the model's loop ends at its next chunk, and the runner
writes what was measured so far with status ``interrupted``. A second one raises
``KeyboardInterrupt`` as usual.
"""
from __future__ import annotations

import signal
import sys
import threading
import time

#: the signals that stop a run cooperatively (the first one; a second aborts)
INTERRUPTS = (signal.SIGINT, signal.SIGTERM)


class Progress:
    """Progress of one run, in the model's own units (steps, hops, time).

    Parameters
    ----------
    total : float
        Amount of work of the whole run.
    label : str
        Shown before the bar.
    enabled : bool, optional
        Draw the bar; default: only when stderr is a terminal.
    """

    def __init__(self, total: float, label: str = "", enabled: bool | None = None):
        self.total = float(total) if total else 1.0
        self.label = label
        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self.done = 0.0
        self.stop = False
        self._t0 = time.perf_counter()
        self._last = 0.0
        self._old_handlers = {}

    def update(self, done: float) -> None:
        """Record that ``done`` units of the total are finished; redraw at most 10 times/s."""
        self.done = float(done)
        if not self.enabled:
            return
        now = time.perf_counter()
        if now - self._last < 0.1 and self.done < self.total:
            return
        self._last = now
        frac = min(self.done / self.total, 1.0)
        elapsed = now - self._t0
        eta = elapsed * (1 - frac) / frac if frac > 0 else float("nan")
        bar = "#" * int(30 * frac)
        sys.stderr.write(f"\r{self.label} [{bar:<30}] {100 * frac:5.1f}%  "
                         f"{elapsed:6.1f}s elapsed, {eta:6.1f}s left ")
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")
            sys.stderr.flush()

    # -- cooperative interrupt -------------------------------------------------------
    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for sig in INTERRUPTS:
                self._old_handlers[sig] = signal.signal(sig, self._on_signal)
        return self

    def __exit__(self, *exc):
        for sig, handler in self._old_handlers.items():
            if handler is not None:   # None: not installed from Python, cannot be restored
                signal.signal(sig, handler)
        self._old_handlers = {}
        self.close()
        return False

    def _on_signal(self, signum, frame):
        if self.stop:
            raise KeyboardInterrupt
        self.stop = True
        if self.enabled:
            sys.stderr.write(f"\ninterrupt ({signal.Signals(signum).name}): finishing the current "
                             "chunk and saving what is done (again to abort)\n")


def silent() -> Progress:
    """A progress object that draws nothing (for library calls and tests)."""
    return Progress(1.0, enabled=False)
