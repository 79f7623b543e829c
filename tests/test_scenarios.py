"""The five paper scenarios run, and the paper's qualitative claims hold (section V.A)."""

import numpy as np
import pytest

from scallop.analysis.metrics import run_metrics
from scallop.scenarios import SCENARIOS, scenario_params
from scallop.model.simulation import simulate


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


def test_symmetric_displacement_is_negligible_next_to_asymmetric(results):
    assert results["symmetric"]["displacement_m"] < 0.05 * results["asymmetric"]["displacement_m"]


def test_viscosity_and_shear_thinning_order(results):
    d = {name: m["displacement_m"] for name, m in results.items()}
    assert d["high_mu0"] < d["asymmetric"] < d["low_n"]


def test_longer_period_swims_further(results):
    assert results["long_period"]["displacement_m"] > results["asymmetric"]["displacement_m"]


def test_theta_stays_constant(results):
    for name, m in results.items():
        assert m["theta_drift_rad"] < 1e-10, name


def test_speed_is_micrometres_per_second(results):
    # The paper's conclusion: about 1-2 um/s; we accept the decade around it.
    assert 0.3e-6 < results["asymmetric"]["mean_speed_m_per_s"] < 10e-6


def test_balanced_gait_is_periodic(asymmetric_run):
    alpha_at_cycle_starts = asymmetric_run.cycle_states[1:, 3]
    assert np.ptp(alpha_at_cycle_starts) < 1e-6
