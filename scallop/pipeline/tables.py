"""Tables built from many runs: one row per sweep point, and the paper's claims beside the
model's numbers."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import pandas as pd

from ..analysis.claims import CLAIMS

#: Metrics copied into sweep tables, units in the names.
SWEEP_METRICS = (
    "status", "t_final_s", "displacement_m", "axial_displacement_m", "mean_speed_m_per_s",
    "axial_displacement_per_cycle_m", "settled_speed_m_per_s", "settled_cycles", "alpha_min_rad",
    "alpha_max_rad", "alpha_range_rad", "energy_per_cycle_J", "tau_close_N_m", "theta_drift_rad",
    "power_balance_residual",
)


def sweep_table(records: Iterable[Mapping[str, Any]]) -> pd.DataFrame:
    """One row per run record (``scallop.io.read_record``) of a sweep, in the order given:
    the point's partition values (its parameters), what it varied, then its metrics."""
    rows = []
    for record in records:
        point = record["point"]
        row = dict(point["partition"])
        row["varied"] = ",".join(point["varied"])
        row["t_end_s"] = record["params"]["solver"]["t_end_s"]
        row.update({name: record["metrics"][name] for name in SWEEP_METRICS})
        rows.append(row)
    return pd.DataFrame(rows)


def paper_claims(metrics: Mapping[str, Mapping[str, Any]]) -> pd.DataFrame:
    """Each claim of the paper (``scallop.analysis.claims``) beside the model's number, with
    the criterion and whether it holds; ``t_end_s`` is the simulated time of the runs it
    reads. ``metrics`` maps scenario name to run metrics."""
    rows = []
    for claim in CLAIMS:
        value = claim.value(metrics)
        runs = metrics.values() if claim.scenario not in metrics else [metrics[claim.scenario]]
        rows.append({
            "scenario": claim.scenario, "paper_claim": claim.paper_words,
            "quantity": claim.quantity, "model_value": value, "unit": claim.unit,
            "paper_value": claim.paper_value, "criterion": claim.criterion,
            "holds": bool(claim.holds(value)),
            "t_end_s": min(run["t_final_s"] for run in runs),
        })
    table = pd.DataFrame(rows)
    paper = table["paper_value"]
    table["relative_difference"] = (table["model_value"] - paper) / paper
    return table
