"""The mean-field model of driven granular gases (paper section V).

N velocities dv_i = -v_i/tau dt + (1/N) sum_j g(v_i - v_j) dt + sqrt(2 T_F/tau) dW_i with an
antisymmetric, dissipative collision force g (:mod:`granukin.meanfield.forces`), solved three ways:
as particles (:mod:`granukin.meanfield.particles`), by its nonlinear Fokker-Planck equation in time
(:mod:`granukin.meanfield.fokker_planck`) and by its self-consistent stationary law
(:mod:`granukin.meanfield.stationary`). See README.md in this folder.
"""
from .fokker_planck import FokkerPlanck, Grid, effective_force
from .forces import Force, Pieces, from_expression, from_function, linear, make, two_regime
from .model import Particles, solve_law
from .particles import (
                        STRONG_ORDER,
                        WEAK_ORDER,
                        Stepper,
                        coarsen,
                        direct_force,
                        force_method,
                        linear_stationary_variance,
                        mean_field_force,
                        power_split,
                        simulate,
)
from .stationary import NotConverged, Stationary, potential, solve, tail_fits

__all__ = ["FokkerPlanck", "Force", "Grid", "NotConverged", "Particles", "Pieces", "STRONG_ORDER", "Stationary",
           "Stepper", "WEAK_ORDER", "coarsen", "direct_force", "effective_force", "force_method",
           "from_expression", "from_function", "linear", "linear_stationary_variance", "make", "mean_field_force",
           "potential", "power_split", "simulate", "solve", "solve_law", "tail_fits", "two_regime"]
