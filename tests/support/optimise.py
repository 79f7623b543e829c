"""Checks shared by the stroke optimiser's tests (square and smooth waveforms)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from scallop.analysis.optimise import Scaling
from scallop.analysis.optimise.stroke import StrokeProblem


def assert_derivatives_match_differences(problem: StrokeProblem, u0, h: float = 1e-4) -> None:
    """The evaluation's objective gradient and constraint Jacobian (by the driver's unit
    variables), each against central differences of the evaluations with step ``h``."""
    u0 = np.asarray(u0, float)
    scaling = Scaling.of(problem)
    ev = problem.evaluate(scaling.from_scaled(u0))
    jacobian, gradient = (scaling.gradient(g) for g in (ev.constraint_jacobian,
                                                        ev.objective_gradient))
    for i in range(u0.size):
        step = np.eye(u0.size)[i] * h
        up, down = (problem.evaluate(scaling.from_scaled(u0 + s)) for s in (step, -step))
        fd = (up.constraints - down.constraints) / (2 * h)
        np.testing.assert_allclose(jacobian[:, i], fd, rtol=1e-4, atol=1e-7)
        assert gradient[i] == pytest.approx(
            (up.objective - down.objective) / (2 * h), rel=1e-4)


def best_feasible_on_grid(problem: StrokeProblem, points_per_axis: int) -> float:
    """The largest objective over the feasible points of a brute-force grid of
    ``points_per_axis`` values per variable over the unit box (the problem's bounds); -inf if
    none is feasible. Points where the links collide are infeasible."""
    from scallop.core.errors import SimulationError

    best = -np.inf
    scaling = Scaling.of(problem)
    axes = [np.linspace(0.0, 1.0, points_per_axis)] * len(problem.variables)
    for u in itertools.product(*axes):
        try:
            ev = problem.evaluate(scaling.from_scaled(u))
        except SimulationError:  # the links collide: infeasible
            continue
        if np.all(ev.constraints >= 0):
            best = max(best, ev.objective)
    return best
