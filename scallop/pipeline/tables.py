"""Tables built from many runs: one row per sweep point, and the paper's claims beside the
model's numbers."""

from __future__ import annotations

import math
from typing import Any, Iterable, Mapping

import pandas as pd

#: Metrics copied into sweep tables, units in the names.
SWEEP_METRICS = (
    "status", "t_final_s", "displacement_m", "axial_displacement_m", "mean_speed_m_per_s",
    "axial_displacement_per_cycle_m", "settled_speed_m_per_s", "settled_cycles", "alpha_min_rad", "alpha_max_rad",
    "alpha_range_rad", "energy_per_cycle_J", "tau_close_N_m", "theta_drift_rad",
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
        row.update({name: record["metrics"][name] for name in SWEEP_METRICS})
        rows.append(row)
    return pd.DataFrame(rows)


def _within_factor(value: float, target: float, factor: float) -> bool:
    return target / factor <= value <= target * factor


PAPER_FACTOR = 1.5  #: "around X" read off the paper's missing figures: within X/1.5 .. 1.5 X


def paper_claims(metrics: Mapping[str, Mapping[str, Any]]) -> pd.DataFrame:
    """Each claim of the paper (section V.A) beside the model's number,
    with the criterion used and whether it holds. ``metrics`` maps scenario name to metrics."""
    d = {name: m["displacement_m"] * 1e6 for name, m in metrics.items()}  # um
    v = {name: m["settled_speed_m_per_s"] for name, m in metrics.items()}
    speed = metrics["asymmetric"]["mean_speed_m_per_s"] * 1e6
    drift = max(m["theta_drift_rad"] for m in metrics.values())
    rows = [
        ("symmetric", "negligible net displacement", "symmetric / asymmetric displacement",
         d["symmetric"] / d["asymmetric"], "1", math.nan, "< 0.05",
         d["symmetric"] < 0.05 * d["asymmetric"]),
        ("asymmetric", "net displacement", "displacement in 100 s", d["asymmetric"], "um",
         math.nan, "> 10 x symmetric", d["asymmetric"] > 10 * d["symmetric"]),
        ("high_mu0", "higher mu0 decreases the displacement", "high_mu0 / asymmetric displacement",
         d["high_mu0"] / d["asymmetric"], "1", math.nan, "< 1", d["high_mu0"] < d["asymmetric"]),
        ("high_mu0", "around 60 um in 100 s", "displacement in 100 s", d["high_mu0"], "um", 60.0,
         f"within a factor {PAPER_FACTOR} of 60 um", _within_factor(d["high_mu0"], 60.0, PAPER_FACTOR)),
        ("low_n", "lower n increases the displacement", "low_n / asymmetric displacement",
         d["low_n"] / d["asymmetric"], "1", math.nan, "> 1", d["low_n"] > d["asymmetric"]),
        ("low_n", "around 200 um in 100 s", "displacement in 100 s", d["low_n"], "um", 200.0,
         f"within a factor {PAPER_FACTOR} of 200 um", _within_factor(d["low_n"], 200.0, PAPER_FACTOR)),
        ("long_period", "greater displacement than T = 4 s", "long_period / asymmetric displacement",
         d["long_period"] / d["asymmetric"], "1", math.nan, "> 1", d["long_period"] > d["asymmetric"]),
        # The displacement at 100 s depends on where in its cycle each run ends (the stroke
        # excursion is ~100 um); the settled swimming speed does not, so check it too.
        ("long_period", "greater displacement than T = 4 s", "long_period / asymmetric settled speed",
         v["long_period"] / v["asymmetric"], "1", math.nan, "> 1", v["long_period"] > v["asymmetric"]),
        ("all five", "theta stays constant (straight-line motion)", "largest |theta - theta0|",
         drift, "rad", math.nan, "< 1e-6 rad", drift < 1e-6),
        ("asymmetric", "speed about 1-2 um/s", "mean speed", speed, "um/s", math.nan,
         "between 1 and 2 um/s", 1.0 <= speed <= 2.0),
    ]
    table = pd.DataFrame(rows, columns=["scenario", "paper_claim", "quantity", "model_value",
                                        "unit", "paper_value", "criterion", "holds"])
    table["relative_difference"] = (table["model_value"] - table["paper_value"]) / table["paper_value"]
    return table
