"""GillesPy2 against ``boxes.simulate`` on the same small balls-in-boxes chain.

The finite chain of boxes/README.md ("The process"), written as a GillesPy2 model: one
species per box (``box0 .. box{M-1}``), one reaction per ordered pair i != j (M(M-1) hop
reactions, box i -> box j) with the custom propensity ``W_out(n_i) W_in(n_j)``, and a
counter species ``hops`` that every reaction raises by one (the number of events).

* unbiased: ``W_out(n) W_in(n') = [n >= 1] / M^2``;
* biased, eq. (biased): ``(n_i/N) ([n_j = 0]/M + (1 - Z/M) n_j/N)``, Z = sum_k [n_k = 0]
  (every propensity reads every box: O(M) per propensity, and every event changes all
  of them).

GillesPy2's expression parser keeps only +, -, *, /, ** and calls (comparisons are
dropped), so the indicator is written ``[n = 0] = 0**n`` (exact for integers n >= 0; pow in
C++), and every constant as a float literal (C++ integer division).

Solvers: GillesPy2's NumPySSASolver (pure Python) and SSACSolver (C++, built once per model:
its build time is given apart), and ``boxes.simulate``. Hops per second are CPU-time medians
(``_timing.median_time``); the C++ solver runs as a child process, so its time is the
CPU time of this process plus its children (``_cpu_with_children``).

Agreement: GillesPy2 samples each trajectory every time unit; the mean over the sample
times of the fraction of boxes holding m is an unbiased estimate of the time-averaged
f_M(m). K = 16 independent trajectories, each started (unbiased) from an exact draw of the
stationary law per unit time, uniform over compositions, or (biased) from uniform placement
with the first third of its samples discarded, give 16 independent estimates; each bin's
z = |mean - P_m| / (std / sqrt(16)) is compared with the two-sided Student-t quantile
(15 degrees of freedom) at p = 0.001, Bonferroni-corrected over the bins every trajectory
visited. P is ``boxes.finite_law(..., average="time")`` where the enumeration is small
(<= 2 000 states) and ``boxes.product_law(..., average="time")`` otherwise (unbiased only;
the two agree to 1e-13, tests/test_boxes_exact.py). ``boxes.simulate`` is checked the same
way with ``boxes.gillespie.agreement(..., "time")``.

    OMP_NUM_THREADS=1 python benchmarks/boxes_gillespy2.py [--quick] [--no-cpp]

Prints a table and (not with --quick) writes benchmarks/boxes_gillespy2.json. Needs the
``bench`` extra (``pip install -e .[bench]``: gillespy2 >= 1.8; the C++ solver needs g++
and make).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import gillespy2
import numpy as np
from _timing import median_time
from scipy import stats

from granukin import boxes
from granukin.boxes import gillespie

K = 16  # independent trajectories per agreement test
P_LEVEL = 0.001
SLOW = 20.0  # CPU seconds: a GillesPy2 run longer than this is timed once
MAX_STATES = 2_000  # enumerate the finite chain up to this many histograms (sparse LU fill-in)


def propensity(rates: str, i: int, j: int, N: int, M: int) -> str:
    """GillesPy2 propensity string of the hop box i -> box j (float literals only)."""
    if rates == "unbiased":
        return f"(1.0 - 0.0**box{i}) * {1.0 / M ** 2!r}"
    empties = " + ".join(f"0.0**box{k}" for k in range(M))
    return (f"box{i} * {1.0 / N!r} * (0.0**box{j} * {1.0 / M!r}"
            f" + (1.0 - ({empties}) * {1.0 / M!r}) * box{j} * {1.0 / N!r})")


def gillespy2_model(rates: str, N: int, M: int, t_end: float) -> gillespy2.Model:
    """The chain as a GillesPy2 model sampled at t = 0, 1, ..., t_end (initial values set
    per trajectory by :func:`run_gillespy2`)."""
    model = gillespy2.Model(name=f"boxes_{rates}_{N}_{M}")
    box = [gillespy2.Species(name=f"box{i}", initial_value=N if i == 0 else 0) for i in range(M)]
    hops = gillespy2.Species(name="hops", initial_value=0)
    model.add_species(box + [hops])
    for i in range(M):
        for j in range(M):
            if i != j:
                model.add_reaction(gillespy2.Reaction(
                    name=f"hop_{i}_{j}", reactants={box[i]: 1}, products={box[j]: 1, hops: 1},
                    propensity_function=propensity(rates, i, j, N, M)))
    model.timespan(np.arange(0.0, t_end + 0.5, 1.0))
    return model


def starts(rates: str, N: int, M: int, rng: np.random.Generator) -> np.ndarray:
    """K initial states (rows: n_i): exact stationary draws per unit time for the unbiased
    chain (uniform over the C(N+M-1, M-1) compositions: bars among N + M - 1 places), and
    uniform placement for the biased one (then a burn-in is discarded)."""
    rows = []
    for _ in range(K):
        if rates == "unbiased":
            bars = np.sort(rng.choice(N + M - 1, M - 1, replace=False))
            rows.append(np.diff(np.concatenate(([-1], bars, [N + M - 1]))) - 1)
        else:
            rows.append(rng.multinomial(N, np.full(M, 1.0 / M)))
    return np.array(rows)


def run_gillespy2(solve, init: np.ndarray, burn: float, seed: int):
    """K trajectories, one per row of ``init``; returns (per-trajectory time-averaged f_M,
    hops). ``solve(variables, seed)`` runs one trajectory from ``variables``."""
    N = int(init[0].sum())
    M = init.shape[1]
    f, hops = [], 0
    for k, row in enumerate(init):
        traj = solve({f"box{i}": int(v) for i, v in enumerate(row)}, seed + k + 1)[0]  # seeds >= 1
        n = np.array([traj[f"box{i}"] for i in range(M)], dtype=np.int64)  # (M, samples)
        keep = n[:, int(burn * n.shape[1]):]
        f.append(np.bincount(keep.ravel(), minlength=N + 1)[: N + 1] / keep.size)
        hops += int(traj["hops"][-1])
    return np.array(f), hops


def agreement(f: np.ndarray, P: np.ndarray) -> dict:
    """Student-t test of the K independent estimates ``f`` (rows) against ``P``, bin by bin
    over the bins every trajectory visited, Bonferroni-corrected (see the module doc)."""
    use = np.all(f > 0, axis=0)
    mean = f.mean(axis=0)[use]
    se = f.std(axis=0, ddof=1)[use] / np.sqrt(len(f))
    z = np.abs(mean - P[use]) / se
    threshold = float(stats.t.ppf(1 - P_LEVEL / (2 * use.sum()), len(f) - 1))
    return {"max_z": float(z.max()), "threshold": threshold, "bins": int(use.sum()),
            "passed": bool(z.max() < threshold)}


def _cpu_with_children(fn, repeats: int) -> float:
    """Median CPU time of this process and its finished children over ``repeats`` calls
    (the C++ solver is a child process, invisible to ``time.process_time``)."""
    times = []
    for _ in range(repeats):
        t0 = os.times()
        fn()
        t1 = os.times()
        times.append(sum(t1[:4]) - sum(t0[:4]))
    return float(np.median(times))


def exact_law(rates: str, N: int, M: int) -> np.ndarray:
    """f_M(m) per unit time of the finite chain: enumerated, or (too many states, unbiased
    only) by the product measure."""
    try:
        return boxes.finite_law(rates, N, M, average="time", max_states=MAX_STATES).P
    except ValueError:  # more than max_states histograms (raised before any work)
        return boxes.product_law(rates, N, M, average="time").P


def point(rates, N, M, hops_py, hops_cpp, repeats, cpp, seed=0):
    """Rows of the table for one (rates, N, M)."""
    P = exact_law(rates, N, M)
    burn = 0.0 if rates == "unbiased" else 1.0 / 3.0
    init = starts(rates, N, M, np.random.default_rng(seed))
    rows = []

    # NumPySSASolver (pure Python); t_end ~ hops per trajectory (about one hop per time unit)
    t0 = time.process_time()
    model = gillespy2_model(rates, N, M, float(hops_py // K))
    model_s = time.process_time() - t0
    solver = gillespy2.NumPySSASolver(model=model)  # holds a deep copy of the model

    def solve_py(variables, s):
        for name, v in variables.items():
            solver.model.listOfSpecies[name].initial_value = v
        return solver.run(seed=s)
    out = {}

    def go():
        out["r"] = run_gillespy2(solve_py, init, burn, seed)
    t = median_time(go, 1)
    reps = repeats if t < SLOW else 1  # a run over SLOW seconds is timed once
    t = median_time(go, reps) if reps > 1 else t
    f, n = out["r"]
    setup = median_time(lambda: solver.run(t=1.0, seed=1), reps)  # per-run cost
    rows.append({"solver": "GillesPy2 NumPySSASolver", "rates": rates, "N": N, "M": M,
                 "hops": n, "cpu_s": t, "hops_per_s": n / t, "repeats": reps, "model_s": model_s,
                 "run_setup_s": setup, "build_s": 0.0, **agreement(f, P)})

    if cpp:
        model = gillespy2_model(rates, N, M, float(hops_cpp // K))
        w0, c0 = time.perf_counter(), os.times()
        solver = gillespy2.SSACSolver(model=model, variable=True)
        c1 = os.times()
        build_wall, build_cpu = time.perf_counter() - w0, sum(c1[:4]) - sum(c0[:4])

        def go_cpp():
            out["r"] = run_gillespy2(lambda v, s: solver.run(variables=v, seed=s), init, burn, seed)
        t = _cpu_with_children(go_cpp, 1)
        reps = repeats if t < SLOW else 1
        t = _cpu_with_children(go_cpp, reps) if reps > 1 else t
        f, n = out["r"]
        setup = _cpu_with_children(lambda: solver.run(t=1.0, seed=1), reps)
        rows.append({"solver": "GillesPy2 SSACSolver", "rates": rates, "N": N, "M": M,
                     "hops": n, "cpu_s": t, "hops_per_s": n / t, "repeats": reps,
                     "run_setup_s": setup, "build_s": build_wall,
                     "build_cpu_s": build_cpu, **agreement(f, P)})

    hops = 4_000_000
    sim = {}

    def go_sim():
        sim["r"] = boxes.simulate(rates, N, M, hops, rng=seed + 1)
    go_sim()  # compile (cached) and warm up
    t = median_time(go_sim, repeats)
    n = hops + int(0.1 * hops)  # burn-in hops are run and timed too
    rows.append({"solver": "boxes.simulate", "rates": rates, "N": N, "M": M, "hops": n,
                 "cpu_s": t, "hops_per_s": n / t, "repeats": repeats, "build_s": 0.0,
                 **gillespie.agreement(sim["r"], P, "time", p=P_LEVEL)})
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="M = 5 only, fewer hops and repeats")
    ap.add_argument("--no-cpp", action="store_true", help="skip GillesPy2's C++ solver")
    args = ap.parse_args(argv)
    repeats = 1 if args.quick else 3
    grid = [("unbiased", N, M) for M in (5, 10, 20) for N in (20, 100)] + \
           [("biased", 20, 5), ("biased", 20, 10)]
    if args.quick:
        grid = [g for g in grid if g[2] == 5]
    hops_py, hops_cpp = (8_000, 40_000) if args.quick else (16_000, 160_000)
    cpu = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo")
                if line.startswith("model name")), platform.machine())
    out = {"machine": f"{cpu}, {platform.system()}, python {platform.python_version()}, "
                      f"numpy {np.__version__}, gillespy2 {gillespy2.__version__}",
           "repeats": repeats, "trajectories": K, "p": P_LEVEL, "rows": []}
    print(out["machine"])
    print(f"{'solver':<26} {'rates':<9} {'N':>4} {'M':>3} {'hops':>9} {'hops/s':>9} "
          f"{'build s':>8} {'max z':>6} {'thr':>5} {'bins':>4} ok")
    for rates, N, M in grid:
        for r in point(rates, N, M, hops_py, hops_cpp, repeats, not args.no_cpp):
            out["rows"].append(r)
            print(f"{r['solver']:<26} {rates:<9} {N:>4} {M:>3} {r['hops']:>9} {r['hops_per_s']:>9.3g} "
                  f"{r['build_s']:>8.3g} {r['max_z']:>6.2f} {r['threshold']:>5.2f} {r['bins']:>4} "
                  f"{r['passed']}", flush=True)
    if not args.quick:  # the recorded figures are the full run's
        Path(__file__).with_name("boxes_gillespy2.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
