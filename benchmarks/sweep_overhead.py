"""Sweep throughput and overhead: points per minute against worker count, and what the
process pool and Dask cost per point against a bare loop over the same scenes.

    python3 benchmarks/sweep_overhead.py [--repeats 3] [--duration 20] [--sizes 10 60]

For each runner the wall time T(n) of a whole sweep of n points (start-up, runs, result
files) is measured at two n (default 10 and 60); T(n) = startup + n * per_point, so the two give
the start-up cost and the per-point cost. The bare loop is ``scenes.run`` then
``scenes.scene.write`` for each point in this process (kernels already compiled). The
overhead per point of a runner with one worker is its per-point cost minus the bare loop's.
Medians over the repeats. The points are small ring scenes (N = 50, tau = 2, r = 0.8,
dt = 0.02, duration 20: 1000 steps, or ``--duration``).
"""
from __future__ import annotations

import argparse
import os
import platform
import shutil
import statistics
import tempfile
import time
from pathlib import Path

from granukin import scenes
from granukin.scenes import scene as S
from granukin.scenes import sweep as SW


def sweep(n: int, duration: float) -> SW.Sweep:
    return SW.load({"seed": 1, "scene": {"model": "ring", "params": {"N": 50, "tau": 2.0, "dt": 0.02},
                                         "time": {"duration": duration},
                                         "observe": {"T_g": True, "W": True}},
                    "axes": {"r": [0.8], "replica": n}})


def bare(n: int, duration: float, out: Path) -> float:
    sw = sweep(n, duration)
    t0 = time.perf_counter()
    for i in range(n):
        S.write(scenes.run(sw.scene(i)), out / f"{i:06d}")
    return time.perf_counter() - t0


def runner(n: int, duration: float, out: Path, workers: int, dask: bool) -> float:
    t0 = time.perf_counter()
    summary = SW.run(sweep(n, duration), out, workers=workers, dask=dask, bar=False)
    assert summary["done"] == n
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--duration", type=float, default=20.0, help="time run by each point")
    parser.add_argument("--sizes", type=int, nargs=2, default=(10, 60), help="the two n")
    args = parser.parse_args()
    sizes = tuple(args.sizes)
    scenes.run(sweep(1, args.duration).scene(0))   # compile / load the numba cache in this process
    cases = [("bare loop", None, None)] + [(f"{'dask' if d else 'pool'} {w}", w, d)
                                           for d in (False, True) for w in (1, 2)]
    times = {name: {n: [] for n in sizes} for name, _, _ in cases}
    root = Path(tempfile.mkdtemp(prefix="sweep_bench_"))
    try:
        for rep in range(args.repeats):
            for name, workers, dask in cases:
                for n in sizes:
                    out = root / f"{name.replace(' ', '_')}_{n}_{rep}"
                    t = (bare(n, args.duration, out) if workers is None
                         else runner(n, args.duration, out, workers, dask))
                    times[name][n].append(t)
    finally:
        shutil.rmtree(root)
    load = os.getloadavg()[0]
    with open("/proc/cpuinfo") as f:
        cpu = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")),
                   platform.machine())
    print(f"machine: {cpu}, {os.cpu_count()} cores, "
          f"load average {load:.1f}; python {platform.python_version()}; "
          f"medians of {args.repeats}; points of duration {args.duration}")
    med = {name: {n: statistics.median(v) for n, v in d.items()} for name, d in times.items()}
    small, large = sizes
    per_point = {name: (m[large] - m[small]) / (large - small) for name, m in med.items()}
    startup = {name: m[small] - small * per_point[name] for name, m in med.items()}
    print(f"n = {small}, {large}; T(n) = start-up + n per_point; overhead/point: per_point - bare "
          f"loop's (marginal), and (T({large}) - bare T({large}))/{large} (start-up included)")
    print(f"{'runner':<10} {'T(' + str(small) + ') s':>8} {'T(' + str(large) + ') s':>8} "
          f"{'points/min':>10} {'start-up s':>10} {'per point ms':>12} {'marginal ms':>11} "
          f"{'whole run ms':>12}")
    for name, m in med.items():
        over = (per_point[name] - per_point["bare loop"]) * 1e3
        whole = (m[large] - med["bare loop"][large]) / large * 1e3
        print(f"{name:<10} {m[small]:8.2f} {m[large]:8.2f} {60 * large / m[large]:10.0f} "
              f"{startup[name]:10.2f} {1e3 * per_point[name]:12.1f} {over:11.1f} {whole:12.1f}")


if __name__ == "__main__":
    main()
