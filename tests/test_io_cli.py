"""Trajectory files, Rerun recordings and the command line."""

import json
import subprocess
import sys

import numpy as np
import pyarrow.parquet as pq
import pytest

from scallop import __version__
from scallop.io.trajectory import UNITS, read_record, unit_of, write_trajectory
from scallop.io.atomic import atomic_path
from scallop.analysis.metrics import run_metrics
from scallop.io.recording import ENTITIES, recording_ids, sample_counts, write_recording


def test_parquet_file_holds_rows_units_and_metadata(tmp_path, asymmetric_run):
    path = tmp_path / "a.parquet"
    metrics = run_metrics(asymmetric_run)
    write_trajectory(path, asymmetric_run, metrics)
    table = pq.read_table(path)
    # The two-link columns in their order, then the link poses.
    assert table.column_names[:len(UNITS)] == list(UNITS)
    assert set(table.column_names) == set(asymmetric_run.columns)
    assert "link_2_angle_rad" in table.column_names
    assert table.num_rows == 2001  # 20 Hz over 100 s, both ends included
    for field in table.schema:
        assert field.metadata[b"unit"].decode() == unit_of(field.name)
    assert unit_of("link_1_x_m") == "m" and unit_of("alphadot_2_rad_per_s") == "rad/s"
    record = read_record(path)
    assert record["scallop_version"] == __version__
    assert record["status"] == "ok"
    assert record["params"] == asymmetric_run.params.to_dict()
    assert record["metrics"]["displacement_m"] == metrics["displacement_m"]
    np.testing.assert_array_equal(table.column("x_m").to_numpy(), asymmetric_run.columns["x_m"])
    assert list(tmp_path.iterdir()) == [path]  # no temporary left behind


def test_atomic_path_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out.parquet"
    target.write_text("earlier result")
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("crash mid-write")
    assert target.read_text() == "earlier result"
    assert list(tmp_path.iterdir()) == [target]


def test_recording_reads_back(tmp_path, asymmetric_run):
    path = write_recording(tmp_path / "a.rrd", asymmetric_run, application_id="sweep-x",
                           recording_id="asymmetric")
    counts = sample_counts(path)
    assert set(counts) == {f"/{e}" for e in ENTITIES}
    assert set(counts.values()) == {asymmetric_run.time_s.size}
    assert recording_ids(path) == ("sweep-x", "asymmetric")
    assert list(tmp_path.iterdir()) == [path]


def scallop(*args):
    return subprocess.run([sys.executable, "-m", "scallop.cli", *args], capture_output=True, text=True)


def test_cli_simulate_prints_summary(tmp_path):
    out = tmp_path / "run.parquet"
    proc = scallop("simulate", "--scenario", "asymmetric", "--set", "solver.t_end_s=8",
                   "--set", "drive.tau_close_N_m=6e-14", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    line = proc.stdout.strip()
    assert line.startswith("asymmetric: displacement ") and line.endswith("status ok")
    assert "um/s" in line
    assert read_record(out)["params"]["solver"]["t_end_s"] == 8.0


def test_cli_simulates_purcells_swimmer_with_every_link(tmp_path):
    out, rrd = tmp_path / "p.parquet", tmp_path / "p.rrd"
    proc = scallop("simulate", "--scenario", "purcell_square", "--set", "solver.t_end_s=2",
                   "--out", str(out), "--rrd", str(rrd))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("purcell_square: displacement ")
    assert proc.stdout.strip().endswith("status ok")
    table = pq.read_table(out)
    for name in ("alpha_1_rad", "alpha_2_rad", "torque_2_N_m", "link_3_x_m", "link_3_angle_rad"):
        assert name in table.column_names
    counts = sample_counts(rrd)
    assert {"/swimmer_um/links", "/plots/angle_rad/alpha_2"} <= set(counts)
    assert read_record(out)["params"]["geometry"]["links"] == 3


@pytest.mark.parametrize("args, needle", [
    (["--set", "fluid.mu0_Pa_s=-1"], "fluid.mu0_Pa_s"),
    (["--set", "fluid.viscosity=1"], "fluid.viscosity"),
    (["--set", "fluid.n=abc"], "fluid.n"),
    (["--scenario", "nope"], "scenario"),
    (["--set", "nonsense"], "nonsense"),
])
def test_cli_bad_input_is_one_line_and_leaves_no_file(tmp_path, args, needle):
    out = tmp_path / "run.parquet"
    proc = scallop("simulate", *args, "--out", str(out))
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], proc.stderr
    assert not out.exists()


def test_cli_scenarios_and_help():
    proc = scallop("scenarios")
    assert proc.returncode == 0
    for name in ("symmetric", "asymmetric", "high_mu0", "low_n", "long_period"):
        assert name in proc.stdout
    helptext = scallop("simulate", "--help").stdout
    for option in ("--scenario", "--set", "--out", "--config", "--rrd"):
        assert option in helptext
