"""Throughput of the event-driven hard disks and spheres (langevin.hard_spheres):
collisions per second per core against N, in 2D and 3D at packing fractions 0.01, 0.1, 0.3.

Two settings at each point, both at r = 1 (no collapse, the state stationary):

- ``events``: no bath, dt = 10 collision times (about 10 collisions per particle a step),
  so the per-step re-prediction of every particle is a small part: the cost of the event
  loop itself (collisions, cell crossings, stale events, queue);
- ``bath``: the Langevin bath with tau = 1 at dt = 0.5 collision times: every step
  re-predicts every particle, the regime of a driven run.

``--d 1`` measures the ring's event loop instead (:func:`ring_point`); ``--latency`` the
cost of one prediction with the particles taken in memory order and in random order
(:func:`latency`).

Each point runs in its own process (CPU time, the median of 3 calls of ``advance`` after a
burn-in of about 6 collisions per particle). With ``--against DIR`` each point is run
alternately with this checkout and with the checkout in DIR (another commit, e.g.
``git archive COMMIT | tar -x -C DIR``), side by side in the same conditions.

    python benchmarks/hard_spheres_speed.py [--quick] [--against DIR] [--d 2 3] [--N ...]

Prints a table and writes benchmarks/hard_spheres_speed.json.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def side(d, N, phi):
    return (N * math.pi ** (d / 2) / math.gamma(d / 2 + 1) * 0.5 ** d / phi) ** (1.0 / d)


def ring_point(N, collisions, repeats):
    """The ring's event loop alone (1D, no bath, r = 1, density 1, dt = 10: about 6
    collisions per rod a step), for the cost of a collision without cells."""
    from _timing import median_time

    from granukin.langevin import Ring
    sim = Ring(N=N, r=1.0, thermostat="none", T0=1.0, dt=10.0, rng=1)
    per_step = sim.advance(1).collisions
    n = max(1, int(round(collisions / per_step)))
    done = []
    t = median_time(lambda: done.append(sim.advance(n).collisions), repeats)
    coll = sorted(done)[len(done) // 2]
    return {"d": 1, "N": N, "phi": None, "setting": "events", "dt": sim.dt, "steps": n, "collisions": coll,
            "crossings": 0, "cpu_s": t, "collisions_per_s": coll / t, "ns_per_collision": 1e9 * t / coll,
            "particle_steps_per_s": N * n / t}


def point(d, N, phi, setting, collisions, repeats):
    """One point, in this process: the row of the json (d = 1: the ring)."""
    if d == 1:
        return ring_point(N, collisions, repeats)
    from _timing import median_time

    from granukin.langevin.hard_spheres import HardSpheres, enskog_frequency
    L = side(d, N, phi)
    omega = enskog_frequency(d, N, L, 1.0, 1.0)               # per particle, T = 1
    if setting == "events":
        kw = dict(thermostat="none", T0=1.0, dt=10.0 / omega)
    else:
        kw = dict(thermostat="langevin", tau=1.0, dt=0.5 / omega)
    sim = HardSpheres(d=d, N=N, L=L, sigma=1.0, r=1.0, rng=1, **kw)
    per_step = 0.5 * N * omega * sim.dt                      # collisions a step
    sim.advance(max(1, int(round(3 * N / per_step))))        # melt the start: ~6 per particle
    n = max(1, int(round(collisions / per_step)))
    done = []

    def run():
        c0 = sim.crossings
        c = sim.advance(n)
        done.append((c.collisions, sim.crossings - c0))
    t = median_time(run, repeats)
    coll = sorted(done)[len(done) // 2]
    return {"d": d, "N": N, "phi": phi, "setting": setting, "dt": sim.dt, "steps": n, "cells": sim.nc ** d,
            "collisions": coll[0], "crossings": coll[1], "cpu_s": t,
            "collisions_per_s": coll[0] / t, "ns_per_collision": 1e9 * t / coll[0],
            "particle_steps_per_s": N * n / t}


def latency(d, phi, sizes):
    """Where the growth in N comes from: the CPU time of one prediction (the 3^d cells'
    pair tests and the crossing times) on the kernel's records, the particles taken in
    memory order and in a random order (as the events come), after a 2-step burn-in."""
    import time

    import numpy as np
    from numba import njit

    from granukin.langevin import _hard_sphere_kernels as K
    from granukin.langevin.hard_spheres import HardSpheres, enskog_frequency

    @njit
    def sweep(order, F, I, head, h, L, lc, nc):
        s = 0.0
        for i in order:
            s += K.predict(i, 0.0, h, F, I, F.shape[1] // 2 - 1, L, lc, nc, 1.0, head, -1, 0)
        return s

    rows = []
    for N in sizes:
        L = side(d, N, phi)
        sim = HardSpheres(d=d, N=N, L=L, sigma=1.0, r=1.0, rng=1, thermostat="none", T0=1.0,
                          dt=1.0 / enskog_frequency(d, N, L, 1.0, 1.0))
        sim.advance(2)
        F, I, _, _, head, _ = K.records(sim.x, sim.v, sim.last, sim._ucell, sim.nc)
        row = {"d": d, "phi": phi, "N": N}
        for name, order in (("memory_order", np.arange(N)), ("random_order", np.random.default_rng(0).permutation(N))):
            order = np.tile(order, max(1, 2_000_000 // N))
            sweep(order[:10], F, I, head, sim.dt, L, sim.lc, sim.nc)
            t0 = time.process_time()
            sweep(order, F, I, head, sim.dt, L, sim.lc, sim.nc)
            row[name + "_ns"] = 1e9 * (time.process_time() - t0) / order.size
        print(json.dumps(row), flush=True)
        rows.append(row)
    return rows


def in_process(root, args):
    """Run :func:`point` in a fresh process importing granukin from ``root``."""
    env = dict(os.environ, PYTHONPATH=str(root))
    out = subprocess.run([sys.executable, __file__, "--point", *map(str, args)], env=env,
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="N up to 1e5, 2e5 collisions a point")
    ap.add_argument("--against", type=Path, help="a checkout to run side by side")
    ap.add_argument("--d", type=int, nargs="+", default=[2, 3], help="1: the ring's event loop")
    ap.add_argument("--N", type=int, nargs="+", help="sizes (default 1e3 .. 1e5, and 1e6 in 2D)")
    ap.add_argument("--phi", type=float, nargs="+", default=[0.01, 0.1, 0.3])
    ap.add_argument("--settings", nargs="+", default=["events", "bath"])
    ap.add_argument("--out", type=Path, default=Path(__file__).with_name("hard_spheres_speed.json"))
    ap.add_argument("--latency", action="store_true",
                    help="time one prediction in memory and in random order (--d, --phi, --N)")
    ap.add_argument("--point", nargs=6, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.latency:
        rows = [r for d in args.d for phi in args.phi
                for r in latency(d, phi, args.N or [1000, 10_000, 100_000, 1_000_000])]
        args.out.write_text(json.dumps({"machine": platform.processor() or platform.machine(),
                                        "load_average": os.getloadavg(), "latency": rows}, indent=1))
        return
    if args.point:
        d, N, phi, setting, coll, rep = args.point
        print(json.dumps(point(int(d), int(N), float(phi), setting, float(coll), int(rep))))
        return
    collisions = 2e5 if args.quick else 1e6
    rows = []
    print(f"{'d':>2} {'phi':>5} {'N':>8} {'setting':>7} {'coll/s':>9} {'ns/coll':>8} {'cross/coll':>10}"
          + (f" {'before':>8} {'speed-up':>8}" if args.against else ""))
    for d in args.d:
        sizes = args.N or ([1000, 10_000, 100_000] + ([1_000_000] if d == 2 and not args.quick else []))
        for phi in (args.phi if d > 1 else [0.0]):
            for N in sizes:
                for setting in args.settings:
                    spec = (d, N, phi, setting, collisions, 3)
                    row = in_process(ROOT, spec)
                    if args.against:
                        row["before"] = in_process(args.against.resolve(), spec)
                    rows.append(row)
                    line = (f"{d:>2} {phi:>5} {N:>8} {setting:>7} {row['collisions_per_s']:9.3g} "
                            f"{row['ns_per_collision']:8.0f} {row['crossings'] / row['collisions']:10.3g}")
                    if args.against:
                        b = row["before"]["ns_per_collision"]
                        line += f" {b:8.0f} {b / row['ns_per_collision']:8.2f}"
                    print(line, flush=True)
                    args.out.write_text(json.dumps(
                        {"machine": platform.processor() or platform.machine(), "python": platform.python_version(),
                         "load_average": os.getloadavg(), "quick": args.quick,
                         "collisions_a_point": collisions, "against": str(args.against) if args.against else None,
                         "rows": rows}, indent=1))
    print("wrote", args.out)


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    if not os.environ.get("PYTHONPATH"):
        sys.path.insert(0, str(ROOT))           # granukin from this checkout (--latency)
    main()
