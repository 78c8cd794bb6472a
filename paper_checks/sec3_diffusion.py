"""Conclusions: "no anomalous diffusion has been observed" in the Bird process of section
III. Measured: the exponent of the mean square displacement at long lags, MSD ~ t^nu, in
the clustered regime of Fig. 16 (d = 1, tau = 100, r = 0.7, tau_c = 0.5, l = 0.4, N/L = 1,
dt = 0.01); nu = 1 is normal diffusion.

The displacement is taken relative to the centre of mass (collisions conserve momentum, so
the centre of mass moves with the bath alone, with memory tau = 100; its share would bend
a tagged particle's MSD). The velocity memory of the clustered gas is long (the vacf has a
slow part of tens of time units, paper_checks.sec3_vacf), so the MSD is ballistic (nu = 2)
at short lags and reaches nu = 1 only beyond t ~ 200: nu is fitted on ln MSD against ln t
over lags [T/30, T/10] of a run of T time units. stderr: the scatter of nu over 16 groups of
particles; systematic: half the difference of nu over the lower and upper halves (in ln t)
of the window (the group stderr ignores the particles' common motion in clusters; the
systematic carries the window's scatter). Claim row: nu = 1 within 4 x (stderr (+)
systematic), decided only where that tolerance is below 0.25 (half the distance from 1 to
single-file diffusion's 1/2): at the quick size nu = 0.83 +- 0.01 with a half-window
systematic of 0.11 is not judged. Side rows: nu over
earlier windows (the ballistic-to-diffusive crossover) and D = MSD / (2 t) at the window.

Sizes: quick N = 500, all particles, burn-in 200, 6000 time units sampled every 0.5;
full N = 4000 (Fig. 16), 1000 particles, burn-in 500, 40000 time units. Seed: rng = 16.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from granukin.langevin import Bird
from granukin.langevin.observables import msd_curve
from granukin.langevin.plotting import save, subplots
from granukin.langevin.stats import mean_stderr

from . import Check, Row, judge

TITLE = "No anomalous diffusion: MSD exponent at long lags, Bird 1D clustered (tau = 100, r = 0.7)"
SIZES = {"quick": dict(N=500, particles=500, burn_in=200.0, duration=6000.0),
         "full": dict(N=4000, particles=1000, burn_in=500.0, duration=40000.0)}
EVERY = 0.5
GROUPS = 16
SEED = 16
#: the row decides only where its tolerance is below half the distance from 1 to the
#: single-file exponent 1/2
RESOLUTION = 0.25


@lru_cache(maxsize=None)
def trajectories(size):
    """Positions relative to the centre of mass and velocities of the recorded particles at
    every sample: ``(x, v)``, each (samples, particles)."""
    s = SIZES[size]
    sim = Bird(d=1, N=s["N"], L=float(s["N"]), tau=100.0, T_F=1.0, r=0.7, dt=0.01, tau_c=0.5, l=0.4, rng=SEED)
    steps = int(round(EVERY / sim.dt))
    sim.advance(int(round(s["burn_in"] / sim.dt)))
    idx = np.linspace(0, s["N"] - 1, s["particles"]).round().astype(int)
    n = int(round(s["duration"] / EVERY))
    xs = np.empty((n, idx.size))
    vs = np.empty((n, idx.size))
    for k in range(n):
        sim.advance(steps)
        x = sim.x.reshape(-1)
        xs[k] = x[idx] - x.mean()
        vs[k] = sim.v.reshape(-1)[idx]
    return xs, vs


def exponent(t, msd, lo, hi):
    sel = (t >= lo) & (t <= hi)
    return float(np.polyfit(np.log(t[sel]), np.log(msd[sel]), 1)[0])


def run(size, out):
    s = SIZES[size]
    check = Check("sec3_diffusion", TITLE, size)
    x, _ = trajectories(size)
    T = s["duration"]
    lo, hi = T / 30, T / 10
    max_lag = int(round(hi / EVERY)) + 1
    t = np.arange(max_lag) * EVERY
    groups = np.array_split(np.arange(x.shape[1]), GROUPS)
    per = np.array([msd_curve(x[:, g], max_lag) / g.size for g in groups])
    msd = per.mean(axis=0)
    nu = exponent(t, msd, lo, hi)
    se = float(mean_stderr([exponent(t, m, lo, hi) for m in per]))
    mid = math.sqrt(lo * hi)
    sys = abs(exponent(t, msd, lo, mid) - exponent(t, msd, mid, hi)) / 2
    for a, b in ((1.0, 4.0), (4.0, 16.0), (16.0, 64.0), (64.0, lo)):
        check.rows.append(Row(f"nu over t in [{a:g}, {b:g}]", exponent(t, msd, a, b),
                              float(mean_stderr([exponent(t, m, a, b) for m in per])), None, None,
                              "listing: the crossover from ballistic (2)", claim=False))
    tol = 4 * math.hypot(se, sys)
    why = None if tol < RESOLUTION else (f"tolerance {tol:.2g} not below {RESOLUTION:g}: this size cannot tell "
                                         "normal from anomalous diffusion")
    check.rows.append(judge(f"nu over t in [{lo:g}, {hi:g}]", nu, se, 1.0, systematic=sys,
                            systematic_is="half-window systematic", why_not=why,
                            note="MSD ~ t^nu, nu = 1: no anomalous diffusion"))
    D = msd[-1] / (2 * t[-1])
    check.rows.append(Row(f"D = MSD/(2t) at t = {t[-1]:g}", D, float(mean_stderr(per[:, -1] / (2 * t[-1]))),
                          None, None, "listing (relative to the centre of mass)", claim=False))
    check.figure = _plot(t, msd, nu, lo, hi, out / "sec3_diffusion.png")
    return check


def _plot(t, msd, nu, lo, hi, path):
    fig, (a1, a2) = subplots(1, 2, figsize=(10, 3.8))
    a1.loglog(t[1:], msd[1:], "-", label="MSD")
    a1.loglog(t[1:], msd[-1] * (t[1:] / t[-1]), ":", label="slope 1")
    a1.axvspan(lo, hi, alpha=0.15)
    a1.set_xlabel("t")
    a1.set_ylabel("<(x(t) - x(0))^2>, relative to the centre of mass")
    a1.legend(fontsize=7)
    k = np.unique(np.geomspace(2, t.size - 1, 40).astype(int))
    local = np.log(msd[k[1:]] / msd[k[:-1]]) / np.log(t[k[1:]] / t[k[:-1]])
    a2.semilogx(np.sqrt(t[k[1:]] * t[k[:-1]]), local, "o-", ms=3)
    a2.axhline(1.0, ls=":", c="k")
    a2.axvspan(lo, hi, alpha=0.15)
    a2.set_xlabel("t")
    a2.set_ylabel("local exponent d ln MSD / d ln t")
    a2.set_title(f"Bird 1D, tau = 100, r = 0.7: nu = {nu:.3f} in the band", fontsize=9)
    return save(fig, path)
