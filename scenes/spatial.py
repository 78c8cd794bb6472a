"""The spatial observables (:mod:`langevin.spatial`) in scenes, shared by the ring and the
Bird process: their options (``SPATIAL_OBSERVABLES``, with ``tau_c_measured``) and
:func:`extra`, the observers to hand to :func:`scenes.particles.run`."""
from __future__ import annotations

from langevin.spatial import make_spatial_observers, tau_c_measured

from .spec import Param


def _counts(value):
    if not value or not all(isinstance(m, int) and not isinstance(m, bool) and m >= 0 for m in value):
        return "must be a non-empty list of integers >= 0"
    return None


_M = Param(int, None, low=1, doc="number of equal boxes (default N/2.5); in d > 1 a grid "
                                 "k_1 x ... x k_d = M as near cubic as M's divisors allow")

SPATIAL_OBSERVABLES = {
    "correlation_integral": {
        "R_min": Param(float, None, low=0, low_open=True,
                       doc="smallest R of the log grid (default 0.01 mean spacing)"),
        "R_max": Param(float, None, low=0, low_open=True,
                       doc="largest R (default L/4 in 1D, min(L/4, 10 spacings) in 2D/3D; "
                           "cost per sample grows as N R_max^d)"),
        "points": Param(int, 40, low=3, doc="grid points, evenly spaced in log R"),
        "fit_min": Param(float, None, low=0, low_open=True,
                         doc="d2 fitted for R >= fit_min (default: detected, the straightest "
                             "decade of the grid, above l for the bird model)"),
        "fit_max": Param(float, None, low=0, low_open=True,
                         doc="d2 fitted for R <= fit_max (default: detected range)"),
        "include_self": Param(bool, False, doc="count the pairs i = j as the paper's eq. (co_fun) "
                                               "does (C = 1/N + (1 - 1/N) C_pairs); default: i != j only"),
    },
    "entropy": {"M": _M},
    "density_pdf": {"M": _M},
    "box_temperature": {"M": _M},
    "velocity_pdf_at_density": {
        "R": Param(float, None, low=0, low_open=True, doc="radius (default 2 mean spacings)"),
        "m": Param(list, [1, 5], check=_counts, doc="neighbour counts m to condition on"),
        "bins": Param(int, 61, low=3, doc="histogram bins"),
        "v_max": Param(float, 6.0, low=0, low_open=True,
                      doc="range +-v_max u, u the rms velocity component at the first sample"),
    },
    "snapshot": {
        "at": Param(float, 1.0, low=0, high=1, doc="when, as a fraction of the measured run"),
        "bins": Param(int, 50, low=1, doc="histogram bins (1D)"),
    },
    "a2": {},
    "a2_series": {},
    "tau_c_measured": {},
}


def extra(per_collision: int):
    """``extra(observe, sim, n_chunks)`` for :func:`scenes.particles.run`: the spatial
    observers asked for, and ``tau_c_measured`` with a collision counted ``per_collision``
    times (2: for both partners, tau_c* = 1/chi, the ring's mean free time; 1: for the
    initiator only, the Bird process's analogue of the imposed tau_c, so tau_c* >= tau_c)."""
    def observers(observe, sim, n_chunks):
        out = make_spatial_observers(observe, sim, n_chunks)
        if "tau_c_measured" in observe:
            out["tau_c_measured"] = tau_c_measured(per_collision=per_collision)
        return out
    return observers
