"""Run parameters: typed, frozen, validated sections, and convertible to and from plain dicts.

Every quantity is SI and its unit is in its name (``mu0_Pa_s``, ``period_s``). Each section
checks its own invariants when it is built, so an invalid value is reported with the field's
full dotted name before any computation starts; ``RunParams`` checks the sections against each
other (the drive and the initial state against the chain). The defaults are the paper's case
(docs/physics.md). The drive sections are the drive kinds of ``scallop.drives``.
"""

from __future__ import annotations

from ..core.errors import ParameterError
from ..core.section import TWO_PI
from ..drives import (
    DRIVES,
    TORQUE_DRIVES,
    Drive,
    FourierGait,
    PolygonGait,
    PrescribedDrive,
    SmoothTorqueDrive,
    TorqueDrive,
)
from .fluid import LAWS, N_MAX, Fluid
from .geometry import SHAPES, Geometry
from .initial import ANGLE_MAX_RAD, POSITION_MAX_M, Initial
from .overrides import (
    SECTIONS,
    apply_overrides,
    parse_assignment,
    parse_assignments,
    parse_value,
)
from .run import MAX_PERIODS, RunParams
from .solver import BACKENDS, DYNAMICS, MAX_OUTPUT_ROWS, MAX_STEPS_LIMIT, METHODS, Solver

__all__ = [
    "ANGLE_MAX_RAD", "BACKENDS", "DRIVES", "DYNAMICS", "LAWS", "MAX_OUTPUT_ROWS", "MAX_PERIODS",
    "MAX_STEPS_LIMIT", "METHODS", "N_MAX", "POSITION_MAX_M", "SECTIONS", "SHAPES",
    "TORQUE_DRIVES", "TWO_PI", "Drive", "Fluid", "FourierGait", "Geometry", "Initial",
    "ParameterError", "PolygonGait", "PrescribedDrive", "RunParams", "SmoothTorqueDrive",
    "Solver", "TorqueDrive", "apply_overrides", "parse_assignment", "parse_assignments",
    "parse_value",
]
