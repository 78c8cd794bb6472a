"""Work-precision diagram of the ring: error of T_g and of the velocity pdf against run
time as dt shrinks, for this toolkit's scheme (Strang splitting, exact OU bath map) and a
plain variant (Lie splitting, Euler-Maruyama bath step), against a converged reference.

System: N = 1000, L = N, tau = 1, T_F = 1, r = 0.8 (tau_c ~ 1: the bath and the collisions
compete, so splitting errors show). Reference: Strang, dt = 0.01, a long run. The measured
order is the slope of log(error) against log(dt) over the points whose error exceeds three
times its statistical noise.

    python benchmarks/ring_work_precision.py [--quick]

Writes benchmarks/ring_work_precision.png and .json.
"""
from __future__ import annotations

import argparse
import json
import math
import platform
import time
from pathlib import Path

import numpy as np

from granukin import scenes
from granukin.langevin.plotting import save, subplots

HERE = Path(__file__).parent
SCHEMES = {"strang + exact OU (this toolkit)": ("strang", "exact"),
           "lie + Euler-Maruyama (plain)": ("lie", "euler")}


def run(dt, splitting, integrator, duration, seed):
    scene = {"model": "ring", "seed": seed,
             "params": {"N": 1000, "tau": 1.0, "r": 0.8, "dt": dt,
                        "splitting": splitting, "integrator": integrator},
             "time": {"burn_in": 20.0, "duration": duration, "sample_every": max(dt, 0.4)},
             "observe": {"T_g": True, "velocity_pdf": {"bins": 51, "v_max": 5.0, "unit": 1.0}}}
    t0 = time.perf_counter()
    o = scenes.run(scene)["observables"]
    return o, time.perf_counter() - t0


def pdf_l1(a, b):
    """L1 distance of two binned pdfs and its noise floor (expected L1 of pure noise)."""
    w = a["v"][1] - a["v"][0]
    d = np.abs(a["pdf"] - b["pdf"]).sum() * w
    noise = math.sqrt(2 / math.pi) * np.sqrt(a["stderr"] ** 2 + b["stderr"] ** 2).sum() * w
    return d, noise


def order(dts, errs, noise):
    keep = [(d, e) for d, e, n in zip(dts, errs, noise) if e > 3 * n]
    if len(keep) < 2:
        return float("nan")
    x, y = np.log([k[0] for k in keep]), np.log([k[1] for k in keep])
    return float(np.polyfit(x, y, 1)[0])


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    dts = [0.8, 0.4, 0.2, 0.1] if args.quick else [0.8, 0.4, 0.2, 0.1, 0.05, 0.025]
    duration = 1000.0 if args.quick else 4000.0
    ref, t_ref = run(0.01, "strang", "exact", 2.5 * duration, seed=99)
    T_ref, e_ref = ref["T_g"]["value"], ref["T_g"]["stderr"]
    print(f"reference: T_g = {T_ref:.5f} +- {e_ref:.1g} ({t_ref:.0f} s)", flush=True)
    out = {"machine": f"{platform.machine()}, Python {platform.python_version()}, one core",
           "reference": {"dt": 0.01, "T_g": T_ref, "stderr": e_ref}, "schemes": {}}
    for label, (split, integ) in SCHEMES.items():
        rows = []
        for dt in dts:
            o, wall = run(dt, split, integ, duration, seed=int(1000 * dt))
            T, eT = o["T_g"]["value"], o["T_g"]["stderr"]
            l1, noise = pdf_l1(o["velocity_pdf"], ref["velocity_pdf"])
            rows.append({"dt": dt, "wall_s": wall, "T_g": T, "T_err": abs(T - T_ref),
                         "T_noise": math.hypot(eT, e_ref), "pdf_L1": l1, "pdf_noise": noise})
            print(f"{label:>34} dt={dt:<6} {wall:6.1f}s  T_g={T:.5f} |dT|={abs(T - T_ref):.2g} "
                  f"(noise {math.hypot(eT, e_ref):.1g})  L1={l1:.3g} (noise {noise:.2g})", flush=True)
        orders = {"T_g": order(dts, [r["T_err"] for r in rows], [r["T_noise"] for r in rows]),
                  "pdf": order(dts, [r["pdf_L1"] for r in rows], [r["pdf_noise"] for r in rows])}
        print(f"{label:>34} measured order: T_g {orders['T_g']:.2f}, pdf {orders['pdf']:.2f}")
        out["schemes"][label] = {"rows": rows, "order": orders}
    (HERE / "ring_work_precision.json").write_text(json.dumps(out, indent=1))
    _plot(out, HERE / "ring_work_precision.png")


def _plot(out, path):
    fig, axes = subplots(1, 2, figsize=(10, 4))
    for label, s in out["schemes"].items():
        rows = s["rows"]
        wall = [r["wall_s"] for r in rows]
        for ax, err, noise, name in ((axes[0], "T_err", "T_noise", "T_g"), (axes[1], "pdf_L1", "pdf_noise", "pdf")):
            line, = ax.plot(wall, [r[err] for r in rows], "o-", label=f"{label} (order {s['order'][name]:.2f})")
            ax.plot(wall, [r[noise] for r in rows], ":", color=line.get_color(), lw=1)
            for r in rows:
                ax.annotate(f"dt={r['dt']}", (r["wall_s"], r[err]), fontsize=6)
    axes[0].set_ylabel("|T_g - T_g(ref)|")
    axes[1].set_ylabel("L1 distance of the velocity pdf")
    for ax in axes:
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("run time (s)")
        ax.legend(fontsize=7)
    fig.suptitle("Ring work-precision (N = 1000, tau = 1, r = 0.8); dotted: statistical noise", fontsize=9)
    save(fig, path)


if __name__ == "__main__":
    main()
