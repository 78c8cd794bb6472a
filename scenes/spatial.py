"""The spatial observables (:mod:`granukin.langevin.spatial`) in scenes, shared by the ring and the
Bird process: their options (``SPATIAL_OBSERVABLES``, with ``tau_c_measured``),
:func:`make_spatial_observers`, the backend's observers built from a scene's ``observe``
table with the defaults these options document, and :func:`extra`, the observers to hand
to :func:`granukin.scenes.particles.run`."""
from __future__ import annotations

from granukin.langevin.spatial import (
    A2Series,
    BoxTemperature,
    CorrelationIntegral,
    DensityPdf,
    Entropy,
    Snapshot,
    VelocityPdfAtDensity,
    log_grid,
    sonine_a2_series,
    tau_c_measured,
)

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


def _default_M(N: int) -> int:
    """Boxes by default: N/2.5, i.e. 2.5 particles a box (the paper's N = 200, M = 80)."""
    return max(1, int(round(N / 2.5)))


def make_spatial_observers(observe: dict, sim, n_chunks: int) -> dict:
    """Observers for the spatial observables named in ``observe`` (name -> validated
    options of :data:`SPATIAL_OBSERVABLES`) on model ``sim``."""
    out = {}
    N, L, d = sim.N, sim.L, sim.d
    spacing = L / N ** (1.0 / d)
    if "correlation_integral" in observe:
        o = observe["correlation_integral"]
        R_max = o["R_max"] if o["R_max"] is not None else (L / 4 if d == 1 else min(L / 4, 10 * spacing))
        R_min = o["R_min"] if o["R_min"] is not None else min(0.01 * spacing, R_max / 10)
        fit = None if o["fit_min"] is None and o["fit_max"] is None else \
            (o["fit_min"] if o["fit_min"] is not None else R_min, o["fit_max"] if o["fit_max"] is not None else R_max)
        out["correlation_integral"] = CorrelationIntegral(L, log_grid(R_min, R_max, o["points"]), fit,
                                                          R_floor=getattr(sim, "l", 0.0),
                                                          include_self=o["include_self"])
    if "density_pdf" in observe:
        out["density_pdf"] = DensityPdf(L, observe["density_pdf"]["M"] or _default_M(N), N, n_chunks)
    if "box_temperature" in observe:
        out["box_temperature"] = BoxTemperature(L, observe["box_temperature"]["M"] or _default_M(N),
                                                n_chunks)
    if "entropy" in observe:
        out["entropy"] = Entropy(L, observe["entropy"]["M"] or _default_M(N), N)
    if "velocity_pdf_at_density" in observe:
        o = observe["velocity_pdf_at_density"]
        R = o["R"] if o["R"] is not None else 2.0 * spacing
        out["velocity_pdf_at_density"] = VelocityPdfAtDensity(L, R, o["m"], o["bins"], o["v_max"],
                                                              n_chunks)
    if "snapshot" in observe:
        o = observe["snapshot"]
        out["snapshot"] = Snapshot(L, o["at"], n_chunks, o["bins"])
    if "a2" in observe:
        out["a2"] = sonine_a2_series()
    if "a2_series" in observe:
        out["a2_series"] = A2Series()
    return out


def extra(per_collision: int):
    """``extra(observe, sim, n_chunks)`` for :func:`granukin.scenes.particles.run`: the spatial
    observers asked for, and ``tau_c_measured`` with a collision counted ``per_collision``
    times (2: for both partners, tau_c* = 1/chi, the ring's mean free time; 1: for the
    initiator only, the Bird process's analogue of the imposed tau_c, so tau_c* >= tau_c)."""
    def observers(observe, sim, n_chunks):
        out = make_spatial_observers(observe, sim, n_chunks)
        if "tau_c_measured" in observe:
            out["tau_c_measured"] = tau_c_measured(per_collision=per_collision)
        return out
    return observers
