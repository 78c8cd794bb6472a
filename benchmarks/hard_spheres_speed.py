"""Throughput of the event-driven hard disks and spheres (langevin.hard_spheres):
collisions per second per core against N, in 2D and 3D at packing fractions 0.01, 0.1, 0.3.

Two settings at each point, both at r = 1 (no collapse, the state stationary):

- ``events``: no bath, dt = 10 collision times (about 10 collisions per particle a step),
  so the per-step re-prediction of every particle is a small part: the cost of the event
  loop itself (collisions, cell crossings, stale events, heap);
- ``bath``: the Langevin bath with tau = 1 at dt = 0.5 collision times: every step
  re-predicts every particle, the regime of a driven run.

    python benchmarks/hard_spheres_speed.py [--quick]

Prints a table (CPU time, medians of repeats) and writes benchmarks/hard_spheres_speed.json.
"""
from __future__ import annotations

import argparse
import json
import math
import platform
from pathlib import Path

from _timing import median_time

from granukin.langevin.hard_spheres import HardSpheres, enskog_frequency


def side(d, N, phi):
    return (N * math.pi ** (d / 2) / math.gamma(d / 2 + 1) * 0.5 ** d / phi) ** (1.0 / d)


def point(d, N, phi, setting, collisions, repeats):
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
            "collisions_per_s": coll[0] / t, "us_per_collision": 1e6 * t / coll[0],
            "particle_steps_per_s": N * n / t}


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="N up to 1e5, fewer collisions a point")
    args = ap.parse_args(argv)
    sizes = [1000, 10_000, 100_000] if args.quick else [1000, 10_000, 100_000, 1_000_000]
    collisions = 2e5 if args.quick else 2e6
    repeats = 3
    HardSpheres(d=2, N=10, L=10.0, sigma=1.0, r=1.0, dt=1.0, rng=1).advance(1)    # compile
    HardSpheres(d=3, N=10, L=10.0, sigma=1.0, r=1.0, dt=1.0, rng=1).advance(1)
    rows = []
    print(f"{'d':>2} {'phi':>5} {'N':>8} {'setting':>7} {'coll/s':>9} {'us/coll':>8} "
          f"{'cross/coll':>10} {'p-steps/s':>10}")
    for d in (2, 3):
        for phi in (0.01, 0.1, 0.3):
            for N in sizes:
                for setting in ("events", "bath"):
                    row = point(d, N, phi, setting, collisions, repeats)
                    rows.append(row)
                    print(f"{d:>2} {phi:>5} {N:>8} {setting:>7} {row['collisions_per_s']:9.3g} "
                          f"{row['us_per_collision']:8.3g} {row['crossings'] / row['collisions']:10.3g} "
                          f"{row['particle_steps_per_s']:10.3g}", flush=True)
    out = Path(__file__).with_name("hard_spheres_speed.json")
    out.write_text(json.dumps({"machine": platform.processor() or platform.machine(),
                               "python": platform.python_version(), "quick": args.quick,
                               "rows": rows}, indent=1))
    print("wrote", out)


if __name__ == "__main__":
    main()
