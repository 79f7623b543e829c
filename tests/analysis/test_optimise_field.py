"""The field optimiser (``analysis.optimise.field``): the magnetic scallop's field with its
closing field balanced. Its balanced ratio makes the gait periodic and is the scenario's own;
its derivatives (through the balanced ratio, by the implicit function theorem) agree with
differences of the evaluations; its optimum satisfies the first-order conditions and beats the
scenario's field."""

from __future__ import annotations

import numpy as np
import pytest

from scallop.analysis.optimise import optimise
from scallop.analysis.optimise.field import FieldProblem, balanced_ratio, drift_rad
from scallop.params import ParameterError
from scallop.scenarios import scenario_params
from tests.support.optimise import assert_derivatives_match_differences

#: Three periods per evaluation, the first transient (as the stroke optimiser's tests).
PROBLEM = FieldProblem(scenario_params("magnetic_both"), "speed", cycles=3, settle_cycles=1)


def test_the_field_problem_needs_a_free_hinge_moved_by_an_oscillating_field():
    with pytest.raises(ParameterError):
        FieldProblem(scenario_params("asymmetric"))
    with pytest.raises(ParameterError) as err:
        FieldProblem(scenario_params("magnetic_both"), peak_field_T=-1.0)
    assert err.value.name == "peak_field_T"


@pytest.mark.slow
def test_the_balanced_ratio_makes_the_gait_periodic_and_is_the_scenarios():
    params = PROBLEM.params([0.75, 0.01], ratio=1.0)
    ratio = balanced_ratio(params)
    assert abs(drift_rad(params.with_overrides({"field.close_ratio": ratio}))) < 1e-8
    # the scenario's ratio balances two periods; this one the last of three: close to it
    assert ratio == pytest.approx(PROBLEM.base.field.close_ratio, rel=1e-3)


@pytest.mark.slow
def test_field_derivatives_match_differences():
    problem = FieldProblem(scenario_params("magnetic_both", {
        "solver.rtol": 1e-11, "solver.atol": 1e-13}), "speed", cycles=3, settle_cycles=1)
    assert_derivatives_match_differences(problem, [0.7, 0.3])


@pytest.mark.slow
def test_the_optimal_field_satisfies_first_order_conditions_and_beats_the_scenarios():
    opt = optimise(PROBLEM, PROBLEM.start_values()[:2])
    assert opt.kkt_residual < 1e-5
    assert np.all(opt.evaluation.constraints >= -1e-8)
    own = PROBLEM.evaluate([0.75, 0.01])
    assert opt.evaluation.objective > own.objective
