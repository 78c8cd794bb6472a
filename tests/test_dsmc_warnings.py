"""The hard-sphere DSMC says where its measured error exceeds 1 % (issue 23): the cell error
~0.154 (l/lambda)^0.885 / ppc^0.88 and steps beyond dt nu = 0.1 (benchmarks/bird_dsmc_error.py)."""
import math

import pytest

from granukin import scenes
from granukin.langevin import Bird
from granukin.langevin.bird import DSMC_CELL_ERROR, dsmc_warnings


def test_the_cell_error_formula_at_a_measured_point():
    """ppc = 1.01, l/lambda = 1 (measured: 15.9 +- 0.6 % low): the warning says 15 %."""
    N = 4000
    L = math.sqrt(N)
    side = L / math.floor(L)                           # 63 cells per side
    sigma = 1.0 / (2 * side)                           # sigma_T = 2 sigma: l/lambda = n sigma_T l = 1
    (cell,) = dsmc_warnings(2, N, L, 1.0, sigma, 0.001, 1.0)
    A, P, Q = DSMC_CELL_ERROR
    assert f"about {100 * A / (N / 63 ** 2) ** Q:.2g} % low" in cell and "15 %" in cell


@pytest.mark.parametrize("dt,warned", [(0.5, False), (0.6, True), (5.0, True)])
def test_a_long_step_is_said(dt, warned):
    """n = 1, sigma = 0.05: nu = n sigma_T sqrt(pi T) = 0.1 sqrt(pi) = 0.177 at T = 1, so
    dt nu = 0.089 passes, 0.106 and 0.89 are said."""
    out = dsmc_warnings(2, 10_000, 100.0, 2.0, 0.05, dt, 1.0)
    assert any("dt nu" in w for w in out) == warned


def test_a_fine_run_has_no_warning_and_a_scene_reports_them():
    sim = Bird(d=2, N=40_000, L=200.0, tau=1.0, r=0.7, dt=0.01, l=5.0, kernel="hard_sphere", sigma=0.01, rng=1)
    assert sim.warnings == []
    result = scenes.run({"model": "bird", "seed": 1,
                         "params": {"d": 2, "N": 400, "L": 20.0, "tau": 1.0, "r": 0.7, "dt": 0.5, "l": 1.0,
                                    "kernel": "hard_sphere", "sigma": 0.5},
                         "time": {"duration": 2.0}, "observe": {"T_g": True}})
    assert any("particles per cell" in w for w in result["warnings"])
    assert any("dt nu" in w for w in result["warnings"])
