"""The Fokker-Planck solver: positivity and mass to round-off, the exact linear solutions."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granukin.meanfield import FokkerPlanck, Grid, forces

FORCES = [forces.linear(2.0), forces.two_regime(0.05, 0.0, 0.3), forces.two_regime(0.1, 0.5, 0.2)]


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), k=st.integers(0, 2), dt=st.floats(1e-4, 1e3),
       tau=st.floats(0.01, 100.0), steps=st.integers(1, 20))
def test_positivity_and_mass_to_round_off(seed, k, dt, tau, steps):
    rng = np.random.default_rng(seed)
    grid = Grid(6.0, 128)
    p = rng.random(128) * (rng.random(128) < 0.5)  # rough, with empty cells
    p[rng.integers(128)] += 1.0
    p /= p.sum() * grid.delta
    out = FokkerPlanck(grid, FORCES[k], tau, 1.0, dt).advance(p, steps)
    assert np.all(out >= 0.0)
    # round-off of a backward-stable solve: M eps (1 + dt ||L||) per step, with
    # ||L||_1 <= 2 (2 D / Delta + A_max) / Delta, A_max <= v_max / tau + sup |g|
    d = 1.0 / tau
    a_max = grid.v_max / tau + np.abs(FORCES[k](np.linspace(-12, 12, 2001))).max()
    norm = 2 * (2 * d / grid.delta + a_max) / grid.delta
    assert abs(out.sum() * grid.delta - 1.0) < 128 * 2.3e-16 * (1 + dt * norm) * steps


def test_linear_stationary_state_is_the_exact_gaussian_at_the_cells():
    grid = Grid(8.0, 512)
    gamma, tau, T_F = 2.0, 1.0, 1.0
    solver = FokkerPlanck(grid, forces.linear(gamma), tau, T_F, 0.5)
    p = solver.advance(grid.gaussian(T_F), 400)
    exact = grid.gaussian(T_F / (1 + gamma * tau))
    np.testing.assert_allclose(p, exact, rtol=1e-10, atol=1e-300)
    assert abs(grid.moment(p, 2) - T_F / (1 + gamma * tau)) < 1e-12
    assert solver.flux_residual(exact) < 1e-13


def test_linear_transient_variance_first_order_in_time_second_in_v():
    """Var(t) = V + (T_F - V) exp(-2 (1/tau + gamma) t), V = T_F / (1 + gamma tau), exactly,
    for g = -gamma u from the bath's Gaussian. Backward Euler: error ~ dt; cells: ~ Delta^2."""
    gamma, tau, T_F, T = 2.0, 1.0, 1.0, 0.5
    var = T_F / (1 + gamma * tau)
    exact = var + (T_F - var) * math.exp(-2 * (1 / tau + gamma) * T)

    def error(cells, dt):
        grid = Grid(8.0, cells)
        p = FokkerPlanck(grid, forces.linear(gamma), tau, T_F, dt).advance(grid.gaussian(T_F), round(T / dt))
        return grid.moment(p, 2) - exact

    dts = np.array([0.02, 0.01, 0.005])
    e = [error(512, dt) for dt in dts]
    assert abs(np.polyfit(np.log(dts), np.log(e), 1)[0] - 1.0) < 0.05
    e128, e256, e512 = (error(c, 0.005) for c in (128, 256, 512))
    assert abs((e128 - e256) / (e256 - e512) - 4.0) < 0.2


def test_bad_input():
    grid = Grid(4.0, 64)
    with pytest.raises(ValueError, match="dt = 0.0: must be a finite number > 0"):
        FokkerPlanck(grid, forces.linear(1.0), 1.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="cells = 4: must be an integer >= 8"):
        Grid(4.0, 4)
    with pytest.raises(ValueError, match="p: must be 64 non-negative"):
        FokkerPlanck(grid, forces.linear(1.0), 1.0, 1.0, 0.1).advance(-grid.gaussian(1.0), 1)


def test_particles_follow_the_pde_in_time():
    """Two-regime g (tau_c = 0.1, beta' = 0, u_c = 0.3), tau = T_F = 1, both from N(0, 4):
    <v^2>(t) of N = 20000 particles (seed 8, dt = 0.005) at t = 0.1, 0.3, 1 against the PDE
    (1024 cells, dt = 0.0005; its O(dt) error ~1e-4) within 4 standard errors of the particle
    mean (std(v^2) / sqrt(N)) at each time."""
    from granukin.meanfield import particles
    f = forces.two_regime(0.1, 0.0, 0.3)
    grid = Grid(12.0, 1024)
    solver = FokkerPlanck(grid, f, 1.0, 1.0, 0.0005)
    p = grid.gaussian(4.0)
    rng = np.random.default_rng(8)
    v = 2.0 * rng.standard_normal(20000)
    stepper = particles.Stepper(f, 0.005, 1.0, 1.0)
    t = 0.0
    for t_next in (0.1, 0.3, 1.0):
        stepper.advance(v, round((t_next - t) / 0.005), rng)
        p = solver.advance(p, round((t_next - t) / 0.0005))
        t = t_next
        se = np.std(v ** 2) / math.sqrt(v.size)
        assert abs(np.mean(v ** 2) - grid.moment(p, 2)) < 4 * se, (t, np.mean(v ** 2), grid.moment(p, 2), se)
