"""Speed of the boxes package.

1. Gillespie hops/s (one core) of the three samplers, slots and bands (O(1) expected) and
   Fenwick (O(log k_max)), for M = 10^2..10^5 and N = 10^3..10^6, against the plain direct method (labelled boxes, O(M)
   per hop: boxes._direct.direct_hops) and against the cost of the uniforms a hop draws;
   and the whole boxes.simulate call.
2. Master equation: time against error of the ODE (Radau, BDF; rtol scanned; integrated to
   stationarity) and of the direct stationary solve, against the exact law.
3. Exact mean-field law: time against N up to 10^6.

    python benchmarks/boxes_speed.py [--quick]
    python benchmarks/boxes_speed.py --against DIR/boxes_old

Prints tables (medians of repeats, CPU time of the process) and writes
benchmarks/boxes_speed.json. Run as ``OMP_NUM_THREADS=1 python benchmarks/boxes_speed.py``.
``--against`` instead runs the kernels of another copy of the package (e.g.
``git archive REV boxes | tar -x -C DIR && mv DIR/boxes DIR/boxes_old``) and these side by
side in one process, from the same state, and prints the median of the paired ratios.
"""
from __future__ import annotations

import argparse
import importlib
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np
from _timing import median_time
from numba import njit

from granukin import boxes
from granukin.boxes import _direct, _rng, gillespie


@njit(cache=True)
def _uniforms(rng, n):
    """Sum of n uniforms from numba's Generator.random() (a call through the bit generator)."""
    s = 0.0
    for _ in range(n):
        s += rng.random()
    return s


@njit(cache=True)
def _kernel_uniforms(rs, n):
    """Sum of n uniforms from the kernels' inlined xoshiro256** (``_rng.uniform``)."""
    s = 0.0
    for _ in range(n):
        s += _rng.uniform(rs)
    return s


def kernel_rate(rates, N, M, hops, repeats, sampler):
    """Hops/s of one sampler's kernel at stationarity (three warm-up blocks of ``hops``)."""
    rng = np.random.default_rng(1)
    run = gillespie.Hopper(rates.bind(N, M), N, M, gillespie._placement(N, M, rng),
                           rng, sampler)

    def block():
        run.start()
        run.advance(hops)

    for _ in range(3):  # warm up: compile, and bring the histogram near stationarity
        block()
    return hops / median_time(block, repeats), run.k_max


def direct_rate(rates, N, M, hops, repeats):
    model = rates.bind(N, M)
    k = np.arange(N + 1.0)
    w_in = np.array([model.w_in(k, Z / M, 1.0, N, M) for Z in range(M + 1)])
    w_out = np.array([model.w_out(k, Z / M, 1.0, N, M) for Z in range(M + 1)])
    rng = np.random.default_rng(2)
    n = rng.multinomial(N, np.full(M, 1.0 / M)).astype(np.int64)
    hh, ht = np.zeros(N + 1), np.zeros(N + 1)
    _direct.direct_hops(n, w_in, w_out, 10, rng, hh, ht)
    return hops / median_time(lambda: _direct.direct_hops(n, w_in, w_out, hops, rng, hh, ht), repeats)


def master_work_precision(N, M, rates, repeats):
    """ODE time against error: at t = 20 (transient, against Radau at rtol 1e-13) and at
    t = 2000 (stationary, against the exact law); and the direct stationary solve."""
    law = boxes.stationary(rates, N, M).P
    ref = boxes.integrate(rates, N, M, 20.0, rtol=1e-13, atol=1e-17).P[-1]
    rows = []
    for method in ("Radau", "BDF", "LSODA"):
        for rtol in (1e-4, 1e-6, 1e-8, 1e-10):
            sol = {}

            def go():
                sol["s"] = boxes.integrate(rates, N, M, 20.0, method=method, rtol=rtol, atol=rtol * 1e-4)
            t = median_time(go, repeats)
            s = sol["s"]
            rows.append({"what": f"ODE {method} to t=20", "rtol": rtol, "time_s": t,
                         "error": float(np.abs(s.P[-1] - ref).max()), "nfev": int(s.nfev), "njev": int(s.njev)})
    for method in ("Radau", "BDF"):
        for rtol in (1e-4, 1e-6, 1e-8, 1e-10):
            sol = {}

            def go():
                sol["s"] = boxes.integrate(rates, N, M, 2000.0, method=method, rtol=rtol, atol=rtol * 1e-4)
            t = median_time(go, repeats)
            s = sol["s"]
            rows.append({"what": f"ODE {method} to t=2000", "rtol": rtol, "time_s": t,
                         "error": float(np.abs(s.P[-1] - law).max()), "nfev": int(s.nfev), "njev": int(s.njev)})
    res = {}

    def direct():
        res["P"], res["it"] = boxes.master_stationary(rates, N, M)
    t = median_time(direct, repeats)
    rows.append({"what": "direct stationary (Newton)", "rtol": None, "time_s": t,
                 "error": float(np.abs(res["P"] - law).max()), "nfev": res["it"], "njev": res["it"]})
    return rows

SIDE_BY_SIDE = [  # (rates, beta, N, M, sampler): a few representative points per sampler
    ("unbiased", None, 10 ** 3, 10 ** 2, "slots"), ("biased", None, 10 ** 5, 10 ** 4, "slots"),
    ("power", 0.5, 10 ** 4, 10 ** 3, "slots"), ("biased", None, 10 ** 6, 10 ** 5, "slots"),
    ("power", 1.5, 10 ** 3, 10 ** 2, "bands"), ("biased", None, 10 ** 6, 10 ** 4, "bands"),
    ("power", 1.95, 10 ** 5, 10 ** 4, "bands"), ("unbiased", None, 10 ** 5, 10 ** 5, "fenwick"),
    ("power", 1.5, 300, 300, "fenwick"), ("power", 0.5, 10 ** 4, 10 ** 3, "fenwick"),
]


def side_by_side(package: Path, hops: int = 1_000_000, rounds: int = 9):
    """This package's kernels against those of the copy at ``package``, in one process:
    both started from the same placement and seed (the same trajectory, where they give the
    same results), warmed up two blocks, then ``rounds`` blocks of ``hops`` each, the two
    timed back to back in alternating order. Prints the median of the paired ratios
    (old time / new time: above 1, the new kernels are faster) and their range."""
    sys.path.insert(0, str(package.parent))
    old = importlib.import_module(f"{package.name}.gillespie")
    print(f"{'rates':<12} {'N':>8} {'M':>7} {'sampler':>8} {'new/old speed':>14} {'range':>12}")
    for name, beta, N, M, sampler in SIDE_BY_SIDE:
        model = boxes.make(name, beta).bind(N, M)
        runs = []
        for g in (old, gillespie):
            rng = np.random.default_rng(1)
            runs.append(g.Hopper(model, N, M, g._placement(N, M, rng), rng, sampler))

        def block(run):
            t0 = time.process_time()
            run.start()
            run.advance(hops)
            return time.process_time() - t0

        for _ in range(2):
            for run in runs:
                block(run)
        ratios = []
        for r in range(rounds):
            pair = runs if r % 2 == 0 else runs[::-1]
            t = {id(run): block(run) for run in pair}
            ratios.append(t[id(runs[0])] / t[id(runs[1])])
        label = name if beta is None else f"{name}({beta:g})"
        print(f"{label:<12} {N:>8} {M:>7} {sampler:>8} {np.median(ratios):>14.3f} "
              f"{min(ratios):>6.3f}-{max(ratios):.3f}", flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--against", metavar="PACKAGE_DIR",
                    help="another copy of the boxes package, run side by side with this one")
    ap.add_argument("--rounds", type=int, default=9, help="paired rounds per point (--against)")
    args = ap.parse_args(argv)
    if args.against:
        side_by_side(Path(args.against), rounds=args.rounds)
        return
    repeats = 3 if args.quick else 5
    hops = 1_000_000 if args.quick else 5_000_000
    cpu = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo")
                if line.startswith("model name")), platform.machine())
    out = {"machine": f"{cpu}, {platform.system()}, python {platform.python_version()}, "
                      f"numpy {np.__version__}", "repeats": repeats, "hops_per_chunk": hops}
    rng = np.random.default_rng(0)
    rs = rng.integers(1, 2 ** 63, size=4, dtype=np.uint64)
    _uniforms(rng, 10)
    _kernel_uniforms(rs, 10)
    floor = {"numpy_generator": 1e7 / median_time(lambda: _uniforms(rng, 10 ** 7), repeats),
             "kernel_xoshiro": 1e7 / median_time(lambda: _kernel_uniforms(rs, 10 ** 7), repeats)}
    out["uniforms_per_s"] = floor
    print(f"floor: {floor['kernel_xoshiro']:.3g} uniforms/s from the kernels' xoshiro256** "
          f"({floor['numpy_generator']:.3g}/s from numba's Generator.random()); a hop draws ~2-5")
    rows = []
    grid = [(N, M) for N in (10 ** 3, 10 ** 4, 10 ** 5, 10 ** 6) for M in (10 ** 2, 10 ** 3, 10 ** 4, 10 ** 5)
            if N >= M]
    print(f"\n{'rates':<12} {'N':>8} {'M':>7} {'k_max':>6} {'slots hops/s':>13} {'bands hops/s':>13} "
          f"{'Fenwick hops/s':>15} {'auto':>8} {'direct hops/s':>14} {'auto/direct':>12}")
    for name, model in (("unbiased", boxes.unbiased()), ("biased", boxes.biased()),
                        ("power(0.5)", boxes.power(0.5)), ("power(1.5)", boxes.power(1.5)),
                        ("power(1.95)", boxes.power(1.95))):
        slots_apply = gillespie.sampler_for(gillespie.separable(model.bind(100, 10), 100, 10)) == "slots"
        for N, M in grid:
            fen, kmax = kernel_rate(model, N, M, hops, repeats, "fenwick")
            slots = kernel_rate(model, N, M, hops, repeats, "slots")[0] if slots_apply else None
            bands = kernel_rate(model, N, M, hops, repeats, "bands")[0]
            auto = gillespie.sampler_for(gillespie.separable(model.bind(N, M), N, M))
            best = {"slots": slots, "bands": bands, "fenwick": fen}[auto]  # simulate's default
            # the reference tabulates W[Z, k]: only where that table is small (and no mu)
            direct = (direct_rate(model, N, M, max(2000, 2_000_000 // M), repeats)
                      if (M + 1) * (N + 1) <= 2e7 and model.mu_beta is None else None)
            rows.append({"rates": name, "N": N, "M": M, "k_max": kmax, "slots_hops_per_s": slots,
                         "bands_hops_per_s": bands, "fenwick_hops_per_s": fen, "auto": auto,
                         "direct_hops_per_s": direct,
                         "ratio": best / direct if direct else None})
            print(f"{name:<12} {N:>8} {M:>7} {kmax:>6} {(f'{slots:.3g}' if slots else '-'):>13} "
                  f"{bands:>13.3g} {fen:>15.3g} "
                  f"{auto:>8} {(f'{direct:.3g}' if direct else '-'):>14} "
                  f"{(f'{best / direct:.3g}' if direct else '-'):>12}", flush=True)
    out["gillespie"] = rows
    print("\nboxes.simulate end to end (10^7 hops + 10 % burn-in from uniform placement, 64 chunks)")
    whole = []
    for name, beta, N, M in (("biased", None, 10 ** 3, 10 ** 2), ("biased", None, 10 ** 6, 10 ** 5),
                             ("power", 0.5, 10 ** 3, 10 ** 2), ("power", 0.5, 10 ** 6, 10 ** 5),
                             ("power", 1.5, 10 ** 6, 10 ** 4)):
        boxes.simulate(name, 100, 10, 1000, beta=beta, rng=1)
        t = median_time(lambda: boxes.simulate(name, N, M, 10 ** 7, beta=beta, rng=1), 3)
        whole.append({"rates": name, "beta": beta, "N": N, "M": M, "hops_per_s": 1.1e7 / t})
        print(f"  {name:<8} beta={beta!s:<5} N={N:>8} M={M:>7}: {1.1e7 / t:.3g} hops/s", flush=True)
    out["simulate"] = whole
    print("\nmaster equation, biased N=300, M=100 (error: max |P - exact|)")
    wp = master_work_precision(300, 100, "biased", repeats)
    for r in wp:
        print(f"  {r['what']:<28} rtol={r['rtol']!s:<7} {r['time_s']:.3g} s  error {r['error']:.2e}  "
              f"nfev {r['nfev']} njev {r['njev']}")
    out["master"] = wp
    print("\nexact mean-field law (incl. rate checks)")
    ex = []
    for rates, beta in (("unbiased", None), ("biased", None), ("power", 0.5)):
        for N in (10 ** 3, 10 ** 4, 10 ** 5, 10 ** 6):
            boxes.stationary(rates, 100, 10, beta=beta)
            t = median_time(lambda: boxes.stationary(rates, N, N // 10, beta=beta), repeats)
            ex.append({"rates": rates, "N": N, "M": N // 10, "time_s": t})
            print(f"  {rates:<9} N={N:>8} M={N // 10:>7}: {t:.3g} s")
    out["exact"] = ex
    Path(__file__).with_name("boxes_speed.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
