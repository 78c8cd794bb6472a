"""Speed and size of the Bird/DSMC process and of the spatial observables.

    python3 benchmarks/bird_speed.py [--quick]

Prints markdown tables (medians of repeated timings, one core, numba):
1. particle-steps/s of ``Bird.advance`` (kernel ``paper``) for d = 1, 2, 3 and
   N = 1e3 .. 1e6, against the random-number floor (the same Generator drawing the step's
   N d normals and N uniforms in a numba loop) and the plain-numpy
   ``langevin.bird.step_reference`` (same algorithm, same draws);
2. bytes per particle held by a Bird instance, and the peak RSS of a process holding a
   3D N = 1e6 system after 5 steps;
3. seconds per sample of each spatial observable on uniform points against N.
"""
from __future__ import annotations

import argparse
import math
import platform
import resource
import statistics
import subprocess
import sys
import time

import numpy as np
from numba import njit

sys.path.insert(0, __file__.rsplit("/benchmarks/", 1)[0])

from langevin import spatial as S  # noqa: E402
from langevin.bird import Bird, step_reference  # noqa: E402

RANGE = {1: 0.4, 2: 0.63, 3: 0.8}


@njit(cache=True)
def _floor(n_steps, N, d, rng):
    """The random numbers of n_steps Bird steps alone: N d normals and N uniforms each."""
    acc = 0.0
    for _ in range(n_steps):
        for k in range(N * d):
            acc += rng.standard_normal()
        for k in range(N):
            acc += rng.random()
    return acc


def median_time(fn, repeats):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def make(d, N):
    return Bird(d=d, N=N, L=N ** (1 / d), tau=1.0, T_F=1.0, r=0.5, dt=0.01, tau_c=0.5,
                l=RANGE[d], kernel="paper", seed=1)


def throughput(quick):
    Ns = [10 ** 3, 10 ** 4, 10 ** 5] + ([] if quick else [10 ** 6])
    print("| d | N | numba steps/s x N | floor (random numbers only) | numba / floor | numpy reference | numba / numpy |")
    print("|---|---|---|---|---|---|---|")
    for d in (1, 2, 3):
        for N in Ns:
            sim = make(d, N)
            steps = max(5, int(3e6 // N))
            sim.advance(2)                      # compile and settle
            t_nb = median_time(lambda: sim.advance(steps), 5) / steps
            rng = np.random.default_rng(2)
            _floor(1, 10, d, rng)
            t_fl = median_time(lambda: _floor(steps, N, d, rng), 5) / steps
            if N <= 10 ** 4 or (N == 10 ** 5 and not quick):
                ref = make(d, N)
                n_ref = 3 if N >= 10 ** 4 else 20
                t_np = median_time(lambda: [step_reference(ref) for _ in range(n_ref)], 3) / n_ref
                np_cell = f"{N / t_np:.3g}"
                ratio = f"{t_np / t_nb:.0f}x"
            else:
                np_cell, ratio = "-", "-"
            print(f"| {d} | {N:.0e} | {N / t_nb:.3g} | {N / t_fl:.3g} | {t_nb / t_fl:.2f} | {np_cell} | {ratio} |",
                  flush=True)


def memory():
    print("\n| d | N | bytes per particle (arrays of the instance) |")
    print("|---|---|---|")
    for d in (1, 2, 3):
        sim = make(d, 10 ** 5)
        total = sum(a.nbytes for a in vars(sim).values() if isinstance(a, np.ndarray))
        print(f"| {d} | 1e+05 | {total / sim.N:.0f} |")
    code = ("import sys, resource; sys.path.insert(0, %r)\n"
            "from langevin.bird import Bird\n"
            "s = Bird(d=3, N=10**6, L=100.0, tau=1.0, T_F=1.0, r=0.5, dt=0.01, tau_c=0.5, l=0.8, seed=1)\n"
            "s.advance(5)\n"
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)") % __file__.rsplit("/benchmarks/", 1)[0]
    rss = int(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             check=True).stdout.split()[-1])
    print(f"\npeak RSS of a process holding d = 3, N = 1e6 after 5 steps (numba and numpy loaded): "
          f"{rss / 1024:.0f} MiB")


def spatial_cost(quick):
    Ns = [10 ** 3, 10 ** 4, 10 ** 5] + ([] if quick else [10 ** 6])
    rng = np.random.default_rng(3)
    print("\n| observable (per sample) | d | " + " | ".join(f"N = {N:.0e}" for N in Ns) + " |")
    print("|---|---|" + "---|" * len(Ns))
    S.correlation_integral(rng.random((50, 2)), 7.0, S.log_grid(0.1, 1.0, 5))
    S.neighbour_counts(rng.random((50, 2)), 7.0, 1.0)
    for d in (1, 2, 3):
        rows = {}
        for N in Ns:
            L = N ** (1 / d)
            x = rng.random((N, d)) * L
            v = rng.standard_normal((N, d))
            R = S.log_grid(0.01, L / 4 if d == 1 else 10.0, 40)
            M = max(1, round(N / 2.5))
            cases = {"correlation_integral (40 R, R_max = L/4 in 1D, 10 in 2D/3D)": lambda: S.correlation_integral(x, L, R),
                     "entropy / density_pdf (box counts)": lambda: S.box_counts(x, L, M),
                     "box_temperature": lambda: S.box_temperature(x, v, L, M),
                     "velocity_pdf_at_density (R = 2)": lambda: S.neighbour_counts(x, L, 2.0),
                     "a2": lambda: S.sonine_a2(v)}
            for name, fn in cases.items():
                rows.setdefault(name, []).append(median_time(fn, 3 if N >= 10 ** 6 else 5))
        for name, ts in rows.items():
            print(f"| {name} | {d} | " + " | ".join(f"{t * 1e3:.3g} ms" for t in ts) + " |")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="N up to 1e5 only")
    args = parser.parse_args()
    print(f"machine: {platform.processor() or platform.machine()}, {platform.python_version()}, "
          f"numpy {np.__version__}; one thread; medians of 5 timings\n")
    throughput(args.quick)
    memory()
    spatial_cost(args.quick)


if __name__ == "__main__":
    main()
