"""The paper's five scenarios (section V.A), as changes to the base case."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from .params import ParameterError, RunParams

#: name -> (dotted overrides of the base case, the paper's words)
SCENARIOS: dict[str, tuple[dict[str, Any], str]] = {
    "symmetric": ({"drive.opening_fraction": 0.5}, "negligible net displacement"),
    "asymmetric": ({"drive.opening_fraction": 0.75}, "net displacement"),
    "high_mu0": (
        {"drive.opening_fraction": 0.75, "fluid.mu0_Pa_s": 0.6},
        "decreases to around 60 um in 100 s",
    ),
    "low_n": (
        {"drive.opening_fraction": 0.75, "fluid.n": 0.2},
        "increases to around 200 um in 100 s",
    ),
    "long_period": (
        {"drive.opening_fraction": 0.75, "drive.period_s": 6.0},
        "greater displacement than T = 4 s",
    ),
}


def scenario_params(name: str, overrides: Mapping[str, Any] | None = None,
                    base: RunParams | None = None,
                    scenarios: Mapping[str, Mapping[str, Any]] | None = None) -> RunParams:
    """The named scenario on ``base`` (default: the paper's base case), then ``overrides``.

    ``scenarios`` maps names to dotted overrides of the base, as a workflow config declares
    them; by default the paper's five (``SCENARIOS``)."""
    if scenarios is None:
        scenarios = {key: changes for key, (changes, _) in SCENARIOS.items()}
    if name not in scenarios:
        raise ParameterError("scenario", name, f"unknown scenario; known: {sorted(scenarios)}")
    changes = {**dict(scenarios[name] or {}), **dict(overrides or {})}
    return (base or RunParams()).with_overrides(changes)
