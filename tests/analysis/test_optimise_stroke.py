"""The stroke optimiser: its optimum beats every point of a brute-force grid over the same
variables and bounds, satisfies the first-order (KKT) conditions, and its constraint
derivatives agree with differences of the constraints."""

from __future__ import annotations

import numpy as np
import pytest

from scallop.analysis.optimise import Scaling, kkt_residual, optimise
from scallop.analysis.optimise.stroke import StrokeProblem
from scallop.params import RunParams
from tests.support.optimise import assert_derivatives_match_differences, best_feasible_on_grid

#: The paper's fluid and period; three periods per evaluation, the first one transient.
PROBLEM = StrokeProblem(RunParams(), "speed", cycles=3, settle_cycles=1)


@pytest.fixture(scope="module")
def optimum():
    starts = [(0.75, 2.5e-14), (0.4, 3e-14)]
    return optimise(PROBLEM, starts)


@pytest.mark.slow
def test_optimum_beats_a_brute_force_grid(optimum):
    best = best_feasible_on_grid(PROBLEM, 4)
    assert np.isfinite(best)  # the grid has feasible points
    assert optimum.evaluation.objective >= best * (1 - 1e-9)
    assert np.all(optimum.evaluation.constraints >= -1e-8)


@pytest.mark.slow
def test_first_order_optimality(optimum):
    assert optimum.kkt_residual < 1e-5
    # Every start that ended feasible ended at the same optimum (the problem has one).
    ends = [s for s in optimum.starts if s.feasible]
    assert len(ends) >= 1
    for s in ends:
        assert s.kkt_residual < 1e-5
        assert s.objective == pytest.approx(optimum.evaluation.objective, rel=1e-6)


@pytest.mark.slow
def test_kkt_residual_is_zero_only_where_the_gradient_is_balanced():
    """At an interior point with a nonzero gradient the residual is 1 (nothing to balance
    it), and it falls to 0 where only an active bound pushes back."""
    scaling = Scaling.of(PROBLEM)
    ev = PROBLEM.evaluate(scaling.from_scaled([0.5, 0.5]))
    assert kkt_residual(PROBLEM, ev) == pytest.approx(1.0)
    # Pretend the point sits on the upper bound of every variable with the objective
    # increasing in each: the bounds' multipliers absorb the gradient.
    pushed = ev._replace(values=scaling.from_scaled([1.0, 1.0]),
                         objective_gradient=np.array([1.0, 2.0]),
                         constraints=np.ones(3))
    assert kkt_residual(PROBLEM, pushed) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.slow
def test_constraint_derivatives_match_differences():
    """The balanced closing torque's derivative (implicit function theorem) and the stroke
    angles' derivatives, against central differences of the evaluations."""
    # Tight tolerances: the differences divide the integration error by the step.
    problem = StrokeProblem(RunParams().with_overrides({"solver.rtol": 1e-11,
                                                        "solver.atol": 1e-13}),
                            "speed", cycles=3, settle_cycles=1)
    assert_derivatives_match_differences(problem, [0.6, 0.5])


def test_optimise_help_documents_objectives_and_constraints(capsys):
    from scallop.cli import main

    with pytest.raises(SystemExit) as done:
        main(["optimise", "--help"])
    assert done.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    for words in ("settled speed", "efficiency", "peak torque", "balanced", "no collision",
                  "--direction", "--peak-torque-N-m", "SLSQP"):
        assert words in text, words


def test_optimise_rejects_a_bad_peak_torque_before_computing(tmp_path, capsys):
    from scallop.cli import main

    assert main(["optimise", "--peak-torque-N-m", "-1", "--out-dir", str(tmp_path)]) == 2
    assert "--peak-torque-N-m" in capsys.readouterr().err


@pytest.mark.slow
def test_run_optimisation_writes_its_results(tmp_path):
    import dataclasses

    import pandas as pd

    from scallop.pipeline.optimisation import run_optimisation, summary_lines

    # The fixture's evaluation layout (three periods), so its compiled programs serve.
    problem = dataclasses.replace(PROBLEM, starts=((0.75, 0.5),))
    table = run_optimisation(problem, tmp_path, fluids=("carreau",))
    for name in ("optimum.parquet", "history.parquet", "starts.parquet", "stroke_carreau.png",
                 "optimum_carreau.rrd"):
        assert (tmp_path / name).stat().st_size > 0, name
    row = table.iloc[0]
    # Faster than the paper's stroke, which is feasible under this bound.
    assert row["optimal_axial_speed_m_per_s"] >= row["paper_axial_speed_m_per_s"]
    assert row["paper_peak_torque_margin"] >= 0
    history = pd.read_parquet(tmp_path / "history.parquet")
    assert {"fluid", "objective", "peak_torque_margin", "step"} <= set(history.columns)
    assert "carreau: optimum" in summary_lines(problem, table)[0]
