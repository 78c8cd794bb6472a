"""Speed and accuracy of the mean-field model (issue 5); results in benchmarks/meanfield.md.

    PYTHONPATH=. python3 benchmarks/meanfield_speed.py [--quick] [--threads]

1. Cost of one mean-field force evaluation F_i = (1/N) sum_j g(v_i - v_j) against N: the
   exact O(N) linear sum, the exact sorted prefix sums (two-regime, beta' = 0), for
   two-regime beta' = 1/2 the exact sorted sum (cubic + exponentials) and the FFT sum
   (4096 nodes), and the plain O(N^2) numpy sum of the same g.
2. Particles: run time against error in T_g for (N, dt); linear g against the exact
   T_F / (1 + gamma tau), two-regime g against the converged stationary law.
3. PDE: run time against error for the grid size, stationary law and Fokker-Planck in time.
5. Threads (issue 23): the sort, one sorted force evaluation and a step of the particles at
   N = 1e5 and 1e6 on 1 and 2 threads (``--threads`` runs this section alone): wall time,
   the CPU time of all threads, of the calling thread and of the others (Linux schedstat),
   the time spent waiting for a core, and whether the numbers are those of 1 thread; a
   control row (pure arithmetic in two equal halves, ideally 2x) says what the machine allows.
6. ``--against DIR`` (another checkout) alone: a step of the sorted forces at N = 1e5 and 1e6,
   this tree's Stepper and DIR's in one process in alternating rounds (who goes first
   alternates too), on one thread (``NUMBA_NUM_THREADS=1`` for the same on the numba side),
   their velocities compared bit for bit; with the parts of this tree's step (the sort, the
   sort from the previous order, the sorted force's kernel, the noise) timed alone.

Times are medians of repeats (numba compiled beforehand), on one core unless said.
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import time

import numba
import numpy as np
from _timing import control, median_time, module_of, timed_threads

from granukin import scenes
from granukin.meanfield import _kernels, forces, particles

try:
    from granukin.meanfield import _parallel
except ImportError:  # a tree before issue 23 (PYTHONPATH=it): section 5 on one thread, no sort row
    _parallel = None
from granukin.meanfield.fokker_planck import FokkerPlanck, Grid
from granukin.meanfield.stationary import solve


def force_cost(quick):
    print("\n## 1. One force evaluation (median seconds)\n")
    lin, sor, fft = forces.linear(2.0), forces.two_regime(0.1, 0.0, 0.3), forces.two_regime(0.1, 0.5, 0.3)
    rng = np.random.default_rng(0)
    print("| N | linear O(N) | sorted, beta'=0 | sorted, beta'=1/2 | fft, beta'=1/2 (4096 nodes) "
          "| numpy O(N^2) | numpy / sorted beta'=0 | numpy / fft |")
    print("|---|---|---|---|---|---|---|---|")
    sizes = [1000, 4000, 16000] + ([] if quick else [100000, 1000000])
    for n in sizes:
        v = rng.standard_normal(n)
        reps = 5 if n <= 100000 else 3
        t_lin = median_time(lambda: particles.mean_field_force(v, lin), reps, warmup=1)
        t_sor = median_time(lambda: particles.mean_field_force(v, sor), reps, warmup=1)
        t_pow = median_time(lambda: particles.mean_field_force(v, fft, "sorted"), reps, warmup=1)
        t_fft = median_time(lambda: particles.mean_field_force(v, fft, "fft", 4096), reps, warmup=1)
        if n <= 16000:
            t_dir = median_time(lambda: particles.direct_force(v, sor), 3, warmup=1)
            ratio = f"{t_dir / t_sor:.0f} | {t_dir / t_fft:.0f}"
            t_dir = f"{t_dir:.3g}"
        else:
            t_dir, ratio = "-", "- | -"
        print(f"| {n} | {t_lin:.3g} | {t_sor:.3g} | {t_pow:.3g} | {t_fft:.3g} | {t_dir} | {ratio} |")
    v = rng.standard_normal(4000)
    ref = particles.direct_force(v, fft)
    err = np.abs(particles.mean_field_force(v, fft, "sorted") - ref).max()
    print(f"\nExact sorted sum for beta' = 1/2, N = 4000: max abs error {err:.1e} against the O(N^2) sum.")
    print("\nFFT error against the O(N^2) sum, N = 4000, two-regime beta' = 1/2:\n")
    print("| nodes | max abs error | max abs F |")
    print("|---|---|---|")
    for bins in (256, 1024, 4096, 16384):
        err = np.abs(particles.mean_field_force(v, fft, "fft", bins) - ref).max()
        print(f"| {bins} | {err:.2e} | {np.abs(ref).max():.3g} |")


def particle_precision(quick):
    print("\n## 2. Particles: run time against error in T_g (burn-in 2, duration 20, samples every 0.25)\n")
    cases = [("linear", {"g": "linear", "gamma": 2.0}, 1.0 / 3.0),
             ("two_regime", {"g": "two_regime", "tau_c": 0.1, "beta_prime": 0.0, "u_c": 0.3},
              solve(Grid(6.0, 8192), forces.two_regime(0.1, 0.0, 0.3), 1.0, 1.0).T_g)]
    print("| g | N | dt | wall s | T_g | stderr | error | error / stderr |")
    print("|---|---|---|---|---|---|---|---|")
    sizes = [1000, 10000] + ([] if quick else [100000])
    for name, g, exact in cases:
        for n in sizes:
            for dt in ((0.1, 0.05, 0.025) if name == "linear" else (0.05, 0.025, 0.0125)):
                s = {"model": "meanfield", "seed": 1,
                     "params": {"N": n, "tau": 1.0, "T_F": 1.0, "dt": dt, "method": "particles", **g},
                     "time": {"burn_in": 2.0, "duration": 20.0, "sample_every": 0.25},
                     "observe": {"T_g": True}}
                res = scenes.run(s)
                t = res["observables"]["T_g"]
                err = t["value"] - exact
                print(f"| {name} | {n} | {dt} | {res['wall_time']:.2f} | {t['value']:.5f} | {t['stderr']:.1e} "
                      f"| {err:+.1e} | {err / t['stderr']:+.1f} |")
    print(f"\nreference T_g: linear 1/3 (exact), two-regime {cases[1][2]:.6f} (stationary law, 8192 cells)")


def million():
    print("\n## 2b. N = 10^6 particles through the scene runner (burn-in 0.5, duration 0.5, dt = 0.01)\n")
    print("| g | force_method | wall s | particle-steps / s | T_g | stderr |")
    print("|---|---|---|---|---|---|")
    for g, method in (("linear", "auto"), ("two_regime", "auto"), ("two_regime", "fft")):
        s = {"model": "meanfield", "seed": 1,
             "params": {"N": 10 ** 6, "tau": 1.0, "T_F": 1.0, "dt": 0.01, "g": g, "tau_c": 0.1,
                        "u_c": 0.3, "force_method": method, "method": "particles"},
             "time": {"burn_in": 0.5, "duration": 0.5, "sample_every": 0.05},
             "observe": {"T_g": True}}
        res = scenes.run(s)
        t = res["observables"]["T_g"]
        print(f"| {g} | {method} | {res['wall_time']:.1f} | {1e6 * 100 / res['wall_time']:.2e} "
              f"| {t['value']:.5f} | {t['stderr']:.1e} |")


def pde_precision(quick):
    print("\n## 3. PDE: run time against error for the grid (two-regime tau_c = 0.1, beta' = 0, u_c = 0.3, tau = T_F = 1)\n")
    f = forces.two_regime(0.1, 0.0, 0.3)
    ref = solve(Grid(6.0, 16384), f, 1.0, 1.0)
    print("| cells | stationary s | iterations | T_g error | FP to t = 10 (dt = 0.01) s | FP T_g error |")
    print("|---|---|---|---|---|---|")
    for cells in (128, 256, 512, 1024, 2048) + (() if quick else (4096,)):
        grid = Grid(6.0, cells)
        t_st = median_time(lambda: solve(grid, f, 1.0, 1.0), 3, warmup=1)
        st = solve(grid, f, 1.0, 1.0)
        solver = FokkerPlanck(grid, f, 1.0, 1.0, 0.01)
        box = {}
        t_fp = median_time(lambda: box.update(p=solver.advance(grid.gaussian(1.0), 1000)), 1 if cells > 1024 else 3)
        print(f"| {cells} | {t_st:.3g} | {st.iterations} | {st.T_g - ref.T_g:+.2e} | {t_fp:.3g} "
              f"| {grid.moment(box['p'], 2) - ref.T_g:+.2e} |")
    print(f"\nreference: stationary law on 16384 cells, T_g = {ref.T_g:.8f}, a2 = {ref.a2:.6f}")


def thread_scaling(quick):
    print("\n## 5. Threads: 1 against 2 (median ms; two_regime tau_c = 0.1, beta' = 0, u_c = 0.3, sorted; "
          "linear gamma = 1; dt = 0.01)\n")
    print(f"numba threading layer {numba.threading_layer() if numba.get_num_threads() else '-'}, "
          f"OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY')}, load average {os.getloadavg()[0]:.1f} at the start\n")
    print("| N | timed | threads | wall | CPU, all threads | calling thread | other threads "
          "| max(calling, other) | 1-thread CPU / max | 1-thread wall / wall | waiting for a core "
          "| numbers of 1 thread |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    two, lin, power = forces.two_regime(0.1, 0.0, 0.3), forces.linear(1.0), forces.two_regime(0.1, 0.5, 0.3)
    counts = (1, 2) if _parallel and numba.config.NUMBA_NUM_THREADS >= 2 else (1,)
    for n in (10 ** 5,) + (() if quick else (10 ** 6,)):
        v0 = np.random.default_rng(3).standard_normal(n)
        cases = [("control: 2 halves of arithmetic", lambda: control(v0[:10 ** 5], np.zeros(2), 300))]
        cases += [("sort", lambda: _parallel.sort(v0)[1])] if _parallel else []
        cases += [("sorted force", lambda: particles.mean_field_force(v0, two)),
                  ("fft force, beta' = 1/2", lambda: particles.mean_field_force(v0, power, "fft", 4096)),
                  ("two_regime step", lambda: _step(two, v0, 1)),
                  ("linear, 10 steps", lambda: _step(lin, v0, 10))]
        for name, fn in cases:
            got = {}
            for t in counts:
                numba.set_num_threads(t)
                got[t] = np.array(fn(), copy=True)   # the sort returns a view of a kept work array
            rows = timed_threads({t: (t, fn) for t in counts}, 11 if n <= 10 ** 5 else 5)
            one = rows[1] * 1e3
            for t in counts:
                row = rows[t] * 1e3
                same = "-" if t == 1 else ("same bits" if np.array_equal(got[t], got[1]) else "DIFFERENT")
                crit = max(row[2], row[3])
                print(f"| {n:.0e} | {name} | {t} | {row[0]:.1f} | {row[1]:.1f} | {row[2]:.1f} | {row[3]:.1f} "
                      f"| {crit:.1f} | {one[2] / crit:.2f} | {one[0] / row[0]:.2f} | {row[4]:.1f} | {same} |", flush=True)
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)


def _step(force, v0, steps):
    """``steps`` steps of the particles from v0 (seed 1): the velocities after them."""
    v = v0.copy()
    particles.Stepper(force, 0.01, 1.0, 1.0).advance(v, steps, 1)
    return v


SIDE_BY_SIDE = {"two_regime(0.1, 0, 0.3)": lambda m: m.two_regime(0.1, 0.0, 0.3),
                "two_regime(0.1, 1, 0.3)": lambda m: m.two_regime(0.1, 1.0, 0.3),
                "-u|u| - sign(u)/2": lambda m: m.from_expression("-u*Abs(u) - sign(u)/2")}


def side_by_side(tree, quick):
    """Section 6: this tree's step against ``tree``'s, in one process (module docstring)."""
    other = module_of(tree, "meanfield", "particles")
    other_forces = sys.modules["against_meanfield.forces"]
    print(f"\n## 6. A step side by side with {tree} (dt = 0.005, tau = T_F = 1; CPU ms, medians; "
          f"{numba.get_num_threads()} numba thread(s))\n")
    print("| N | g | this tree ms/step | other ms/step | other / this (range) | particle-steps/s "
          "| same bits | sort | sort from the order | force kernel | noise |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for n in (10 ** 5,) + (() if quick else (10 ** 6,)):
        v0 = np.random.default_rng(5).standard_normal(n)
        for name, make in SIDE_BY_SIDE.items():
            ours = particles.Stepper(make(forces), 0.005, 1.0, 1.0)
            theirs = other.Stepper(make(other_forces), 0.005, 1.0, 1.0)
            a, b = v0.copy(), v0.copy()
            ours.advance(a, 1, 1)
            theirs.advance(b, 1, 1)
            ratios, times = [], {0: [], 1: []}
            for k in range(9 if n <= 10 ** 5 else 5):
                for who in ((0, 1) if k % 2 == 0 else (1, 0)):
                    t0 = time.process_time()
                    (ours if who == 0 else theirs).advance(a if who == 0 else b, 2, k)
                    times[who].append((time.process_time() - t0) / 2)
                ratios.append(times[1][-1] / times[0][-1])
            same = np.array_equal(a, b)
            a = a.copy()  # the noise below moves it
            p = ours.force.pieces
            vs, order = _parallel.sort(a)
            vs, order = vs.copy(), order.copy()
            w, out, s = np.empty(n + _kernels.SPAN), np.empty(n), np.empty((n + 1, p.inner.size))
            parts = [median_time(lambda: _parallel.sort(a), 5, 1),
                     median_time(lambda: _parallel.sort_from(a, order.copy()), 5, 1),
                     median_time(lambda: _kernels.sorted_force(a, vs, p.u_c, p.inner, p.outer, out, w, s,
                                                               False), 5, 1),
                     median_time(lambda: _parallel.ou(a, 0.99, 0.1, _parallel.streams(np.random.default_rng(1), n)),
                                 5, 1)]
            mine, rest = np.median(times[0]), np.median(times[1])
            print(f"| {n:.0e} | {name} | {1e3 * mine:.1f} | {1e3 * rest:.1f} | {np.median(ratios):.2f} "
                  f"({min(ratios):.2f}-{max(ratios):.2f}) | {n / mine:.2e} | {same} | "
                  + " | ".join(f"{1e3 * t:.1f}" for t in parts) + " |", flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="smaller sizes")
    parser.add_argument("--threads", action="store_true", help="section 5 (threads) alone")
    parser.add_argument("--against", help="another checkout: section 6 alone (a step side by side)")
    args = parser.parse_args()
    print(f"# meanfield benchmark\n\nmachine: {platform.processor() or platform.machine()}, "
          f"{platform.python_implementation()} {platform.python_version()}, numpy {np.__version__}, "
          f"load average {os.getloadavg()[0]:.1f} at the start")
    if args.against:
        side_by_side(args.against, args.quick)
        return
    if not args.threads:
        force_cost(args.quick)
        particle_precision(args.quick)
        million()
        pde_precision(args.quick)
    thread_scaling(args.quick)


if __name__ == "__main__":
    main()
