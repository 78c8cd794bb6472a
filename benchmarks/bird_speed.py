"""Speed and size of the Bird/DSMC process and of the spatial observables.

    python3 benchmarks/bird_speed.py [--quick]

Prints markdown tables (medians of repeated timings, one core, numba):
1. particle-steps/s of ``Bird.advance`` (kernel ``paper``) for d = 1, 2, 3 and
   N = 1e3 .. 1e6, against the random-number floor (the same Generator drawing the step's
   N d normals and N uniforms in a numba loop) and the plain-numpy
   ``langevin.bird.step_reference`` (same algorithm, same draws);
2. bytes per particle held by a Bird instance, and the peak RSS of a process holding a
   3D N = 1e6 system after 5 steps;
3. seconds per sample of each spatial observable on uniform points against N (1e3..1e5);
4. stress: 1e7-step runs of N = 2 and 1e5-step runs of N = 1000, momentum drift;
5. the error of T_g against its Boltzmann-limit value as dt -> 0, and the measured order.
"""
from __future__ import annotations

import argparse
import platform
import subprocess
import sys
import time

import numpy as np
from numba import njit

sys.path.insert(0, __file__.rsplit("/benchmarks/", 1)[0])

from _timing import median_time

from langevin import spatial as S  # noqa: E402
from langevin.bird import Bird, maxwell_limit, step_reference  # noqa: E402
from langevin.stats import scalar  # noqa: E402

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
    Ns = [10 ** 3, 10 ** 4, 10 ** 5]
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
            R = S.log_grid(0.01, {1: L / 4, 2: 10.0, 3: 4.0}[d], 40)
            M = max(1, round(N / 2.5))
            cases = {"correlation_integral (40 R; R_max = L/4, 10, 4 in d = 1, 2, 3)": lambda: S.correlation_integral(x, L, R),
                     "entropy / density_pdf (box counts)": lambda: S.box_counts(x, L, M),
                     "box_temperature": lambda: S.box_temperature(x, v, L, M),
                     "velocity_pdf_at_density (R = 2)": lambda: S.neighbour_counts(x, L, 2.0),
                     "a2": lambda: S.sonine_a2(v)}
            for name, fn in cases.items():
                rows.setdefault(name, []).append(median_time(fn, 3 if N >= 10 ** 6 else 5))
        for name, ts in rows.items():
            print(f"| {name} | {d} | " + " | ".join(f"{t * 1e3:.3g} ms" for t in ts) + " |")


def stress():
    """Long runs: N = 2 for 1e7 steps and N = 1000 in 2D for 1e5 steps, free cooling
    (thermostat none: momentum is conserved) and kicks (centre of mass removed each step);
    prints the drift of the total momentum (from its value after the first step) and the
    energy bookkeeping error."""
    print("\n| case | steps | collisions | max drift of total momentum | |E0 - E - dissipated| / E0 |")
    print("|---|---|---|---|---|")
    for N, d, steps, thermostat in ((2, 2, 10 ** 7, "none"), (2, 3, 10 ** 7, "kicks"),
                                    (1000, 2, 10 ** 5, "none"), (1000, 2, 10 ** 5, "kicks")):
        sim = Bird(d=d, N=N, L=N ** (1 / d), tau=1.0, T_F=1.0, r=0.9 if thermostat == "none" else 0.5,
                   dt=0.01, tau_c=0.5, l=RANGE[d] if N > 2 else 10.0, kernel="paper",
                   thermostat=thermostat, T0=1.0, seed=4)
        if thermostat == "kicks":       # the first step removes the initial momentum
            sim.advance(1)
        p0 = sim.v.sum(axis=0).copy()
        E0 = sim.kinetic_energy()
        drift, coll, diss, inj = 0.0, 0, 0.0, 0.0
        chunk = steps // 100
        for _ in range(100):
            c = sim.advance(chunk)
            coll += c.collisions
            diss += c.dissipated
            inj += c.injected
            drift = max(drift, float(np.abs(sim.v.sum(axis=0) - p0).max()))
        book = abs(E0 + inj - sim.kinetic_energy() - diss) / E0
        print(f"| N={N}, d={d}, {thermostat} | {steps:.0e} | {coll} | {drift:.2e} | {book:.1e} |", flush=True)


def boltzmann_limit(N=2000, tau=1.0, tau_c=0.5, r=0.5, d=2, T_F=1.0):
    """Error of T_g and of a2 (the velocity pdf's fourth cumulant) against the Boltzmann-limit
    values as dt -> 0, kernel ``maxwell`` with l > L/2 (every particle a candidate: no
    space, P(candidate) = 1). Each particle starts collisions at rate 1/tau_c and a
    collision loses (1 - r^2)(g.s)^2/4, <(g.s)^2> = 2 T for uncorrelated partners, so
    dT/dt = 2 (T_F - T)/tau - (1 - r^2) T/(d tau_c) and T* = T_F / (1 + tau (1 - r^2)/(2 d tau_c));
    a2* from :func:`langevin.bird.maxwell_limit` (exact moment closure). Finite N biases both by O(1/N) (a Gaussian sample's a2 has
    mean -2/(N d + 2))."""
    T_star, a2_star = maxwell_limit(tau, tau_c, r, T_F)
    print(f"\nBoltzmann limit: maxwell kernel, d={d}, N={N}, tau={tau}, tau_c={tau_c}, r={r}, "
          f"l > L/2; T* = {T_star:.6f}, a2* = {a2_star:.6f}\n")
    print("| dt | T_g | stderr | T_g - T* | a2 | stderr | a2 - a2* | run time (s) |")
    print("|---|---|---|---|---|---|---|---|")
    dts, errs, a2_errs = [], [], []
    for dt in (0.08, 0.04, 0.02, 0.01, 0.005):
        sim = Bird(d=d, N=N, L=N ** (1 / d), tau=tau, T_F=T_F, r=r, dt=dt, tau_c=tau_c,
                   l=10 * N ** (1 / d), kernel="maxwell", T0=T_star, seed=7)
        t0 = time.process_time()
        sim.advance(int(round(5.0 / dt)))
        n = max(1, int(round(0.5 / dt)))
        Tg, a2 = [], []
        for _ in range(400):
            c = sim.advance(n)
            Tg.append(2 * c.kinetic_integral / (N * d * c.time))
            v2 = np.sum(sim.v * sim.v, axis=1)
            a2.append(d * np.mean(v2 * v2) / ((d + 2) * np.mean(v2) ** 2) - 1)
        cpu = time.process_time() - t0
        s, sa = scalar(Tg), scalar(a2)
        dts.append(dt)
        errs.append(s["value"] - T_star)
        a2_errs.append(sa["value"] - a2_star)
        print(f"| {dt} | {s['value']:.5f} | {s['stderr']:.1e} | {s['value'] - T_star:+.5f} | "
              f"{sa['value']:.4f} | {sa['stderr']:.1e} | {sa['value'] - a2_star:+.4f} | {cpu:.1f} |",
              flush=True)
    slope = np.polyfit(np.log(dts[:4]), np.log(np.abs(errs[:4])), 1)[0]
    slope_a2 = np.polyfit(np.log(dts[:3]), np.log(np.abs(a2_errs[:3])), 1)[0]
    print(f"\nmeasured order in dt: T_g {slope:.2f} (four largest dt), a2 {slope_a2:.2f} (three largest dt)")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="N up to 1e5 only (throughput)")
    parser.add_argument("--stress", action="store_true", help="only the long stress runs")
    parser.add_argument("--boltzmann", action="store_true", help="only the dt -> 0 error study")
    args = parser.parse_args()
    if args.stress:
        stress()
        return
    if args.boltzmann:
        boltzmann_limit()
        return
    print(f"machine: {platform.processor() or platform.machine()}, {platform.python_version()}, "
          f"numpy {np.__version__}; one thread; medians of 5 timings\n")
    throughput(args.quick)
    memory()
    spatial_cost(args.quick)
    stress()
    boltzmann_limit()


if __name__ == "__main__":
    main()
