"""Trajectory files, Rerun recordings and the command line."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
import rerun as rr

from scallop import __version__
from scallop.analysis.metrics import run_metrics
from scallop.cli import main
from scallop.core.atomic import atomic_path
from scallop.io.recording import (
    ENTITIES,
    HINGE,
    LINKS,
    SCENE,
    SERIES,
    recording_ids,
    sample_counts,
    write_recording,
)
from scallop.io.trajectory import (
    LIST,
    UNITS,
    parameter_fields,
    read_record,
    unit_of,
    write_trajectory,
)
from scallop.model.simulation import COLUMNS


def test_parquet_file_holds_rows_units_and_metadata(tmp_path, asymmetric_run):
    path = tmp_path / "a.parquet"
    metrics = run_metrics(asymmetric_run)
    write_trajectory(path, asymmetric_run, metrics)
    table = pq.read_table(path)
    parameters = [f.name for f in parameter_fields()]
    # The columns in their order (the body's, the joints' and the links' poses), then the
    # parameters.
    assert table.column_names == list(COLUMNS) + parameters
    assert set(COLUMNS) == set(UNITS)
    assert table.num_rows == 2001  # 20 Hz over 100 s, both ends included
    for name in COLUMNS:
        assert table.schema.field(name).metadata[b"unit"].decode() == unit_of(name)
    assert unit_of("link_x_m") == "m" and unit_of("alphadot_rad_per_s") == "rad/s"
    assert unit_of("link_angle_rad") == "rad"
    # per joint: one value per row for two links; per link: two
    assert table.schema.field("alpha_rad").type == LIST  # list<element: double>
    assert {len(v) for v in table.column("alpha_rad").to_pylist()} == {1}
    assert {len(v) for v in table.column("link_x_m").to_pylist()} == {2}
    assert table.schema.field("x_m").type == "double"
    # every parameter is a constant column, typed; a closing rule is null
    params = asymmetric_run.params
    assert set(table.column("fluid_n").to_pylist()) == {params.fluid.n}
    assert set(table.column("solver_max_steps").to_pylist()) == {params.solver.max_steps}
    assert table.schema.field("drive_tau_close_N_m").type == "double"
    assert table.column("drive_tau_close_N_m").null_count == (
        table.num_rows if isinstance(params.drive.tau_close_N_m, str) else 0)
    assert table.column("drive_alpha_min_rad").null_count == table.num_rows  # torque drive
    # the per-link geometry as the values used, the numbered keys that gave them too
    assert table.column("geometry_length_m").to_pylist()[0] == [0.8e-3, 0.8e-3]
    assert table.column("geometry_length_1_m").to_pylist()[0] == 0.8e-3
    record = read_record(path)
    assert record["scallop_version"] == __version__
    assert record["status"] == "ok"
    assert record["params"] == asymmetric_run.params.to_dict()
    assert record["metrics"]["displacement_m"] == metrics["displacement_m"]
    np.testing.assert_array_equal(table.column("x_m").to_numpy(), asymmetric_run.columns["x_m"])
    for name in COLUMNS:  # read back as written: (rows,), or (rows, k) for a list column
        column = table.column(name).combine_chunks()
        values = (column.to_numpy() if asymmetric_run.columns[name].ndim == 1 else
                  np.asarray(column.flatten()).reshape(table.num_rows, -1))
        np.testing.assert_array_equal(values, asymmetric_run.columns[name])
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


def _columns(chunks, entity: str) -> dict[str, list]:
    """Column name -> values of every chunk of ``entity``, static chunks included."""
    out: dict[str, list] = {}
    for chunk in chunks:
        if chunk.entity_path == entity:
            batch = chunk.to_record_batch()
            for name in batch.schema.names:
                out.setdefault(name, []).extend(batch.column(name).to_pylist())
    return out


def test_recording_draws_the_lab_frame_with_y_up(tmp_path, asymmetric_run):
    """The scene holds lab coordinates in the plane z = 0 (not mirrored), its axes are
    declared x right, y up, z towards the viewer, and the stored view's eye looks down -z
    with +y as the screen's up, so that +x points right on the screen."""
    path = write_recording(tmp_path / "a.rrd", asymmetric_run, application_id="a",
                           recording_id="b")
    reader = rr.chunk.RrdReader(path)
    chunks = list(reader.stream())
    hinge = np.array([row[0] for row in _columns(chunks, f"/{HINGE}")["Points3D:positions"]])
    c = asymmetric_run.columns
    np.testing.assert_allclose(hinge[:, 0], c["x_m"] * 1e6, rtol=1e-6, atol=1e-3)
    np.testing.assert_allclose(hinge[:, 1], c["y_m"] * 1e6, rtol=1e-6, atol=1e-3)
    assert np.all(hinge[:, 2] == 0)
    assert hinge[-1, 1] > 0  # the run swims towards +y (theta0 = 0.523 rad): up on screen
    [axes] = _columns(chunks, f"/{SCENE}")["ViewCoordinates:xyz"]
    assert list(axes[0]) == [d.value for d in (rr.encodings.ViewDir.Right, rr.encodings.ViewDir.Up,
                                               rr.encodings.ViewDir.Back)]
    [blueprint] = reader.blueprints()
    eye = {}
    for chunk in reader.stream(store=blueprint):
        if chunk.entity_path.endswith("/EyeControls3D"):
            batch = chunk.to_record_batch()
            eye = {name.split(":")[1]: np.array(batch.column(name).to_pylist()[0][0])
                   for name in batch.schema.names if name.startswith("EyeControls3D:")}
    forward = eye["look_target"] - eye["position"]
    forward /= np.linalg.norm(forward)
    up = eye["eye_up"] / np.linalg.norm(eye["eye_up"])
    right = np.cross(forward, up)  # a camera's screen axes: right = forward x up
    np.testing.assert_allclose(forward, [0, 0, -1], atol=1e-12)
    np.testing.assert_allclose(up, [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(right, [1, 0, 0], atol=1e-12)
    # it looks at the trajectory: the target lies within a link length (800 um) of the path
    for axis in (0, 1):
        assert hinge[:, axis].min() - 800 <= eye["look_target"][axis] <= hinge[:, axis].max() + 800


def test_recording_plots_in_readable_units(tmp_path, asymmetric_run):
    path = write_recording(tmp_path / "a.rrd", asymmetric_run, application_id="a",
                           recording_id="b")
    chunks = list(rr.chunk.RrdReader(path).stream())
    torque = np.array(_columns(chunks, "/plots/torque_nN_um")["Scalars:scalars"]).ravel()
    # the opening torque 2.5e-14 N m reads 25 nN um
    assert torque.max() == pytest.approx(asymmetric_run.params.drive.tau_open_N_m * 1e15)
    x = np.array(_columns(chunks, "/plots/hinge_position_um/x")["Scalars:scalars"]).ravel()
    np.testing.assert_allclose(x, asymmetric_run.columns["x_m"] * 1e6)
    for entity, series in SERIES.items():
        unit = series.name.split("[")[1].rstrip("]")
        assert unit.replace(" ", "_").replace("/", "_per_") in entity or unit == "1", entity


def scallop(*args):
    return subprocess.run([sys.executable, "-m", "scallop.cli", *args], capture_output=True,
                          text=True)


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
    assert table.column_names[:len(COLUMNS)] == list(COLUMNS)  # the two-link file's columns
    for name, count in (("alpha_rad", 2), ("torque_N_m", 2), ("link_x_m", 3),
                        ("link_angle_rad", 3)):
        assert {len(v) for v in table.column(name).to_pylist()} == {count}
    # a chain given by one length for every link: those lengths, no numbered two-link keys
    assert table.column("geometry_length_m").to_pylist()[0] == [1e-3] * 3
    assert table.column("geometry_length_1_m").null_count == table.num_rows
    counts = sample_counts(rrd)
    assert {f"/{LINKS}", "/plots/angle_rad/alpha_2", "/plots/torque_nN_um/joint_2"} <= set(counts)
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
    # every parameter key is listed, found from the dataclasses independently of the text
    from scallop.params import DRIVES, RunParams

    keys = {key for section in RunParams().to_dict().values() for key in section}
    keys |= {key for cls in DRIVES.values() for key in cls().to_dict() if key != "kind"}
    for key in keys:
        assert f"{key}=" in helptext, key


def test_cli_version():
    proc = scallop("--version")
    assert proc.returncode == 0 and proc.stdout.strip() == f"scallop {__version__}"


# --- bad input: one line naming the key or value, exit code 2, earlier results untouched ---

def _bad_paths(tmp_path):
    """Output paths that cannot be written, by kind."""
    a_file = tmp_path / "a_file"
    a_file.write_text("not a folder")
    (tmp_path / "a_dir.parquet").mkdir()
    (tmp_path / "a_dir.rrd").mkdir()
    if os.geteuid() == 0:  # root writes through any mode bits, not into sysfs
        locked = Path("/sys")
    else:
        locked = tmp_path / "locked"
        locked.mkdir()
        locked.chmod(0o500)
    return {
        "missing folder": (tmp_path / "nowhere", "does not exist"),
        "under a file": (a_file, "which is a file"),
        "unwritable folder": (locked, "is not writable"),
    }


@pytest.mark.parametrize("kind", ["missing folder", "under a file", "unwritable folder"])
@pytest.mark.parametrize("option, suffix", [("--out", ".parquet"), ("--rrd", ".rrd")])
def test_cli_unwritable_output_is_rejected_before_computing(tmp_path, capsys, kind, option, suffix):
    folder, needle = _bad_paths(tmp_path)[kind]
    out = tmp_path / "earlier.parquet"
    out.write_bytes(b"earlier result")
    target = folder / f"run{suffix}"
    paths = {"--out": out, "--rrd": None, option: target}
    argv = ["simulate", "--out", str(paths["--out"])]
    if paths["--rrd"] is not None:
        argv += ["--rrd", str(paths["--rrd"])]
    assert main(argv) == 2
    assert_one_line(capsys, option, needle)
    assert out.read_bytes() == b"earlier result"


@pytest.mark.parametrize("option, path, needle", [
    ("--out", "a_dir.parquet", "is a directory"),
    ("--rrd", "a_dir.rrd", "is a directory"),
    ("--out", "run.csv", "must end in .parquet"),
    ("--rrd", "run.rerun", "must end in .rrd"),
])
def test_cli_output_path_kind_is_checked(tmp_path, capsys, option, path, needle):
    _bad_paths(tmp_path)
    out = tmp_path / "earlier.parquet"
    out.write_bytes(b"earlier result")
    argv = {"--out": str(out), "--rrd": None, option: str(tmp_path / path)}
    rrd = ["--rrd", argv["--rrd"]] if argv["--rrd"] else []
    args = ["simulate", "--out", argv["--out"], *rrd]
    assert main(args) == 2
    assert_one_line(capsys, option, needle)
    assert out.read_bytes() == b"earlier result"


def assert_one_line(capsys, *needles):
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    for needle in needles:
        assert needle in lines[0], err


CONFIGS = {
    "syntax error": (b"fluid: {n: 0.2\n", "line 2, column 1"),
    "bad indentation": (b"fluid:\n  n: 0.2\n mu0_Pa_s: 1\n", "line 3, column 2"),
    "not UTF-8": (b"fluid:\n  n: 0.2  # caf\xe9\n", "not UTF-8"),
    "section twice": (b"fluid: {n: 0.2}\nfluid: {mu0_Pa_s: 1.0}\n", "found key 'fluid' twice"),
    "key twice": (b"solver:\n  rtol: 1e-9\n  rtol: 1e-8\n", "found key 'rtol' twice"),
    "not a mapping": (b"- 1\n- 2\n", "must hold a mapping"),
    "unknown section": (b"fluids: {n: 0.2}\n", "fluids"),
    "n out of range": (b"fluid: {n: 5}\n", "fluid.n"),
    "digits with '_'": (b"solver: {t_end_s: 1_00}\n", "solver.t_end_s = '1_00': is 100 to YAML"),
    "alias bomb": (b"a: &a [x, x, x, x, x, x, x, x, x]\n" + b"".join(
        b"%c: &%c [%s]\n" % (n, n, b", ".join([b"*" + bytes([p])] * 9))
        for p, n in zip(b"abcdefgh", b"bcdefghi")), "more than 100000 values"),
    "nested too deep": (b"fluid: " + b"[" * 40 + b"]" * 40 + b"\n", "nested deeper than 32"),
    "a huge value": (b"fluid: {n: " + b"x" * 400_000 + b"}\n", "fluid.n = 'xxx"),
}


@pytest.mark.parametrize("kind", list(CONFIGS))
def test_cli_bad_config_file(tmp_path, capsys, kind):
    data, needle = CONFIGS[kind]
    config = tmp_path / "p.yaml"
    config.write_bytes(data)
    out = tmp_path / "run.parquet"
    assert main(["simulate", "--config", str(config), "--out", str(out)]) == 2
    assert_one_line(capsys, needle)
    assert not out.exists()


LONG_NAME = "a" * 300 + ".parquet"


@pytest.mark.parametrize("args, needle", [
    (["--set", "solver.t_end_s=4_0"], "solver.t_end_s = '4_0': must be a number (digits"),
    (["--set", "solver.t_end_s=\u0664\u0660"], "only the ASCII digits"),
    (["--scenario", "purcell_square", "--set", "geometry.length_1_m=1e-3"],
     "geometry.length_1_m = 0.001: is not read"),
    (["--set", "fluid.yasuda_a=0.8"], "fluid.yasuda_a = 0.8: is not read"),
    (["--set", "drive.kind=polygon"], "drive.kind = 'polygon': a 'polygon' drive has no "
     "drive.opening_fraction = 0.75"),
    (["--scenario", "purcell_square", "--set", "drive.side_fractions=[1, 1, 1, 1]"],
     "drive.side_fractions = (1.0, 1.0, 1.0, 1.0): must sum to 1"),
    (["--scenario", "purcell_circle", "--set", "drive.centre_rad=5.5"],
     "folds joint 1 through its neighbour"),
    (["--out", LONG_NAME], "has a name of 308 bytes; the file system takes at most 255"),
    (["--rrd", "a" * 300 + ".rrd"], "--rrd"),
])
def test_cli_input_classes_are_one_line_before_any_work(tmp_path, capsys, args, needle):
    out = tmp_path / "run.parquet"
    argv = ["simulate", "--out", str(out), *args]
    if "--out" in args:
        argv = ["simulate", *[str(tmp_path / a) if a == LONG_NAME else a for a in args]]
    assert main(argv) == 2
    assert_one_line(capsys, needle)
    assert list(tmp_path.iterdir()) == []


def test_cli_a_full_disk_is_one_line_and_the_earlier_file_stays(tmp_path, capsys, monkeypatch):
    """The system refuses the file after the run (ENOSPC): exit 2, one line naming the path."""
    from scallop.core import atomic

    out = tmp_path / "run.parquet"
    out.write_bytes(b"earlier result")

    replace = atomic.os.replace

    def full(src, dst):  # this file only: the compiled-program cache may be written too
        if Path(dst) == out:
            raise OSError(28, os.strerror(28))
        return replace(src, dst)

    monkeypatch.setattr(atomic.os, "replace", full)
    assert main(["simulate", "--set", "solver.t_end_s=4", "--set", "drive.tau_close_N_m=6e-14",
                 "--out", str(out)]) == 2
    assert_one_line(capsys, f"{out}: cannot be written (No space left on device); any earlier")
    assert out.read_bytes() == b"earlier result" and list(tmp_path.iterdir()) == [out]


@pytest.mark.parametrize("args, needle", [
    (["--out-dir", "{file}"], "is a file; name a folder"),
    (["--out-dir", "{file}/sub"], "which is a file"),
    (["--out-dir", "{dir}/" + "d" * 300], "has a name of 300 bytes"),
    (["--out-dir", "{dir}", "--links", "4"], "--links = 4: is an option of --problem gait"),
    (["--out-dir", "{dir}", "--harmonics", "2"], "--harmonics = 2: is an option of --problem"),
    (["--out-dir", "{dir}", "--problem", "gait", "--waveform", "smooth"],
     "--waveform = 'smooth': is an option of --problem stroke"),
    (["--out-dir", "{dir}", "--set", "drive.opening_fraction=0.3"],
     "drive.opening_fraction = 0.3: is not read by --problem stroke"),
    (["--out-dir", "{dir}", "--problem", "gait", "--set", "drive.amplitude_rad=0.3"],
     "is not read by --problem gait"),
])
def test_cli_optimise_bad_options_are_one_line_before_any_work(tmp_path, capsys, args, needle):
    a_file = tmp_path / "a_file"
    a_file.write_bytes(b"earlier")
    argv = [a.format(file=a_file, dir=tmp_path / "out") for a in args]
    assert main(["optimise", *argv]) == 2
    assert_one_line(capsys, needle)
    assert list(tmp_path.iterdir()) == [a_file] and a_file.read_bytes() == b"earlier"


def test_cli_missing_config_file(tmp_path, capsys):
    assert main(["simulate", "--config", str(tmp_path / "no.yaml"),
                 "--out", str(tmp_path / "r.parquet")]) == 2
    assert_one_line(capsys, "no.yaml", "cannot be read")


@pytest.mark.parametrize("assignment, needle", [
    ("solver.max_steps=1e30", "solver.max_steps"),
    ("drive.period_s=1e-6", "at most 10000"),            # 1e8 periods in 100 s
    ("solver.output_rate_Hz=1e5", "at most 1e+06"),      # 1e7 output rows
    ("fluid.n=5", "fluid.n"),
    ("fluid.n=nan", "fluid.n"),
])
def test_cli_runs_that_cannot_be_carried_out_are_rejected(tmp_path, capsys, assignment, needle):
    out = tmp_path / "run.parquet"
    assert main(["simulate", "--set", assignment, "--out", str(out)]) == 2
    assert_one_line(capsys, needle)
    assert not out.exists()


@pytest.mark.parametrize("state, needle", [
    ("0,0,0.5,nan,0,0,0,0", "alpha = nan must be finite"),
    ("0,0,0.5,1,inf,0,0,0", "xdot = inf must be finite"),
    ("0,0,0.5,1,0,0,0,1e999", "must be finite"),
    ("1e300,0,0.5,1,0,0,0,0", "x = 1e+300 m lies outside"),
    ("0,0,0.5,1,1e200,0,0,0", "xdot = 1e+200 m/s lies outside"),
    ("0,0,0.5,1,0,0,1e6,0", "thetadot"),
    ("0,0,0.5,7,0,0,0,0", "alpha"),
    ("0,0,0.5,1,0,0,0", "needs 8"),
    ("0,0,x,1,0,0,0,0", "8 comma-separated numbers"),
])
def test_cli_accessibility_bad_state(capsys, state, needle):
    assert main(["accessibility", "--state", state]) == 2
    assert_one_line(capsys, "--state", needle)


def test_cli_set_takes_a_list_in_brackets(tmp_path, capsys):
    out = tmp_path / "p.parquet"
    assert main(["simulate", "--scenario", "purcell_square", "--set", "solver.t_end_s=1",
                 "--set", "geometry.length_m=[0.5e-3, 1e-3, 0.5e-3]", "--out", str(out)]) == 0
    table = pq.read_table(out)
    x, y = (np.stack(table.column(f"link_{c}_m").to_numpy(zero_copy_only=False)) for c in "xy")
    # The middle link is the one between the two joints: 1 mm from joint 1 to joint 2.
    gap = np.hypot(x[:, 2] - x[:, 1], y[:, 2] - y[:, 1])
    np.testing.assert_allclose(gap, 1e-3, rtol=1e-12)


@pytest.mark.parametrize("value, needle", [
    ("[1e-3, 2e-3", "a list must be numbers in brackets"),
    ("[1e-3, x, 1e-3]", "a list must be numbers in brackets"),
    ("[1e-3, 2e-3]", "must list 3 values, one per link"),
])
def test_cli_set_rejects_a_bad_list_naming_the_key(tmp_path, capsys, value, needle):
    out = tmp_path / "p.parquet"
    assert main(["simulate", "--scenario", "purcell_square",
                 "--set", f"geometry.length_m={value}", "--out", str(out)]) == 2
    assert_one_line(capsys, "geometry.length_m", needle)
    assert not out.exists()


THREE_LINKS = ["--set", "geometry.links=3", "--set", "geometry.length_m=0.8e-3",
               "--set", "geometry.thickness_m=0.1e-3", "--set", "geometry.mass_kg=61.76e-9"]


def test_cli_accessibility_three_link_state(capsys):
    # 2 (N + 2) = 10 numbers; at rest with one torque per joint the inputs alone give two
    # directions, and the state dimension printed is the chain's.
    state = "0,0,0.3,2.4,3.9,0,0,0,0,0"
    assert main(["accessibility", *THREE_LINKS, "--depth", "1", "--fluid", "newtonian",
                 "--state", state]) == 0
    out = capsys.readouterr().out
    assert "state z = (0, 0, 0.3, 2.4, 3.9, 0, 0, 0, 0, 0)" in out
    assert "hall-1 (3 brackets" in out and "of 10:" in out


@pytest.mark.parametrize("state", ["0,0,0.3,2.4,0,0,0,0", "0,0,0.3,2.4,3.9,0,0,0,0,0,0"])
def test_cli_accessibility_three_link_state_of_wrong_count(capsys, state):
    assert main(["accessibility", *THREE_LINKS, "--state", state]) == 2
    assert_one_line(capsys, "--state", "needs 10 comma-separated numbers for 3 links")


def test_cli_accessibility_three_link_joint_angle_out_of_range(capsys):
    assert main(["accessibility", *THREE_LINKS, "--state", "0,0,0.3,2.4,7,0,0,0,0,0"]) == 2
    assert_one_line(capsys, "--state", "alpha_2 = 7 rad must lie in (0, 2 pi)")


@pytest.mark.parametrize("args, needle", [
    (["--set", "drive.kind=prescribed"], "drive.kind"),
    (["--set", "solver.output_rate_Hz=5"], "solver.output_rate_Hz"),
    (["--set", "solver.t_end_s=5"], "solver.t_end_s"),
    (["--state", "0,0,0.5,1,0,0,0,0", "--set", "initial.theta_rad=1"], "initial.theta_rad"),
    (["--state", "0,0,0.5,1,0,0,0,0", "--set", "drive.period_s=6"], "drive.period_s"),
])
def test_cli_accessibility_rejects_keys_it_ignores(capsys, args, needle):
    assert main(["accessibility", *args]) == 2
    assert_one_line(capsys, needle, "is not used by accessibility")


def test_cli_failed_run_writes_its_file_and_exits_1(tmp_path):
    out = tmp_path / "run.parquet"
    proc = scallop("simulate", "--scenario", "asymmetric", "--set", "solver.t_end_s=8",
                   "--set", "solver.max_steps=10", "--out", str(out))
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "balanced-torque solve" in lines[0], proc.stderr
    record = read_record(out)
    assert record["status"] == "failed" and record["metrics"]["status"] == "failed"
    assert "balanced-torque solve" in record["failure"] and "max_steps = 10" in record["failure"]


def test_damaged_files_are_named_and_set_aside(tmp_path, asymmetric_run):
    from scallop.pipeline.integrity import damage, set_aside_damaged

    good, cut = tmp_path / "good.parquet", tmp_path / "cut.parquet"
    metrics = run_metrics(asymmetric_run)
    write_trajectory(good, asymmetric_run, metrics)
    write_trajectory(cut, asymmetric_run, metrics)
    rrd = write_recording(tmp_path / "cut.rrd", asymmetric_run, application_id="a",
                          recording_id="b")
    for path in (cut, rrd):
        data = path.read_bytes()
        path.write_bytes(data[: len(data) // 2])
    plain = tmp_path / "plain.parquet"  # a Parquet file, but not a run
    pq.write_table(pq.read_table(good).drop_columns(["x_m"]).replace_schema_metadata(), plain)
    assert damage(good) is None and damage(tmp_path / "missing.parquet") is None
    assert all(damage(p) is not None for p in (cut, rrd, plain))
    lines = []
    paths = [good, cut, rrd, plain, tmp_path / "missing.parquet"]
    moved = set_aside_damaged(paths, log=lines.append)
    assert len(lines) == 3 and all(len(line.splitlines()) == 1 for line in lines)
    assert [p.name for p in moved] == [".cut.parquet.damaged", ".cut.rrd.damaged",
                                       ".plain.parquet.damaged"]
    assert good.is_file() and not cut.exists() and not rrd.exists()


# --- one schema for every run: the runs tree read by every plain reader -------------------

MIXED = {  # two links and chains, torques and imposed gaits, ok, collided and failed runs
    "torque": ("asymmetric", {"solver.t_end_s": 8.0, "drive.tau_close_N_m": 6e-14}),
    "prescribed": ("asymmetric", {"drive.kind": "prescribed", "solver.t_end_s": 8.0}),
    "collided": ("asymmetric", {"solver.t_end_s": 20.0, "drive.tau_close_N_m": 2e-13}),
    "failed": ("asymmetric", {"solver.t_end_s": 8.0, "drive.tau_close_N_m": 6e-14,
                              "solver.max_steps": 10}),
    "purcell": ("purcell_square", {"solver.t_end_s": 2.0}),
    "wave_5": ("travelling_wave", {"geometry.links": 5, "solver.t_end_s": 1.0}),
}


@pytest.fixture(scope="module")
def mixed_tree(tmp_path_factory):  # six runs: a slow fixture (its tests are marked slow)
    """A runs tree (sweep=<kind>/point=<name>/trajectory.parquet) of the MIXED runs."""
    from scallop.model.simulation import simulate
    from scallop.scenarios import scenario_params

    root = tmp_path_factory.mktemp("mixed") / "runs"
    runs = {}
    for name, (scenario, changes) in MIXED.items():
        traj = simulate(scenario_params(scenario, changes))
        runs[name] = traj
        sweep = "chains" if traj.params.geometry.links > 2 else "two_links"
        path = root / f"sweep={sweep}" / f"point={name}" / "trajectory.parquet"
        path.parent.mkdir(parents=True)
        write_trajectory(path, traj, run_metrics(traj), {"scenario": scenario})
    return root, runs


@pytest.mark.slow
def test_every_file_has_the_same_columns_and_types_whatever_the_chain_and_drive(mixed_tree):
    root, runs = mixed_tree
    assert {t.status for t in runs.values()} == {"ok", "collided", "failed"}
    schemas = {p.parent.name: pq.read_schema(p).remove_metadata()
               for p in root.glob("*/*/trajectory.parquet")}
    first = next(iter(schemas.values()))
    assert all(schema.equals(first) for schema in schemas.values())
    assert first.names[:len(COLUMNS)] == list(COLUMNS)
    for name, traj in runs.items():
        table = pq.read_table(next(root.glob(f"*/point={name}/trajectory.parquet")))
        links = traj.params.geometry.links
        for column, count in (("alpha_rad", links - 1), ("torque_N_m", links - 1),
                              ("link_x_m", links), ("link_angle_rad", links)):
            assert {len(v) for v in table.column(column).to_pylist()} == {count}, (name, column)
        assert table.column("geometry_length_m").to_pylist()[0] == list(
            traj.params.geometry.per_link("length"))
        # a two-link key that does not apply is null, never a two-link default
        numbered = table.column("geometry_length_1_m").null_count == table.num_rows
        assert numbered == (traj.params.geometry.length_m is not None), name


@pytest.mark.slow
def test_every_plain_reader_reads_every_row_and_column_of_a_mixed_tree(mixed_tree):
    import duckdb
    import pandas as pd
    import polars as pl
    import pyarrow.dataset as ds

    from scallop.io.dataset import HIVE_TYPES, runs_dataset

    root, runs = mixed_tree
    rows = sum(t.time_s.size for t in runs.values())
    columns = set(pq.read_schema(next(root.glob("*/*/trajectory.parquet"))).names)
    columns |= {"sweep", "point"}
    frame = pd.read_parquet(root)
    polars = pl.scan_parquet(str(root / "**/*.parquet"), hive_partitioning=True).collect()
    sql = duckdb.sql(f"FROM read_parquet('{root}/**/*.parquet', hive_partitioning = true, "
                     f"hive_types = {HIVE_TYPES})")
    arrow = ds.dataset(str(root), format="parquet", partitioning="hive").to_table()
    index = runs_dataset(root, current_only=False).to_table()
    for reader, (count, names) in {
            "pandas": (len(frame), set(frame.columns)),
            "polars": (polars.height, set(polars.columns)),
            "duckdb": (len(sql), set(sql.columns)),
            "pyarrow": (arrow.num_rows, set(arrow.column_names)),
            "runs_dataset": (index.num_rows, set(index.column_names))}.items():
        assert (count, names) == (rows, columns), reader
    # Joint 1 of the five-link wave, as the README's recipes read it.
    wave = runs["wave_5"].columns["alpha_rad"][:, 0]
    got = (pl.scan_parquet(str(root / "**/*.parquet"), hive_partitioning=True)
           .filter(pl.col("point") == "wave_5").sort("time_s")
           .select(pl.col("alpha_rad").list.get(0)).collect().to_series().to_numpy())
    np.testing.assert_array_equal(got, wave)
    got = duckdb.sql(f"SELECT alpha_rad[1] AS a FROM read_parquet('{root}/**/*.parquet', "
                     f"hive_partitioning = true, hive_types = {HIVE_TYPES}) "
                     "WHERE point = 'wave_5' ORDER BY time_s").df()["a"].to_numpy()
    np.testing.assert_array_equal(got, wave)
    pandas = np.stack(frame[frame["point"] == "wave_5"].sort_values("time_s")["alpha_rad"])
    np.testing.assert_array_equal(pandas[:, 0], wave)


def test_a_magnetic_run_near_a_wall_records_the_field_and_the_wall(tmp_path):
    """The field's arrow at the links' mean centre follows B (its direction, its length in
    proportion to |B|), its components are plotted in mT, and the wall is a rectangle
    h below the plane, labelled with its distance."""
    from scallop.io.recording import FIELD, WALL
    from scallop.model.simulation import simulate
    from scallop.scenarios import scenario_params

    traj = simulate(scenario_params("magnetic_both_wall", {"solver.t_end_s": 5.0}))
    path = write_recording(tmp_path / "m.rrd", traj, application_id="a", recording_id="b")
    counts = sample_counts(path)
    rows = traj.time_s.size
    assert counts[f"/{FIELD}"] == rows
    assert counts["/plots/field_mT/x"] == counts["/plots/field_mT/y"] == rows
    chunks = list(rr.chunk.RrdReader(path).stream())
    vectors = np.array([r[0] for r in _columns(chunks, f"/{FIELD}")["Arrows3D:vectors"]])
    c = traj.columns
    field = np.column_stack([c["B_x_T"], c["B_y_T"]])
    angle = np.arctan2(vectors[:, 1], vectors[:, 0])
    np.testing.assert_allclose(np.cos(angle), field[:, 0] / np.hypot(*field.T), atol=1e-6)
    lengths = np.hypot(vectors[:, 0], vectors[:, 1])
    np.testing.assert_allclose(lengths / lengths.max(), np.hypot(*field.T)
                               / np.hypot(*field.T).max(), rtol=1e-6)
    wall = _columns(chunks, f"/{WALL}")
    [outline] = wall["LineStrips3D:strips"]
    np.testing.assert_allclose([point[2] for point in outline[0]], -800.0)  # 0.8 mm [um]
    assert "800 um" in wall["LineStrips3D:labels"][0][0]
