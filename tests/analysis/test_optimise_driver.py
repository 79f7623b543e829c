"""The optimisation driver (scallop.analysis.optimise.driver) on problems with known optima:
a constrained quadratic whose maximum has an active bound and an active constraint (the
optimum and the KKT residual against the analytic KKT point and the projected gradient
worked by hand), a function with two local maxima (the best end wins), failing starts, and
the scaling of bounded variables."""

from __future__ import annotations

import math

import numpy as np
import pytest

from scallop.analysis.optimise import Evaluation, Iteration, Scaling, kkt_residual, optimise
from scallop.core.errors import SimulationError


class Quadratic:
    """Maximise f = -|x - (2, 2, 1)|^2 subject to x1 in [-1, 1], x2 in [0, 2], x3 free and
    x2 + x3 <= 1.5. The KKT point: x1 = 1 on its bound; x2 - 2 = x3 - 1 on the constraint,
    so x = (1, 1.25, 0.25), f = -(1 + 2 x 0.75^2) = -2.125, grad f = (2, 1.5, 1.5), balanced
    by the bound's multiplier 2 and the constraint's 1.5."""

    KIND = "quadratic"
    max_iterations = 100
    variable_names = ("x1", "x2", "x3")
    TARGET = np.array([2.0, 2.0, 1.0])
    OPTIMUM = np.array([1.0, 1.25, 0.25])

    def __init__(self, fail_below=None):
        self.fail_below = fail_below  # evaluations with x2 below it raise SimulationError

    def variable_bounds(self):
        return np.array([[-1.0, 1.0], [0.0, 2.0], [-np.inf, np.inf]])

    def evaluate(self, values):
        x = np.asarray(values, float)
        if self.fail_below is not None and x[1] < self.fail_below:
            raise SimulationError("the links collided")
        d = x - self.TARGET
        return Evaluation(x, float(-d @ d), -2.0 * d, np.array([1.5 - x[1] - x[2]]),
                          np.array([[0.0, -1.0, -1.0]]), {"distance": float(np.linalg.norm(d))},
                          {})

    def start_values(self):
        return [np.array([0.0, 0.5, 0.0]), np.array([-0.5, 1.5, -1.0])]

    def named_constraints(self, ev):
        return {"budget": float(ev.constraints[0])}

    def describe(self, ev):
        return {"distance": ev.metrics["distance"]}


def test_the_optimum_is_the_analytic_kkt_point():
    problem = Quadratic()
    seen = []
    opt = optimise(problem, progress=seen.append)
    np.testing.assert_allclose(opt.evaluation.values, Quadratic.OPTIMUM, atol=1e-8)
    assert opt.evaluation.objective == pytest.approx(-2.125, rel=1e-10)
    assert opt.values == pytest.approx(dict(zip(problem.variable_names, Quadratic.OPTIMUM)),
                                       abs=1e-8)
    assert opt.kkt_residual < 1e-8
    # every start ends there, and every iteration is logged once, in order, as one row type
    assert [s.feasible for s in opt.starts] == [True, True]
    for s in opt.starts:
        assert s.objective == pytest.approx(-2.125, rel=1e-10) and s.kkt_residual < 1e-8
        assert s.start_objective == problem.evaluate(list(s.start_values.values())).objective
    assert seen == opt.history and all(isinstance(it, Iteration) for it in seen)
    assert len(seen) == sum(s.iterations for s in opt.starts)
    last = seen[-1].row()
    assert last["budget"] == pytest.approx(0.0, abs=1e-9)
    assert {"start", "iteration", "objective", "min_constraint", "step", "x1",
            "metric_distance"} <= set(last)
    assert opt.details == {"distance": pytest.approx(math.sqrt(2.125))}


def _at(x):
    return Quadratic().evaluate(x)


def test_the_kkt_residual_is_the_projected_gradient_worked_by_hand():
    problem = Quadratic()
    # At the KKT point the active bound and constraint absorb the gradient exactly.
    assert kkt_residual(problem, _at(Quadratic.OPTIMUM)) < 1e-15
    # On the constraint and the bound but not at the optimum: in the scaled variables
    # (spans 2, 2 and 1) grad f = (4, 4, 1), the bound's normal (-1, 0, 0), the constraint's
    # (0, -2, -1); the bound takes 4, the constraint 1.8, leaving (0.4, -0.8): |r| = sqrt(0.8),
    # relative to |grad f| = sqrt(33) (> |f| = 2.25).
    assert kkt_residual(problem, _at([1.0, 1.0, 0.5])) == pytest.approx(
        math.sqrt(0.8 / 33), rel=1e-12)
    # Interior, nothing active: |grad f| / max(|grad f|, |f|), here 1 ...
    assert kkt_residual(problem, _at([0.0, 1.0, 0.0])) == pytest.approx(1.0, rel=1e-12)
    # ... and |grad f| / |f| where |f| is the larger: grad f = (8, 4, 12) scaled, f = -41.
    assert kkt_residual(problem, _at([0.0, 1.0, -5.0])) == pytest.approx(
        math.sqrt(224) / 41, rel=1e-12)


class TwoHills:
    """Maximise f = -(x^2 - 1)^2 + x / 10 on [-2, 2]: local maxima near -1 and +1, the one
    near +1 higher."""

    KIND = "hills"
    max_iterations = 100
    variable_names = ("x",)

    def variable_bounds(self):
        return np.array([[-2.0, 2.0]])

    def evaluate(self, values):
        x = float(values[0])
        return Evaluation(np.array([x]), -(x**2 - 1) ** 2 + x / 10,
                          np.array([-4 * x * (x**2 - 1) + 0.1]), np.array([1.0]),
                          np.zeros((1, 1)), {}, {})

    def start_values(self):
        return [np.array([-1.5]), np.array([1.5]), np.array([-0.5])]

    def named_constraints(self, ev):
        return {}

    def describe(self, ev):
        return {}


def test_the_best_feasible_end_wins():
    roots = np.roots([-4.0, 0.0, 4.0, 0.1])  # f'(x) = 0
    best = max(r.real for r in roots if abs(r.imag) < 1e-12)
    opt = optimise(TwoHills())
    assert opt.evaluation.values[0] == pytest.approx(best, abs=1e-6)
    ends = [s.values["x"] for s in opt.starts]
    assert ends[0] < 0 < ends[1]  # each start climbs its own hill
    assert opt.evaluation.objective == max(s.objective for s in opt.starts)


def test_a_start_whose_simulation_fails_is_recorded_and_the_others_win():
    opt = optimise(Quadratic(fail_below=0.6))  # the first start (x2 = 0.5) fails at once
    failed, ran = opt.starts
    assert not failed.feasible and "simulation failed: the links collided" in failed.message
    assert math.isnan(failed.start_objective) and math.isnan(failed.objective)
    assert failed.values == {} and failed.iterations == 0
    assert ran.feasible
    np.testing.assert_allclose(opt.evaluation.values, Quadratic.OPTIMUM, atol=1e-8)
    with pytest.raises(SimulationError, match="no start"):
        optimise(Quadratic(fail_below=3.0))


def test_the_scaling_maps_bounded_variables_to_the_unit_box_and_leaves_the_others():
    scaling = Scaling.of(Quadratic())
    x = np.array([0.5, 1.5, -7.0])
    u = scaling.to_scaled(x)
    np.testing.assert_allclose(u, [0.75, 0.75, -7.0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(scaling.from_scaled(u), x, rtol=0, atol=1e-15)
    assert scaling.slsqp_bounds() == [(0.0, 1.0), (0.0, 1.0), (None, None)]
    np.testing.assert_array_equal(scaling.gradient(np.ones((2, 3))), [[2, 2, 1], [2, 2, 1]])

    class HalfBounded(Quadratic):
        def variable_bounds(self):
            return np.array([[-1.0, np.inf], [0.0, 2.0], [-np.inf, np.inf]])

    with pytest.raises(ValueError, match="one side"):
        Scaling.of(HalfBounded())
