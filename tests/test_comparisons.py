"""The comparison scripts of examples/ (compare_*.py) at their --quick size: each writes its
figure, prints its numbers, and the numbers are finite and agree where they must. Seeds are
the scripts' defaults (stated in each docstring), so every run is the same run.

Where two things are not expected to agree (the ring against the biased boxes law bin by
bin, the ring against the mean field, the Bird histogram against the mean-field Gaussian),
only finiteness is asserted, with the reason beside it."""
import importlib.util
import math
import re
from pathlib import Path

import numpy as np

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _run(name, tmp_path, capsys):
    module = _load(name)
    assert module.main(["--quick", "-o", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    figure = tmp_path / f"{name}.png"
    assert figure.is_file() and figure.stat().st_size > 10_000
    assert "±" in printed and not re.search(r"\bnan\b", printed, re.IGNORECASE)
    return module.RESULT, printed


def _finite(*values):
    return all(math.isfinite(float(v)) for v in values)


def test_compare_bird_boltzmann(tmp_path, capsys):
    res, _ = _run("compare_bird_boltzmann", tmp_path, capsys)
    law, mfl = res["law"], res["mf"]
    T, a2 = res["T_bird"], res["a2_bird"]
    assert _finite(T["value"], T["stderr"], a2["value"], a2["stderr"], mfl.T_g, mfl.a2)
    assert T["stderr"] > 0 and a2["stderr"] > 0
    # the Bird process in the Boltzmann limit against the exact law of that equation: the
    # histogram by a chi-square at p > 1e-3 (1e5 independent v_x; the dt and 1/N biases are
    # ~0.1 % of T*, far below the resolution: tests/test_boltzmann.py), T and a2 within
    # 4 block standard errors
    chi2, dof, p = res["chi2_exact"]
    assert p > 1e-3, f"chi2 = {chi2:.1f} on {dof} dof, p = {p:.2e}"
    assert abs(T["value"] - law.T) < 4 * T["stderr"]
    assert abs(a2["value"] - law.a2) < 4 * a2["stderr"]
    # the matching force gives the exact T* by construction (derivation in the docstring),
    # and a Gaussian law (a2 = 0): both to the solver's round-off
    assert abs(mfl.T_g - law.T) < 1e-9
    assert abs(mfl.a2) < 1e-9
    assert law.a2 > 0.02          # the shapes differ: the Boltzmann law is not Gaussian here
    # the histogram against the mean-field Gaussian is expected to disagree (a2* = 0.035),
    # but how strongly depends on the sample size: finiteness only
    assert _finite(*res["chi2_mf"])


def test_compare_ring_boxes(tmp_path, capsys):
    res, _ = _run("compare_ring_boxes", tmp_path, capsys)
    m, f, se = res["m"], res["f"], res["se"]
    assert np.all(np.isfinite(f)) and np.all(np.isfinite(se))
    # every configuration puts N = 300 rods in M = 100 boxes: sum f = 1 and mean 3, exactly
    assert abs(f.sum() - 1.0) < 1e-12 and abs(np.dot(m, f) - 3.0) < 1e-9
    # the biased model's own law at lambda = 3 (boxes/README.md: alpha = 0.1303)
    assert abs(res["alpha_law"] - 0.1303) < 5e-4
    # the finite chain (M = 100) against the mean-field law: O(1/M) in every bin
    k = min(res["f_chain"].size, res["law"].P.size)
    assert np.abs(res["f_chain"][:k] - res["law"].P[:k]).max() < 1.0 / 100
    w = res["fit_window"]
    assert _finite(w.alpha, w.stderr["alpha"], w.chi2, res["alpha_sys"])
    assert w.stderr["alpha"] > 0 and w.dof > 0
    # the paper's c = 0.14 over Fig. 9's window (its claim), within 4 combined errors
    # (statistical and the fit-range systematic), as paper_checks/sec4_fit_ring judges it
    assert abs(w.alpha - 0.14) < 4 * math.hypot(w.stderr["alpha"], res["alpha_sys"])
    # over all m >= 1 the 1/m form does not hold at small m, and the parameter-free law is
    # not expected to follow the ring within its errors: finiteness only
    a = res["fit_all"]
    assert _finite(a.alpha, a.stderr["alpha"], a.chi2, *res["law_chi2"], *res["chain_chi2"])


def test_compare_meanfield_ring(tmp_path, capsys):
    res, _ = _run("compare_meanfield_ring", tmp_path, capsys)
    rows = res["rows"]
    assert [r["tau"] for r in rows] == [0.1, 1.0, 10.0, 100.0]
    for r in rows:
        assert _finite(*(v for v in r.values()))
        assert r["se_ring"] > 0 and r["se_part"] > 0 and r["gamma"] > 0
        # the stationary law of linear g is the Gaussian T_F/(1 + gamma tau), to round-off
        assert abs(r["T_law"] - r["T_exact"]) < 1e-10
        # the particles against the scheme's exact stationary variance (h, N): 4 stderr
        assert abs(r["T_part"] - r["T_scheme"]) < 4 * r["se_part"], r
        # and the scheme's variance is the law's up to the small O(h^2) and T_F/N biases
        assert abs(r["T_scheme"] - r["T_law"]) < 0.02 * r["T_law"]
        # the mean field against the ring: not expected to agree (the mean field ignores the
        # spatial and velocity correlations of colliding rods, docstring), so no assertion on
        # T_law - T_ring or on kappa beyond finiteness (checked above)
