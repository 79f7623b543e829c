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
    "power_balance_residual", "closing_rule",
)
#: The columns that say which point a row is, before its parameters and metrics.
POINT_COLUMNS = ("sweep", "point", "scenario", "varied")


def _parameter_dtypes() -> dict[str, str]:
    """pandas dtypes of the parameter columns, so that a column null in every row of one
    sweep (a key of another drive kind) keeps its type and the tables concatenate."""
    import pyarrow as pa

    from ..io.trajectory import parameter_fields

    return {f.name: "float64" if pa.types.is_floating(f.type) else
            "Int64" if pa.types.is_integer(f.type) else "string" for f in parameter_fields()}


#: Metrics named d_settled_speed_m_per_s/d_<dotted key>: the settled speed's derivative by a
#: key the point varies [m/s per the key's unit], computed with each run of a sweep.
SLOPE_PREFIX = "d_settled_speed_m_per_s/d_"


def sweep_table(records: Iterable[Mapping[str, Any]]) -> pd.DataFrame:
    """One row per run record (``scallop.io.read_record``) of a sweep, in the order given:
    the point (sweep, id, scenario, what it varied), every parameter (``fluid_n``, ...),
    then its metrics, for a failed run why it failed, and the settled speed's derivatives by
    the keys the sweep varies (empty where a point varied none). It is the sweep's index: the
    point's files are ``sweep=<sweep>/point=<point>/`` under the runs and recordings roots."""
    from ..io.trajectory import parameter_values

    rows = []
    for record in records:
        point = record["point"]
        row = {key: point[key] for key in POINT_COLUMNS[:-1]}
        row["varied"] = ",".join(point["varied"])
        row.update(parameter_values(record["params"]))
        row.update({name: record["metrics"][name] for name in SWEEP_METRICS})
        row["failure"] = record.get("failure")  # why a 'failed' run stopped, else None
        row.update({name: value for name, value in record["metrics"].items()
                    if name.startswith(SLOPE_PREFIX)})
        rows.append(row)
    slopes = sorted({name for row in rows for name in row if name.startswith(SLOPE_PREFIX)})
    columns = [*POINT_COLUMNS, *_parameter_dtypes(), *SWEEP_METRICS, "failure", *slopes]
    table = pd.DataFrame(rows, columns=columns).astype(_parameter_dtypes())
    return table.astype({"failure": "string"})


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
