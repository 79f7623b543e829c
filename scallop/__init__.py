"""scallop: a two-link microscallop swimming in a shear-thinning (Carreau) fluid."""

from . import _jax  # noqa: F401  (float64 before any array is made)
from .params import (
    Fluid, Geometry, Initial, ParameterError, PrescribedDrive, RunParams, Solver, TorqueDrive,
)
from .simulation import SimulationError, Trajectory, simulate

__version__ = "0.1.0"

__all__ = [
    "Fluid", "Geometry", "Initial", "ParameterError", "PrescribedDrive", "RunParams",
    "SimulationError", "Solver", "TorqueDrive", "Trajectory", "simulate", "__version__",
]
