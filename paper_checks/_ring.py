"""Runs of the ring shared by the section II checks (Figs. 2, 3, 4, 8)."""
from __future__ import annotations

from functools import lru_cache


import scenes

# the paper's four bath times (Fig. 2) and the step each needs (dt << tau, dt << tau_c)
TAUS = (0.01, 2.0, 100.0, 1000.0)
DT = {0.01: 0.001, 2.0: 0.01, 100.0: 0.01, 1000.0: 0.01}
SIZES = {"quick": dict(N=200, r=(1.0, 0.9, 0.7), burn_in=200.0, duration=1000.0),
         "full": dict(N=200, r=(1.0, 0.99, 0.95, 0.9, 0.8, 0.7, 0.6, 0.5), burn_in=2000.0,
                      duration=20000.0)}


def ring(N, tau, r, dt, burn_in, duration, observe, seed=1, sample_every=None, tc=1e-5):
    """Run one ring scene (TC model on, as the clustered runs need it) and return its observables."""
    scene = {"model": "ring", "seed": seed,
             "params": {"N": N, "L": float(N), "tau": tau, "T_F": 1.0, "r": r, "dt": dt, "tc": tc},
             "time": {"burn_in": burn_in, "duration": duration,
                      "sample_every": sample_every or max(dt, duration / 2000)},
             "observe": observe}
    return scenes.run(scene)["observables"]


@lru_cache(maxsize=None)
def grid(size: str):
    """T_g, W and the injected power on the (tau, r) grid of Fig. 2 at ``size``."""
    s = SIZES[size]
    out = {}
    for k, tau in enumerate(TAUS):
        for j, r in enumerate(s["r"]):
            o = ring(s["N"], tau, r, DT[tau], s["burn_in"], s["duration"],
                     {"T_g": True, "W": True, "injected_power": True}, seed=100 * k + j)
            out[tau, r] = {name: (o[name]["value"], o[name]["stderr"]) for name in o}
    return out


