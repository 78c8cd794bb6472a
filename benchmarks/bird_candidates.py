"""The Bird paper and maxwell kernels against the floor of their draws (issue 23).

    OMP_NUM_THREADS=1 python benchmarks/bird_candidates.py --against DIR [--pairs 5]

DIR: a checkout to run side by side (``git archive REV | tar -x -C DIR``). Each point runs
in its own process, this tree then DIR, ``--pairs`` times; the state after the warm-up must
be the same bits in both (SHA-256 of x and v), else the point says so. Points: 2D N = 1e5,
tau = 100, r = 0.7, tau_c = 0.5, l = 0.5 (the issue's; the gas clusters) at dt = 0.01 and
0.1, 3D maxwell (l = 0.8) and 1D paper (l = 0.4), dt = 0.05; warm-up 2 time units.

The floor is the time of the step's draws alone, drawn in a numba loop from the same
Generator: N d normals (bath), N uniforms (initiators) and, per initiator with candidates,
its partner's draws (paper: two uniforms a rejection try; maxwell: one uniform) and the
collision direction's d normals (d > 1). The number of initiators with candidates and the
mean rejection tries (G k / sum_j |g_ij|) are those expected in the measured state.
Writes benchmarks/bird_candidates.json.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from _timing import median_time, rng_floor

POINTS = [(2, 10 ** 5, 0.01, "paper"), (2, 10 ** 5, 0.1, "paper"), (3, 10 ** 5, 0.05, "maxwell"),
          (1, 10 ** 5, 0.05, "paper")]
RANGE = {1: 0.4, 2: 0.5, 3: 0.8}


def _expected(sim, K):
    """Per step: initiators with candidates, and the paper rule's mean rejection tries."""
    N, d = sim.x.shape
    cell_of, order = np.empty(N, np.int64), np.empty(N, np.int64)
    start, cand = np.empty(sim.nc ** d + 1, np.int64), np.empty(N, np.int64)
    K.build_cells(sim.x, sim.L, sim.nc, cell_of, start, order)
    with_cand, tries = 0, []
    for i in range(N):
        k = K.candidates(i, sim.x, sim.L, sim.l, sim.nc, cell_of, start, order, cand)
        if k:
            with_cand += 1
            g = np.linalg.norm(sim.v[i] - sim.v[cand[:k]], axis=1)
            tries.append(g.max() * k / g.sum() if g.sum() > 0 else 1.0)
    return sim.p * with_cand, float(np.mean(tries)) if tries else 0.0


def point(d, N, dt, kernel, repeats):
    """One point in this process: particle-steps per CPU second (median), the state's hash
    after the warm-up, and the floor of its draws."""
    from granukin.langevin import _bird_kernels as K
    from granukin.langevin import bird
    serial = {"scheme": "serial"} if "scheme" in bird.PARAMS else {}    # the serial kernel, in either tree
    sim = bird.Bird(d=d, N=N, L=N ** (1 / d), tau=100.0, T_F=1.0, r=0.7, dt=dt, tau_c=0.5, l=RANGE[d],
                    kernel=kernel, rng=1, **serial)
    sim.advance(int(round(2.0 / dt)))
    sha = hashlib.sha256(sim.x.tobytes() + sim.v.tobytes()).hexdigest()[:16]
    steps = max(5, int(round(0.5 / dt)))
    t_step = median_time(lambda: sim.advance(steps), repeats) / steps
    m, tries = _expected(sim, K)
    normals = N * d + (int(round(m)) * d if d > 1 else 0)
    uniforms = N + int(round(m * (2 * tries if kernel == "paper" else 1)))
    rng = np.random.default_rng(2)
    t_floor = median_time(lambda: rng_floor(steps, normals, uniforms, rng), repeats, warmup=1) / steps
    return {"rate": N / t_step, "sha": sha, "initiators": m, "tries": tries, "floor_rate": N / t_floor,
            "over_floor": t_step / t_floor}


def _child(root, args):
    env = dict(os.environ, PYTHONPATH=str(root), OMP_NUM_THREADS="1")
    out = subprocess.run([sys.executable, __file__, "--point", *map(str, args)], env=env, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out.splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--against", help="a checkout to run side by side")
    ap.add_argument("--pairs", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--point", nargs=5, help=argparse.SUPPRESS)
    ap.add_argument("--out", default=str(Path(__file__).with_name("bird_candidates.json")))
    args = ap.parse_args()
    if args.point:
        d, N, dt, kernel, repeats = args.point
        print(json.dumps(point(int(d), int(N), float(dt), kernel, int(repeats))))
        return
    here = Path(__file__).resolve().parent.parent
    rows = []
    print("| d | kernel | dt | initiators with candidates / step | tries | after: particle-steps/s | "
          "after / floor (time) | before | after / before | same state |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for d, N, dt, kernel in POINTS:
        runs = {"after": [], "before": []}
        for _ in range(args.pairs):
            runs["after"].append(_child(here, (d, N, dt, kernel, args.repeats)))
            if args.against:
                runs["before"].append(_child(Path(args.against), (d, N, dt, kernel, args.repeats)))
        a = runs["after"]
        rate = float(np.median([r["rate"] for r in a]))
        over = float(np.median([r["over_floor"] for r in a]))
        row = {"d": d, "N": N, "dt": dt, "kernel": kernel, "runs": runs, "rate": rate, "over_floor": over}
        before = "-"
        ratio = "-"
        same = "-"
        if args.against:
            b = runs["before"]
            row["before_rate"] = float(np.median([r["rate"] for r in b]))
            row["ratios"] = [x["rate"] / y["rate"] for x, y in zip(a, b)]
            before, ratio = f"{row['before_rate']:.3g}", f"{np.median(row['ratios']):.2f}"
            same = str(all(x["sha"] == b[0]["sha"] for x in a + b))
        print(f"| {d} | {kernel} | {dt:g} | {a[0]['initiators']:.0f} | {a[0]['tries']:.2f} | {rate:.3g} | "
              f"{over:.2f} | {before} | {ratio} | {same} |", flush=True)
        rows.append(row)
    meta = {"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "against": args.against,
            "load": os.getloadavg(), "rows": rows}
    Path(args.out).write_text(json.dumps(meta, indent=1))


if __name__ == "__main__":
    main()
