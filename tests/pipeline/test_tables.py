"""The sweep tables' reading order and the run summary of the report's first page."""

from __future__ import annotations

import pandas as pd

from scallop.pipeline.status import status_counts
from scallop.pipeline.tables import (
    MAIN_METRICS,
    SWEEP_METRICS,
    page_columns,
    run_summary,
    summary_page,
)


def table(**extra) -> pd.DataFrame:
    """A sweep table's columns in the file order: the point, parameters, metrics."""
    columns = ["sweep", "point", "scenario", "varied", "geometry_length_1_m", "fluid_mu0_Pa_s",
               "fluid_n", "drive_period_s", "solver_t_end_s", *SWEEP_METRICS, "failure",
               *extra]
    return pd.DataFrame(columns=columns)


def test_a_sweep_page_leads_with_the_swept_parameters_and_the_main_metrics():
    slope = "d_settled_speed_m_per_s/d_fluid.n"
    frame = table(**{slope: None})
    order = page_columns(frame, ["fluid_n", "drive_period_s"])
    assert order[:3] == ["point", "fluid_n", "drive_period_s"]
    assert order[3:3 + len(MAIN_METRICS)] == list(MAIN_METRICS)
    assert order[3 + len(MAIN_METRICS):5 + len(MAIN_METRICS)] == [slope, "failure"]
    assert sorted(order) == sorted(frame.columns)  # nothing dropped, nothing twice
    rest = order[5 + len(MAIN_METRICS):]
    assert rest == [c for c in frame.columns if c in rest]  # the rest in the file's order
    # the scenarios' table sweeps nothing: the scenario leads
    assert page_columns(table(), [])[:3] == ["scenario", "point", "status"]


def index() -> pd.DataFrame:
    rows = [("scenarios", "symmetric", "ok"), ("scenarios", "stiff", "failed"),
            ("n_x_mu0", "asymmetric", "ok"), ("n_x_mu0", "asymmetric", "collided"),
            ("n_x_mu0", "asymmetric", "collided"), ("n", "asymmetric", "ok")]
    frame = pd.DataFrame(rows, columns=["sweep", "scenario", "status"])
    frame["solver_t_end_s"] = [8.0, 8.0, 8.0, 8.0, 8.0, 20.0]
    return frame


def test_the_run_summary_counts_every_run_by_sweep_and_status():
    summary = run_summary(index(), {"n_x_mu0": "product", "n": "one_at_a_time"},
                          {"scenarios": [], "n_x_mu0": ["fluid.n", "fluid.mu0_Pa_s"],
                           "n": ["fluid.n"]}, "9.9.9").set_index("item")["value"]
    assert summary["scallop version"] == "9.9.9"
    assert summary["runs"] == "6 runs: 3 ok, 2 collided, 1 failed"
    assert summary["simulated time"] == "8 to 20 s"
    assert summary["scenarios (2)"] == "symmetric, stiff; 2 runs: 1 ok, 1 failed"
    assert summary["sweep n_x_mu0"] == ("product over fluid.n x fluid.mu0_Pa_s from "
                                        "asymmetric; 3 runs: 1 ok, 2 collided")
    assert summary["sweep n"] == "one at a time over fluid.n from asymmetric; 1 run: 1 ok"
    assert status_counts(pd.DataFrame({"status": ["odd", "ok"]})) == "2 runs: 1 ok, 1 odd"


def test_the_summary_page_escapes_text_and_shows_both_tables():
    summary = pd.DataFrame({"item": ["runs"], "value": ["1 run: 1 ok"]})
    claims = pd.DataFrame({"scenario": ["all five"], "quantity": ["largest |theta - <t0>|"],
                           "holds": [False]})
    page = summary_page(summary, claims)
    assert page.count("<table") == 2 and "&lt;t0&gt;" in page and "<t0>" not in page
    assert "<td>NO</td>" in page and "1 run: 1 ok" in page
