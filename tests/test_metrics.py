"""Metrics come from the metric grid and the cycle starts, never from the output rows."""

import math

import numpy as np
import pytest

from scallop.analysis.metrics import hermite_extremes, run_metrics
from scallop.model.simulation import simulate
from scallop.scenarios import scenario_params

#: A given closing torque skips the root solve: the output rate is all that changes.
FIXED = {"drive.tau_close_N_m": 6e-14, "solver.t_end_s": 20.0}


@pytest.fixture(scope="module")
def metrics_by_rate():
    return {rate: run_metrics(simulate(scenario_params(
        "asymmetric", {**FIXED, "solver.output_rate_Hz": rate})))
        for rate in (20.0, 10.0, 40.0, 1e-6)}


@pytest.mark.parametrize("rate", [10.0, 40.0, 1e-6])
def test_metrics_do_not_depend_on_the_output_rate(metrics_by_rate, rate):
    ref, got = metrics_by_rate[20.0], metrics_by_rate[rate]
    assert set(got) == set(ref)
    for key, value in ref.items():
        if isinstance(value, float) and key != "power_balance_residual":
            assert got[key] == pytest.approx(value, rel=1e-9, abs=1e-300), key
        elif key == "power_balance_residual":  # a difference of near-equal energies
            assert abs(got[key] - value) < 1e-12
        else:
            assert got[key] == value, key


def test_alpha_range_matches_a_finely_sampled_run(metrics_by_rate):
    """An independent estimate: the plain range of 2000 rows per second (0.5 ms apart)."""
    fine = simulate(scenario_params("asymmetric", {**FIXED, "solver.output_rate_Hz": 2000.0}))
    alpha = fine.columns["alpha_rad"]
    for rate, metrics in metrics_by_rate.items():
        assert metrics["alpha_range_rad"] == pytest.approx(np.ptp(alpha), abs=2e-5), rate
        assert metrics["alpha_max_rad"] >= alpha.max() - 2e-5


def test_hermite_extremes_find_the_peak_between_samples():
    t = np.linspace(0.0, 1.0, 9)  # the peak of sin at t = 0.25 lies between samples
    lo, hi = hermite_extremes(t, np.sin(2 * math.pi * t + 0.3),
                              2 * math.pi * np.cos(2 * math.pi * t + 0.3))
    assert hi == pytest.approx(1.0, abs=1e-3) and lo == pytest.approx(-1.0, abs=1e-3)
    assert np.max(np.sin(2 * math.pi * t + 0.3)) < 0.99  # the samples alone miss it


def test_settle_cycles_longer_than_the_run_is_recorded():
    """A run of 2 periods with solver.settle_cycles = 5: none can be dropped, and the
    metrics say so instead of pretending 5 were."""
    traj = simulate(scenario_params("asymmetric", {**FIXED, "solver.t_end_s": 8.0,
                                                   "solver.settle_cycles": 5}))
    metrics = run_metrics(traj)
    assert metrics["transient_cycles"] == 0 and metrics["settled_cycles"] == 2
    longer = run_metrics(simulate(scenario_params("asymmetric", {**FIXED,
                                                                 "solver.settle_cycles": 2})))
    assert longer["transient_cycles"] == 2 and longer["settled_cycles"] == 3
