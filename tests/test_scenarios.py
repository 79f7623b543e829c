"""The five paper scenarios run, and the paper's claims hold (section V.A), checked by the
same claims, criteria and thresholds as the report's table (``scallop.analysis.claims``)."""

import numpy as np
import pytest

from scallop.analysis.claims import CLAIMS
from scallop.analysis.metrics import run_metrics
from scallop.model.simulation import simulate
from scallop.pipeline.tables import paper_claims
from scallop.scenarios import SCENARIOS, scenario_params

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def results(asymmetric_run):
    out = {"asymmetric": run_metrics(asymmetric_run)}
    for name in SCENARIOS:
        if name != "asymmetric":
            out[name] = run_metrics(simulate(scenario_params(name)))
    return out


def test_every_scenario_runs_to_the_end(results):
    for name, m in results.items():
        assert m["status"] == "ok", name
        assert m["t_final_s"] == 100.0
        assert m["power_balance_residual"] < 1e-6, name


@pytest.mark.parametrize("claim", CLAIMS, ids=[f"{c.scenario}: {c.quantity}" for c in CLAIMS])
def test_paper_claim_holds(results, claim):
    value = claim.value(results)
    assert claim.holds(value), f"{claim.paper_words}: {claim.quantity} = {value} {claim.unit}"


def test_claims_table_is_the_claims(results):
    table = paper_claims(results)
    assert len(table) == len(CLAIMS)
    assert table["holds"].all()
    assert (table["t_end_s"] == 100.0).all()
    assert list(table["criterion"]) == [c.criterion for c in CLAIMS]


def test_balanced_gait_is_periodic(asymmetric_run):
    alpha_at_cycle_starts = asymmetric_run.cycle_states[1:, 3]
    assert np.ptp(alpha_at_cycle_starts) < 1e-6
