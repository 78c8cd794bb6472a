"""The paper's own chain for the boxes models (issue 22): each step one particle leaves a box
drawn by W_out and lands in one of the other boxes drawn by W_in (process = "paper"),
beside the pairs chain (rate W_out(n_i) W_in(n_j) for each ordered pair, the default).

Exact: the class-level enumeration (finite_law) against a brute force over labelled boxes,
and the two chains' identity where the landing weights of the other boxes do not depend on
the departure box (unbiased rates). Stochastic: the Gillespie kernel (Fenwick) and the
direct reference against the enumeration, seeded, within the Student-t quantile at
p = 0.001 Bonferroni-corrected over the bins (gillespie.agreement)."""
import itertools

import numpy as np
import pytest

from granukin import boxes
from granukin.boxes import _direct, gillespie
from granukin.langevin.params import ParameterError


def labelled_law(rates, N, M, beta=0.5):
    """f_M(m) of the paper's chain by brute force on labelled boxes: every composition of N
    into M boxes, the step probabilities W_out(n_i)/S_out * W_in(n_j)/(S_in - W_in(n_i)),
    the stationary vector by a dense solve, averaged over the boxes."""
    model = boxes.make(rates, beta).bind(N, M)
    mb = model.mu_weights(N)
    states = [s for s in itertools.product(range(N + 1), repeat=M) if sum(s) == N]
    index = {s: i for i, s in enumerate(states)}
    m = np.arange(N + 1, dtype=float)
    P = np.zeros((len(states), len(states)))
    for a, s in enumerate(states):
        n = np.array(s)
        P0 = np.mean(n == 0)
        mu = 1.0 / mb[n].sum() if model.mu_beta is not None else 1.0
        wo = model.w_out(m, P0, mu, N, M)[n] * (n > 0)
        wi = model.w_in(m, P0, mu, N, M)[n]
        for i in range(M):
            for j in range(M):
                if i == j or wo[i] == 0:
                    continue
                t = n.copy()
                t[i] -= 1
                t[j] += 1
                P[a, index[tuple(t)]] += wo[i] / wo.sum() * wi[j] / (wi.sum() - wi[i])
    w, v = np.linalg.eig(P.T)
    pi = np.real(v[:, np.argmin(np.abs(w - 1.0))])
    pi /= pi.sum()
    f = np.zeros(N + 1)
    for p, s in zip(pi, states):
        for k in s:
            f[k] += p / M
    return f


@pytest.mark.parametrize("rates,N,M", [("biased", 6, 3), ("biased", 5, 4), ("power", 6, 3)])
def test_the_enumeration_of_the_paper_chain_is_the_labelled_chain(rates, N, M):
    law = boxes.finite_law(rates, N, M, average="hop", process="paper", beta=0.5)
    np.testing.assert_allclose(law.P, labelled_law(rates, N, M), atol=1e-12)


@pytest.mark.parametrize("N,M", [(12, 5), (20, 6)])
def test_the_two_chains_coincide_where_the_landing_weights_are_uniform(N, M):
    """Unbiased: W_in = 1/M for every box, so the pairs' departure weight
    W_out(n_i) (S_in - W_in(n_i)) is W_out(n_i) (M - 1)/M: the paper's, per step."""
    a = boxes.finite_law("unbiased", N, M, average="hop")
    b = boxes.finite_law("unbiased", N, M, average="hop", process="paper")
    np.testing.assert_allclose(a.P, b.P, atol=1e-14)


def test_the_two_chains_differ_at_finite_M_for_the_biased_rates():
    """Biased rates, N = 12, M = 5: the pairs chain departs a box of n with weight
    n (1 - (1 - P0) n/N), the paper's with n, so the laws differ (P0 0.132 against 0.090)."""
    a = boxes.finite_law("biased", 12, 5, average="hop")
    b = boxes.finite_law("biased", 12, 5, average="hop", process="paper")
    assert a.P[0] - b.P[0] > 0.03


@pytest.mark.parametrize("rates,N,M,seed", [("biased", 12, 5, 3), ("power", 10, 4, 4),
                                            ("power", 14, 6, 5)])
def test_the_kernel_runs_the_paper_chain(rates, N, M, seed):
    law = boxes.finite_law(rates, N, M, average="hop", process="paper", beta=0.5)
    sim = boxes.simulate(rates, N, M, 3_000_000, beta=0.5, rng=seed, process="paper")
    a = gillespie.agreement(sim, law.P, "hop")
    assert a["passed"], a
    pairs = boxes.finite_law(rates, N, M, average="hop", beta=0.5)
    assert np.abs(pairs.P - law.P).max() > 10 * sim.stderr_hop[:N + 1].max()   # the test can tell them apart


def test_the_direct_reference_runs_the_paper_chain():
    """The O(M) reference (biased, N = 10, M = 4, seed 6): 400 000 steps in 16 blocks."""
    N, M = 10, 4
    law = boxes.finite_law("biased", N, M, average="hop", process="paper").P
    model = boxes.make("biased").bind(N, M)
    m = np.arange(N + 1, dtype=float)
    w_in = np.array([model.w_in(m, Z / M, 1.0, N, M) for Z in range(M + 1)])
    w_out = np.array([model.w_out(m, Z / M, 1.0, N, M) * (m > 0) for Z in range(M + 1)])
    rng = np.random.default_rng(6)
    n = np.bincount(rng.integers(0, M, N), minlength=M).astype(np.int64)
    rows = []
    for _ in range(16):
        hh, ht = np.zeros(N + 1), np.zeros(N + 1)
        _direct.direct_hops(n, w_in, w_out, 25_000, rng, hh, ht, True)
        rows.append(hh / hh.sum())
    rows = np.array(rows)
    se = rows.std(axis=0, ddof=1) / 4.0
    z = np.abs(rows.mean(axis=0) - law)[se > 0] / se[se > 0]
    from scipy import stats
    assert z.max() < stats.t.ppf(1 - 0.001 / (2 * z.size), 15), z


@pytest.mark.parametrize("call,says", [
    (lambda: boxes.simulate("biased", 30, 10, 1000, process="paper", sampler="slots"), "sampler = 'slots'"),
    (lambda: boxes.simulate("biased", 30, 10, 1000, process="chain"), "process = 'chain'"),
    (lambda: boxes.simulate("biased", 30, 10, 1000, process="paper").f("time"), "average = 'time'"),
    (lambda: boxes.finite_law("biased", 6, 3, average="time", process="paper"), "average = 'time'"),
    (lambda: boxes.Process(process="paper").law(["P0"], method="exact", average="time"), "average = 'time'"),
])
def test_what_the_paper_chain_cannot_do_is_refused(call, says):
    with pytest.raises(ParameterError, match=says):
        call()


def test_the_paper_check_of_the_two_chains_at_the_papers_point(tmp_path):
    """sec4_chains at quick size (seeds 11, 12; 4e6 hops each): the form A e^-alpha m/m fails
    for both chains at M = 100, so neither alpha is judged against 0.14; the paper's chain
    cuts the tail off sooner (its m >= 5 alpha exceeds the pairs' by more than 20 se)."""
    from granukin import paper_checks

    check = paper_checks.run("sec4_chains", "quick", tmp_path)
    assert check.verdict == "not judged"
    rows = {r.quantity: r for r in check.rows}
    for process in ("pairs", "paper"):
        assert rows[f"alpha, {process} chain, m >= 1 (weighted)"].agrees is None
        assert "the form is rejected" in rows[f"alpha, {process} chain, m >= 1 (weighted)"].tolerance
    tail = [rows[f"alpha, {p} chain, m >= 5 (weighted)"] for p in ("pairs", "paper")]
    assert tail[1].measured - tail[0].measured > 20 * np.hypot(tail[0].stderr, tail[1].stderr)
    assert check.figure.is_file()
