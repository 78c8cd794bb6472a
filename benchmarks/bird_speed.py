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
5. the error of T_g against its Boltzmann-limit value as dt -> 0, and the measured order;
6. ``--boltzmann-path``: the whole Boltzmann limit (dt, l, N) -> (0, 0, inf) and its separate
   legs, errors of T_g, a2 and the velocity pdf against CPU time, against the exact
   reference :func:`granukin.langevin.boltzmann.stationary_pdf`; writes bird_boltzmann_limit.{json,png}.
"""
from __future__ import annotations

import argparse
import json
import math
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, __file__.rsplit("/benchmarks/", 1)[0])

from _timing import median_time, rng_floor

from granukin.langevin import spatial as S  # noqa: E402
from granukin.langevin.bird import Bird, maxwell_limit, step_reference  # noqa: E402
from granukin.langevin.boltzmann import stationary_pdf  # noqa: E402
from granukin.langevin.observables import VelocityPdf  # noqa: E402
from granukin.langevin.plotting import save, subplots  # noqa: E402
from granukin.langevin.stats import scalar  # noqa: E402

RANGE = {1: 0.4, 2: 0.63, 3: 0.8}






def make(d, N):
    return Bird(d=d, N=N, L=N ** (1 / d), tau=1.0, T_F=1.0, r=0.5, dt=0.01, tau_c=0.5,
                l=RANGE[d], kernel="paper", scheme="serial", rng=1)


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
            rng_floor(1, 10 * d, 10, rng)
            t_fl = median_time(lambda: rng_floor(steps, N * d, N, rng), 5) / steps   # N d normals, N uniforms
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
            "from granukin.langevin.bird import Bird\n"
            "s = Bird(d=3, N=10**6, L=100.0, tau=1.0, T_F=1.0, r=0.5, dt=0.01, tau_c=0.5, l=0.8, scheme='serial', "
            "rng=1)\n"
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
                   thermostat=thermostat, T0=1.0, rng=4)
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
    a2* from :func:`granukin.langevin.bird.maxwell_limit` (exact moment closure). Finite N biases both by O(1/N) (a Gaussian sample's a2 has
    mean -2/(N d + 2))."""
    T_star, a2_star = maxwell_limit(tau, tau_c, r, T_F)
    print(f"\nBoltzmann limit: maxwell kernel, d={d}, N={N}, tau={tau}, tau_c={tau_c}, r={r}, "
          f"l > L/2; T* = {T_star:.6f}, a2* = {a2_star:.6f}\n")
    print("| dt | T_g | stderr | T_g - T* | a2 | stderr | a2 - a2* | run time (s) |")
    print("|---|---|---|---|---|---|---|---|")
    dts, errs, a2_errs = [], [], []
    for dt in (0.08, 0.04, 0.02, 0.01, 0.005):
        sim = Bird(d=d, N=N, L=N ** (1 / d), tau=tau, T_F=T_F, r=r, dt=dt, tau_c=tau_c,
                   l=10 * N ** (1 / d), kernel="maxwell", T0=T_star, rng=7)
        t0 = time.process_time()
        sim.advance(int(round(5.0 / dt)))
        n = max(1, int(round(0.5 / dt)))
        Tg, a2 = [], []
        for _ in range(400):
            c = sim.advance(n)
            Tg.append(2 * c.kinetic_integral / (N * d * c.time))
            a2.append(S.sonine_a2(sim.v))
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


# --- the Boltzmann limit (dt, l, N) -> (0, 0, inf) -------------------------------------
# d = 2, tau = 1, tau_c = 0.5, r = 0.5, kernel maxwell, T_F = 1 (the dt leg's point).
# Each row: (leg, N, L, l, dt, measured time). N t is chosen for a T_g standard error of
# about 0.63/sqrt(N t) (measured), a third of the bias expected at that point.
BOLTZMANN_POINTS = (
    # the limit: dt and l halve, N grows 2^(d+1) = 8 (candidates N pi l^2/L^2 double), L fixed
    [("path", 250 * 8 ** j, 10.0, 2.0 / 2 ** j, 0.04 / 2 ** j, 100.0 / 2 ** j) for j in range(4)]
    # l -> 0 at fixed N = 2000, L = 10, dt = 0.005 (l = 6 > L/2: every particle a candidate)
    + [("l", 2000, 10.0, l, 0.005, 400.0) for l in (6.0, 2.0, 1.0, 0.5, 0.3)]
    # N -> inf at fixed l = 0.5, L = 10, dt = 0.005: N (l/L)^d grows (Wagner's N limit)
    + [("N", N, 10.0, 0.5, 0.005, 8e5 / N) for N in (500, 1000, 4000, 8000)]
    # N -> inf at fixed density N/L^2 = 1 (the paper's), l = 1, dt = 0.005: thermodynamic limit
    + [("density", N, math.sqrt(N), 1.0, 0.005, 8e5 / N) for N in (1000, 4000, 16000, 64000)]
)


def boltzmann_point(ref, leg, N, L, l, dt, t_run, seed, burn=3.0, every=0.5, bins=40):
    """One Bird ``maxwell`` run (d = 2) against the reference law ``ref``: T_g, a2, the
    collision rate and the L2 distance of the velocity histogram (components pooled, 40 bins
    on +-4 sqrt(T*)) from the reference bin means. The distance is
    D = sum_b w_b [(h_b - f_b)^2 - s_b^2], s_b the standard error of bin b from 16 block
    means, so E[D] = ||E h - f||^2 (the noise removed); its error is propagated from the
    h_b (Gaussian) and from the spread of the s_b^2 estimates (2/15 relative variance)."""
    d = ref.d
    sim = Bird(d=d, N=N, L=L, tau=ref.tau, T_F=ref.T_F, r=ref.r, dt=dt, tau_c=ref.tau_c, l=l,
               kernel="maxwell", T0=ref.T, rng=seed)
    hist = VelocityPdf(bins, 4.0, math.sqrt(ref.T))
    n = max(1, int(round(every / dt)))
    t0 = time.process_time()
    sim.advance(int(round(burn / dt)))
    Tg, a2, coll, t_meas = [], [], 0, 0.0
    for _ in range(max(32, int(round(t_run / every)))):
        c = sim.advance(n)
        Tg.append(2 * c.kinetic_integral / (N * d * c.time))
        a2.append(S.sonine_a2(sim.v))
        hist.observe(sim, c)
        coll += c.collisions
        t_meas += c.time
    cpu = time.process_time() - t0
    h = hist.result()
    w = np.diff(hist.edges)
    f = ref.bin_means(hist.edges)
    dev, s2 = h["pdf"] - f, h["stderr"] ** 2
    D = float(np.sum(w * (dev ** 2 - s2)))
    D_se = float(np.sqrt(np.sum(w ** 2 * (4 * dev ** 2 * s2 + 2 * s2 ** 2 + (2 / 15) * s2 ** 2))))
    sT, sa = scalar(Tg), scalar(a2)
    nu = 2 * coll / (N * t_meas)                 # collisions per particle per unit time
    T_nu, a2_nu = maxwell_limit(ref.tau, 2.0 / nu, ref.r, ref.T_F)   # Boltzmann law at that rate
    return {"leg": leg, "N": N, "L": L, "l": l, "dt": dt, "t_run": t_meas, "seed": seed,
            "candidates": N * math.pi * l * l / L ** 2 if l < L / 2 else N - 1,
            "T_g": sT["value"], "T_g_stderr": sT["stderr"], "T_err": sT["value"] - ref.T,
            "a2": sa["value"], "a2_stderr": sa["stderr"], "a2_err": sa["value"] - ref.a2,
            "rate_ratio": nu * ref.tau_c / 2, "T_err_at_rate": sT["value"] - T_nu,
            "a2_err_at_rate": sa["value"] - a2_nu,
            "pdf_D": D, "pdf_D_stderr": D_se, "cpu_s": cpu,
            "particle_steps": N * int(round(burn / dt)) + N * n * len(Tg)}


def _order(x, y, se):
    """Slope of log|y| against log x over the points with |y| > 2 se (nan if < 2 points)."""
    keep = [(a, abs(b)) for a, b, e in zip(x, y, se) if abs(b) > 2 * e]
    if len(keep) < 2:
        return float("nan")
    return float(np.polyfit(np.log([k[0] for k in keep]), np.log([k[1] for k in keep]), 1)[0])


def boltzmann_fits(rows):
    """Rows by leg, and the fitted orders (slopes of log|error|; ``_order``). The finite-K
    legs are also fitted after subtracting the dt bias at dt = 0.005, measured by the l leg's
    all-candidates point (l > L/2, same N and dt): what is left is the bias of K candidates."""
    legs = {leg: [r for r in rows if r["leg"] == leg] for leg in ("path", "l", "N", "density")}
    path = legs["path"]
    full = [r for r in legs["l"] if r["l"] > r["L"] / 2][0]

    def fit(rs, x, y, se, offset=None):
        ys = [r[y] - (offset[y] if offset else 0.0) for r in rs]
        ses = [math.hypot(r[se], offset[se] if offset else 0.0) for r in rs]
        return _order([r[x] for r in rs], ys, ses)

    local = [r for r in legs["l"] if r is not full]
    fits = {
        "path: T_g error vs dt": fit(path, "dt", "T_err", "T_g_stderr"),
        "path: T_g error vs CPU": fit(path, "cpu_s", "T_err", "T_g_stderr"),
        "path: a2 error vs dt": fit(path, "dt", "a2_err", "a2_stderr"),
        "path: pdf L2^2 vs dt": fit(path, "dt", "pdf_D", "pdf_D_stderr"),
        "l leg: T_g error minus the l > L/2 point, vs candidates":
            fit(local, "candidates", "T_err", "T_g_stderr", full),
        "N leg: T_g error minus the l > L/2 point, vs N": fit(legs["N"], "N", "T_err", "T_g_stderr", full),
        "density leg: T_g error vs N": fit(legs["density"], "N", "T_err", "T_g_stderr"),
    }
    return legs, fits


def boltzmann_plot(legs, path):
    """PNG: (a) errors along the limit against CPU time (log-log; a pdf distance within 2
    standard errors of 0 is drawn as its 2-sigma upper bound, a triangle); (b) T_g - T* and
    (c) the pdf distance against the number of candidates N pi l^2/L^2, every leg."""
    fig, (ax, bx, cx) = subplots(1, 3, figsize=(15, 4.4))
    rs = legs["path"]
    cpu = np.array([r["cpu_s"] for r in rs])
    ax.errorbar(cpu, [abs(r["T_err"]) for r in rs], [r["T_g_stderr"] for r in rs], fmt="o-",
                label="|T_g - T*|")
    ax.errorbar(cpu, [abs(r["a2_err"]) for r in rs], [r["a2_stderr"] for r in rs], fmt="s-",
                label="|a2 - a2*|")
    D = np.array([r["pdf_D"] for r in rs])
    se = np.array([r["pdf_D_stderr"] for r in rs])
    ok = D > 2 * se
    ax.plot(cpu[ok], np.sqrt(D[ok]), "D-", label="pdf L2 distance")
    ax.plot(cpu[~ok], np.sqrt(np.maximum(D, 0) + 2 * se)[~ok], "v", color="C2",
            label="pdf L2 distance: 2-sigma upper bound")
    for r, x in zip(rs, cpu):
        ax.annotate(f"dt={r['dt']:g}\nl={r['l']:g}\nN={r['N']}", (x, abs(r["T_err"])), fontsize=6,
                    xytext=(3, 3), textcoords="offset points")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("CPU time of the run (s, process time)")
    ax.set_ylabel("error against the exact Boltzmann law")
    ax.set_title("(dt, l, N) -> (0, 0, inf), L = 10", fontsize=9)
    ax.legend(fontsize=7)
    for leg, mk, text in (("path", "o-", "path"), ("l", "s--", "l -> 0, N = 2000, dt = 0.005"),
                          ("N", "^--", "N -> inf, l = 0.5, L = 10, dt = 0.005"),
                          ("density", "v:", "N -> inf, N/L^2 = 1, l = 1, dt = 0.005")):
        rs = legs[leg]
        K = [r["candidates"] for r in rs]
        bx.errorbar(K, [r["T_err"] for r in rs], [r["T_g_stderr"] for r in rs], fmt=mk, label=text)
        cx.errorbar(K, [r["pdf_D"] for r in rs], [r["pdf_D_stderr"] for r in rs], fmt=mk, label=text)
    for x in (bx, cx):
        x.set_xscale("log")
        x.axhline(0.0, color="k", lw=0.5)
        x.set_xlabel("candidates per initiator N pi l^2 / L^2")
        x.legend(fontsize=7)
    bx.set_ylabel("T_g - T*")
    cx.set_ylabel("L2^2 distance of the velocity pdf (noise subtracted)")
    save(fig, path)


def boltzmann_path(out_dir=None):
    """Errors of T_g, a2 and the velocity pdf against the exact Boltzmann-limit law along
    (dt, l, N) -> (0, 0, inf) and along each leg (BOLTZMANN_POINTS); prints markdown tables
    and fitted orders, writes bird_boltzmann_limit.json and .png next to this script."""
    out_dir = Path(out_dir or Path(__file__).parent)
    ref = stationary_pdf(2, 1.0, 0.5, 0.5)
    print(f"\nBoltzmann limit, maxwell kernel, d = 2, tau = 1, tau_c = 0.5, r = 0.5: "
          f"T* = {ref.T:.6f}, a2* = {ref.a2:.6f} (reference residual {ref.residual:.1e})\n")
    print("| leg | N | L | l | dt | N pi l^2/L^2 | t | T_g - T* | a2 - a2* | rate / (2/tau_c) "
          "| T_g - T*(rate) | L2^2 pdf distance | CPU (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    rows = []
    for i, (leg, N, L, l, dt, t_run) in enumerate(BOLTZMANN_POINTS):
        p = boltzmann_point(ref, leg, N, L, l, dt, t_run, seed=1000 + i)
        rows.append(p)
        print(f"| {leg} | {N} | {L:.4g} | {l:g} | {dt:g} | {p['candidates']:.1f} | {p['t_run']:.4g} | "
              f"{p['T_err']:+.5f} ± {p['T_g_stderr']:.5f} | {p['a2_err']:+.4f} ± {p['a2_stderr']:.4f} | "
              f"{p['rate_ratio']:.4f} | {p['T_err_at_rate']:+.5f} | "
              f"{p['pdf_D']:.2e} ± {p['pdf_D_stderr']:.1e} | {p['cpu_s']:.1f} |", flush=True)
    legs, fits = boltzmann_fits(rows)
    print("\nfitted orders (slope of log|error|, points with |error| > 2 stderr):")
    for k, v in fits.items():
        print(f"  {k}: {v:.2f}")
    total = sum(r["cpu_s"] for r in rows)
    print(f"\ntotal CPU time of the runs: {total:.0f} s")
    meta = {"machine": f"{platform.processor() or platform.machine()}, Python {platform.python_version()}, "
                       f"numpy {np.__version__}", "d": 2, "tau": 1.0, "tau_c": 0.5, "r": 0.5, "T_F": 1.0,
            "kernel": "maxwell", "T_star": ref.T, "a2_star": ref.a2, "cpu": "process time",
            "command": "python3 benchmarks/bird_speed.py --boltzmann-path"}
    (out_dir / "bird_boltzmann_limit.json").write_text(
        json.dumps({"meta": meta, "fits": fits, "points": rows}, indent=1))
    boltzmann_plot(legs, out_dir / "bird_boltzmann_limit.png")
    return rows, fits


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="N up to 1e5 only (throughput)")
    parser.add_argument("--stress", action="store_true", help="only the long stress runs")
    parser.add_argument("--boltzmann", action="store_true", help="only the dt -> 0 error study")
    parser.add_argument("--boltzmann-path", action="store_true",
                        help="only the (dt, l, N) -> (0, 0, inf) study and its legs (writes json, png)")
    args = parser.parse_args()
    if args.boltzmann_path:
        boltzmann_path()
        return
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
