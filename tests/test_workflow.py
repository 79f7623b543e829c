"""The Snakemake workflow, driven on a tiny config in temporary folders.

One complete run is shared by most tests; the fault tests copy it (with Snakemake's own
metadata) and change one thing."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import duckdb
import pandas as pd
import polars as pl
import pyarrow.parquet as pq
import pytest
import yaml
from workflow_runs import (
    ROOT,
    SNAKEMAKE,
    checksums,
    job_counts,
    load_config,
    make_workdir,
    snakemake,
    tables,
)

from scallop.io.dataset import partition_types, runs_dataset
from scallop.io.recording import ENTITIES, recording_ids, sample_counts
from scallop.pipeline.sweeps import build_plan
from scallop.scenarios import SCENARIOS

TINY = load_config("tiny_config.yaml")
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def complete(tmp_path_factory) -> Path:
    """The tiny config run to the end, plus its report."""
    workdir = make_workdir(tmp_path_factory.mktemp("complete"), TINY)
    snakemake(workdir)
    snakemake(workdir, "--report", "report.html")
    return workdir


def copy_of(complete: Path, tmp_path: Path) -> Path:
    target = tmp_path / "copy"
    shutil.copytree(complete, target, symlinks=True)
    return target


def test_dry_run_lists_the_expected_jobs(tmp_path):
    workdir = make_workdir(tmp_path, TINY)
    counts = job_counts(snakemake(workdir, "-n").stdout)
    plan = build_plan(TINY)
    expected_chunks = {f"simulate_{c.name}": 1 for c in plan.chunks}
    assert {k: v for k, v in counts.items() if k.startswith("simulate_")} == expected_chunks
    assert counts["sweep_table"] == counts["sweep_figure"] == len(TINY["sweeps"])
    assert counts["scenario_figure"] == len(TINY["scenarios"])
    assert counts["paper_scenarios"] == counts["accessibility"] == counts["all"] == 1
    assert not (workdir / "results").exists()


def test_complete_run_writes_every_output(complete):
    plan = build_plan(TINY)
    results = complete / "results"
    for points in plan.sweeps.values():
        for point in points:
            assert (results / "runs" / point.path / "trajectory.parquet").is_file()
            assert (results / "recordings" / point.path / "trajectory.rrd").is_file()
    for sweep in TINY["sweeps"]:
        for suffix in (".parquet", ".csv"):
            assert (results / "tables" / f"{sweep}{suffix}").is_file()
        assert (results / "figures" / f"sweep_{sweep}.png").stat().st_size > 10_000
    for scenario in TINY["scenarios"]:
        assert (results / "figures" / f"scenario_{scenario}.png").stat().st_size > 10_000
    assert (results / "tables/paper_scenarios.parquet").is_file()
    assert (results / "accessibility/brackets.parquet").is_file()
    report = (complete / "report.html").read_text(errors="replace")
    for name in ("sweep_n.png", "scenario_asymmetric.png", "paper_scenarios.html", "brackets.html",
                 "n_x_mu0.html"):
        assert name in report
    # the report shows each table as a table: an HTML page holding every row of its CSV
    for page in ("tables/paper_scenarios", "tables/n", "accessibility/brackets"):
        html = (results / f"{page}.html").read_text()
        rows = pd.read_csv(results / f"{page}.csv")
        assert html.count("<tr") == len(rows) + 1  # a header row and one row per record
    # one log per job
    assert len(list((complete / "logs/simulate").glob("*.log"))) == len(plan.chunks)
    # no temporary files left anywhere
    assert not [p for p in results.rglob("*") if p.name.endswith(".tmp")]


def test_sweep_tables_hold_a_row_per_point(complete):
    plan = build_plan(TINY)
    for sweep in TINY["sweeps"]:
        table = pd.read_parquet(complete / f"results/tables/{sweep}.parquet")
        assert len(table) == len(plan.sweeps[sweep])
        for column in ("n", "mu0_Pa_s", "displacement_m", "axial_displacement_m",
                       "mean_speed_m_per_s", "axial_displacement_per_cycle_m", "alpha_range_rad",
                       "energy_per_cycle_J", "status"):
            assert column in table.columns
        assert set(table["status"]) <= {"ok", "collided"}
    # the product grid holds the low-viscosity point that opens through: a result, not a crash
    product = pd.read_parquet(complete / "results/tables/n_x_mu0.parquet")
    assert "collided" in set(product["status"])
    claims = pd.read_parquet(complete / "results/tables/paper_scenarios.parquet")
    assert set(claims["scenario"]) >= set(SCENARIOS) - {"asymmetric"} | {"asymmetric"}
    assert claims["holds"].dtype == bool


def test_runs_tree_is_one_dataset_with_typed_partitions(complete):
    runs = complete / "results/runs"
    n_points = sum(len(p) for p in build_plan(TINY).sweeps.values())
    solver = TINY["base"]["solver"]
    rows_per_run = int(solver["t_end_s"] * solver["output_rate_Hz"]) + 1
    arrow = runs_dataset(runs).to_table()
    assert arrow.schema.field("n").type == "double"
    assert arrow.schema.field("mu0_Pa_s").type == "double"
    assert arrow.schema.field("sweep").type == "string"
    assert set(arrow.column("sweep").to_pylist()) == {"scenarios", *TINY["sweeps"]}
    complete_runs = arrow.num_rows
    frame = pl.scan_parquet(str(runs / "**/*.parquet"), hive_partitioning=True).collect()
    assert frame.schema["n"] == pl.Float64 and frame.schema["mu0_Pa_s"] == pl.Float64
    assert frame.height == complete_runs
    sql = duckdb.sql(f"SELECT sweep, scenario, n, mu0_Pa_s, count(*) AS rows FROM read_parquet("
                     f"'{runs}/**/*.parquet', hive_partitioning = true, "
                     f"hive_types = {partition_types(runs)}) GROUP BY ALL").df()
    assert sql["n"].dtype == float and sql["rows"].sum() == complete_runs
    assert len(sql) == n_points
    assert sql["rows"].max() == rows_per_run  # collided runs stop early, the others are full


def test_recordings_read_back(complete):
    for sweep, points in build_plan(TINY).sweeps.items():
        for point in points:
            rrd = complete / "results/recordings" / point.path / "trajectory.rrd"
            trajectory = complete / "results/runs" / point.path / "trajectory.parquet"
            rows = pq.read_metadata(trajectory).num_rows
            counts = sample_counts(rrd)
            assert set(counts) == {f"/{e}" for e in ENTITIES}
            assert set(counts.values()) == {rows}
            assert recording_ids(rrd) == (f"scallop-{sweep}", point.path)


def test_second_run_has_nothing_to_do(complete):
    assert "Nothing to be done" in snakemake(complete, "-n").stdout


def test_changing_one_value_reruns_only_what_it_affects(complete, tmp_path):
    workdir = copy_of(complete, tmp_path)
    config = yaml.safe_load((workdir / "config/config.yaml").read_text())
    config["sweeps"]["n"]["grid"]["fluid.n"] = [0.3, 0.9]
    make_workdir(workdir, config)
    counts = job_counts(snakemake(workdir, "-n").stdout)
    assert counts == {"simulate_n_000": 1, "sweep_table": 1, "sweep_figure": 1, "all": 1}


@pytest.mark.parametrize("change, needle", [
    (("base", "fluid", "mu0_Pa_s", -1.0), "mu0_Pa_s"),
    (("base", "fluid", "viscosity", 1.0), "viscosity"),
    (("base", "solver", "t_end_s", "long"), "t_end_s"),
    (("base", "fluid", "mu_inf_Pa_s", 0.5), "mu_inf_Pa_s"),
    (("sweeps", "n", "grid", {"fluid.n": [0.3, -0.5]}), "fluid.n"),
    (("sweeps", "n", "grid", {"fluid.nn": [0.3]}), "fluid.nn"),
])
def test_bad_config_stops_before_any_job_and_keeps_results(complete, tmp_path, change, needle):
    workdir = copy_of(complete, tmp_path)
    before = checksums(workdir)
    config = yaml.safe_load((workdir / "config/config.yaml").read_text())
    *path, key, value = change
    node = config
    for part in path:
        node = node.setdefault(part, {})
    node[key] = value
    make_workdir(workdir, config)
    proc = snakemake(workdir, check=False)
    assert proc.returncode != 0
    message = proc.stdout + proc.stderr
    assert needle in message
    assert "rule simulate" not in message and "Execute" not in message
    assert checksums(workdir) == before


def test_two_runs_give_identical_tables(complete, tmp_path):
    again = make_workdir(tmp_path / "again", TINY)
    snakemake(again)
    assert tables(again) == tables(complete)


def test_interrupted_run_resumes_to_the_same_tables(complete, tmp_path):
    workdir = make_workdir(tmp_path / "interrupted", TINY)
    cmd = [SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "-d", str(workdir), "-c1"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            cwd=workdir, start_new_session=True)
    runs = workdir / "results/runs"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(runs.rglob("*.parquet"))) < 2:
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)  # a crash, not a polite stop
    proc.wait()
    done_before = len(list(runs.rglob("*.parquet")))
    assert 0 < done_before < sum(len(p) for p in build_plan(TINY).sweeps.values())
    assert not (workdir / "results/tables/paper_scenarios.csv").exists()
    snakemake(workdir, "--unlock")  # a killed Snakemake leaves its lock, as after a power cut
    snakemake(workdir)
    assert tables(workdir) == tables(complete)
