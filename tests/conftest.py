"""Shared fixtures. The repository root is importable so tests can reach ``benchmarks``,
the independent NumPy implementation used as a reference."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from scallop.model.jaxconfig import enable_compilation_cache  # noqa: E402
from scallop.model.simulation import simulate  # noqa: E402
from scallop.scenarios import scenario_params  # noqa: E402


@pytest.fixture(scope="session", autouse=True)
def compilation_cache():
    """The same on-disk program cache as the command line's (which the CLI tests use anyway;
    ``SCALLOP_JAX_CACHE`` moves it, ``off`` disables it): a second run of the suite neither
    traces nor compiles the integrator again."""
    return enable_compilation_cache()


@pytest.fixture(scope="session")
def asymmetric_run():
    """The paper's asymmetric scenario, 100 s, balanced closing torque."""
    return simulate(scenario_params("asymmetric"))
