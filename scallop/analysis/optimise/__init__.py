"""Gradient-based optimisation: one multi-start SLSQP driver (``driver``) and its problems,
the stroke of the torque-driven scallop (``stroke``) and the imposed Fourier gait of an
overdamped chain (``gait``); the names and defaults the command line, the workflow and the
config schema share (``defaults``).

Importing this package imports neither JAX nor a problem: ``from
scallop.analysis.optimise.stroke import StrokeProblem`` (or ``.gait``) for those.
"""

from . import defaults
from .driver import (
    Evaluation,
    Iteration,
    Optimum,
    Problem,
    Scaling,
    Start,
    kkt_residual,
    optimise,
)

__all__ = ["defaults", "Evaluation", "Iteration", "Optimum", "Problem", "Scaling", "Start",
           "kkt_residual", "optimise"]
