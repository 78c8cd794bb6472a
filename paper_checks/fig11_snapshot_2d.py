"""Fig. 11: a snapshot of the clustered 2D Bird process (N = 5000, tau_c = 0.5, l = 0.63,
tau = 100, r = 0.01)."""
from __future__ import annotations

from granukin import scenes
from granukin.langevin.plotting import plot_snapshot

from . import Check, Row
from .fig12_correlation_1d import bird_scene

TITLE = "Snapshot of the clustered Bird process in 2D (Fig. 11)"


def run(size, out):
    N, burn_in, duration = (1000, 100.0, 20.0) if size == "quick" else (5000, 500.0, 200.0)
    res = scenes.run(bird_scene(2, N, 100.0, 0.01, 0.5, 0.63, burn_in, duration, 50,
                                {"snapshot": {"at": 1.0}, "entropy": {}}))["observables"]
    check = Check("fig11_snapshot_2d", TITLE, size)
    e = res["entropy"]
    check.rows.append(Row(f"H_M/H_M* (M={e['M']})", e["value"], e["stderr"], "< 1 (clusters)",
                          e["value"] < 1 - 4 * e["stderr"], "below 1 by 4 se"))
    L = N ** 0.5
    check.figure = plot_snapshot(res["snapshot"]["positions"], L, out / "fig11_snapshot_2d.png",
                                 title=f"Bird 2D, N={N}, tau=100, r=0.01, t={res['snapshot']['t']:.0f} [{size}]")
    check.notes = "the paper shows the picture only; H_M/H_M* measures the fraction of occupied boxes"
    return check
