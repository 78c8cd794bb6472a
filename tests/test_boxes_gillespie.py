"""Gillespie simulation against exact laws (stated seeds, sizes and p-thresholds)."""
import numpy as np
import pytest

import boxes
from boxes import _kernels, gillespie


@pytest.mark.parametrize("rates, beta, N, M, seed, sampler", [
    ("unbiased", None, 6, 3, 11, "slots"), ("unbiased", None, 6, 3, 11, "fenwick"),
    ("biased", None, 8, 4, 12, "slots"), ("biased", None, 8, 4, 12, "fenwick"),
    ({"W_in": "1/M", "W_out": "m/N"}, None, 7, 4, 15, "slots"), ("power", 1.0, 8, 4, 16, "slots"),
    ("power", 0.5, 8, 4, 13, "fenwick"),
    ({"W_in": "Piecewise((1/M, Eq(m, 0)), ((1 - P0)*m/N, True))", "W_out": "m**2/N"}, None, 7, 3, 14,
     "fenwick")])
@pytest.mark.parametrize("average", ["hop", "time"])
def test_matches_the_enumerated_finite_law(rates, beta, N, M, seed, sampler, average):
    """400 000 hops, 64 chunks; every visited bin within the t_15 quantile at p = 0.001
    (Bonferroni over the bins), for both samplers where both apply."""
    sim = boxes.simulate(rates, N, M, 400_000, beta=beta, rng=seed, sampler=sampler)
    law = boxes.finite_law(rates, N, M, average, beta=beta)
    a = gillespie.agreement(sim, law.P, average)
    assert a["passed"], a


@pytest.mark.parametrize("rates, beta, expected", [
    ("unbiased", None, "slots"), ("biased", None, "slots"), ("power", 0.5, "fenwick"),
    ("power", 1.0, "slots"),
    ({"W_in": "Piecewise((1/M, Eq(m, 0)), ((1 - P0)*m/N, True))", "W_out": "1/M"}, None, "fenwick")])
def test_sampler_choice(rates, beta, expected):
    """O(1) slots exactly where they apply: W_out linear in m, or both rates constant."""
    sr = gillespie.separable(boxes.make(rates, beta).bind(20, 5), 20, 5)
    assert gillespie.sampler_for(sr) == expected
    if expected == "fenwick":
        with pytest.raises(ValueError, match="sampler = 'slots' needs W_out linear"):
            gillespie.sampler_for(sr, "slots")
    with pytest.raises(ValueError, match="sampler = 'direct': must be one of auto, slots, fenwick"):
        boxes.simulate(rates, 20, 5, 1000, beta=beta, sampler="direct")


def test_hop_and_time_averages_differ_as_derived():
    """Unbiased N=6, M=3: per time the law is uniform over compositions (P_0 = 1/4);
    per hop it is weighted by the number of occupied boxes (P_0 = 4/21)."""
    hop = boxes.product_law("unbiased", 6, 3, "hop").P
    time = boxes.product_law("unbiased", 6, 3, "time").P
    assert abs(time[0] - 0.25) < 1e-15 and abs(hop[0] - 4 / 21) < 1e-15


def test_direct_reference_agrees_with_the_exact_law():
    """The O(M)-per-hop reference kernel, biased N=8, M=4, seed 21, 200 000 hops:
    f_M within 5 sigma of binomial sampling error inflated by the correlation (block
    errors of 32 blocks)."""
    N, M = 8, 4
    model = boxes.biased().bind(N, M)
    k = np.arange(N + 1.0)
    w_in = np.array([model.w_in(k, Z / M, 1.0, N, M) for Z in range(M + 1)])
    w_out = np.array([model.w_out(k, Z / M, 1.0, N, M) for Z in range(M + 1)])
    rng = np.random.default_rng(21)
    n = np.array([2, 2, 2, 2], dtype=np.int64)
    rows_h, rows_t = [], []
    for _ in range(32):
        hh, ht = np.zeros(N + 1), np.zeros(N + 1)
        T = _kernels.direct_hops(n, w_in, w_out, 6250, rng, hh, ht)
        rows_h.append(hh / (6250 * M))
        rows_t.append(ht / (T * M))
    for rows, avg in ((rows_h, "hop"), (rows_t, "time")):
        rows = np.array(rows)
        law = boxes.finite_law("biased", N, M, avg).P
        se = rows.std(axis=0, ddof=1) / np.sqrt(rows.shape[0])
        ok = se > 0
        assert np.all(np.abs(rows.mean(axis=0) - law)[ok] < 5 * se[ok])


def test_approaches_the_mean_field_law_as_M_grows():
    """Biased, lambda = 3, M = 10^4, 2*10^6 hops, seed 31: P0 within 4 se of the mean-field
    value (the finite-M bias is O(1/M) = 1e-4, below the standard error)."""
    sim = boxes.simulate("biased", 30000, 10000, 2_000_000, rng=31)
    law = boxes.stationary("biased", 30000, 10000)
    assert abs(sim.f_hop[0] - law.P0) < 4 * sim.stderr_hop[0]


def test_same_seed_same_result_and_snapshots():
    a = boxes.simulate("power", 50, 20, 20000, beta=0.5, rng=5, snapshots=True, chunks=16)
    b = boxes.simulate("power", 50, 20, 20000, beta=0.5, rng=5, snapshots=True, chunks=16)
    assert np.array_equal(a.f_hop, b.f_hop) and np.array_equal(a.P0_trace, b.P0_trace)
    assert len(a.snapshots) == 16
    for c in a.snapshots:
        assert c.sum() == 20 and np.dot(np.arange(51), c) == 50


def test_edge_cases():
    one = boxes.simulate("biased", 1, 5, 100_000, rng=3)
    assert abs(one.f_hop[0] - 0.8) < 1e-12 and abs(one.f_hop[1] - 0.2) < 1e-12  # always one particle
    box = boxes.simulate("biased", 7, 1, 100, rng=3)
    assert box.f_hop[7] == 1.0 and box.hops == 0


def test_bad_input_is_refused_before_work():
    with pytest.raises(ValueError, match="hops = 10: must be >= chunks"):
        boxes.simulate("biased", 10, 5, 10)
    with pytest.raises(ValueError, match="N = 0"):
        boxes.simulate("biased", 0, 5, 1000)
    with pytest.raises(boxes.RateError, match="separable"):
        boxes.simulate({"W_in": "Piecewise((1/M, Eq(m, 0)), ((1 - P0)*m/N, True))",
                        "W_out": "m/N + P0*m**2/N**2"}, 20, 10, 1000)
