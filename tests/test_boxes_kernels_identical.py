"""The samplers give, for a fixed seed, the results they gave before their kernels were
restructured (issue 21): bit for bit, at 13 (rates, N, M, sampler) points.

Each point runs ``boxes.simulate(..., 200_000, chunks=16, snapshots=True)`` with seed
100 + its index; the digest is SHA-256 over the bytes of ``f_hop``, ``f_time``,
``P0_trace``, ``time`` and the 16 snapshots (its first 16 hex digits here), recorded with
the kernels of b0a1baa (one ``boxes/_kernels.py``). Any change to a draw, a rate or a sum
changes it; a change meant to alter the results must record new digests and say why.
"""
import hashlib

import numpy as np
import pytest

from granukin import boxes

DECREASING = boxes.RateModel("m^-8", "Piecewise((1/M, Eq(m, 0)), (mu*(1 - P0)/Max(m, 1)**8, True))",
                             "1/Max(m, 1)**8", mu_beta=-8.0)
MU_HALF = boxes.RateModel("mu^1/2", "Piecewise((1/M, Eq(m, 0)), (mu*(1 - P0)*sqrt(m), True))",
                          "sqrt(mu*m)", mu_beta=0.5)
POINTS = [  # (rates, beta, N, M, sampler, digest)
    ("unbiased", None, 300, 100, "slots", "289a67f8c9f0d604"),
    ("biased", None, 1000, 100, "slots", "2395557ebb10323a"),
    ("power", 0.5, 200, 100, "slots", "84d1fbe8ce2dc3ee"),
    ("power", 0.5, 200, 100, "bands", "337e34a4d7b6b642"),
    ("biased", None, 1000, 100, "bands", "587cf5af571c0f2b"),
    ("power", 1.5, 300, 30, "bands", "15c68c7357d4d590"),
    ("power", 6.0, 2000, 10, "bands", "0218f15d1539e839"),  # a condensate out of the bands
    (DECREASING, None, 200, 5, "bands", "26b1a8d8a28e71b2"),  # designated: the lowest class
    ("power", 1.5, 300, 30, "fenwick", "f21a7a5e3e942883"),
    ("power", 6.0, 2000, 10, "fenwick", "b6ffc99b27444612"),
    (DECREASING, None, 200, 5, "fenwick", "90c2b6ce4ca65cbd"),
    (MU_HALF, None, 100, 30, "fenwick", "14f258cfa06888a1"),  # mu^(1/2): libm's pow
    ("unbiased", None, 300, 100, "fenwick", "6ada1689e427c92d"),
]


@pytest.mark.parametrize("index", range(len(POINTS)))
def test_same_seed_same_bits(index):
    rates, beta, N, M, sampler, want = POINTS[index]
    sim = boxes.simulate(rates, N, M, 200_000, beta=beta, rng=100 + index, sampler=sampler,
                         chunks=16, snapshots=True)
    h = hashlib.sha256()
    for a in (sim.f_hop, sim.f_time, sim.P0_trace, np.array(sim.time), *sim.snapshots):
        h.update(np.ascontiguousarray(a).tobytes())
    assert h.hexdigest()[:16] == want
