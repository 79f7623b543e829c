"""Trajectories on disk: one Parquet file per run, written atomically.

Rows are the saved instants; the schema metadata key ``scallop`` holds JSON with the run's
parameters, metrics, status and the package version. Each column also carries its unit in
the field metadata key ``unit``.
"""

from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from .simulation import Trajectory

METADATA_KEY = b"scallop"

UNITS = {
    "time_s": "s", "x_m": "m", "y_m": "m", "theta_rad": "rad", "alpha_rad": "rad",
    "xdot_m_per_s": "m/s", "ydot_m_per_s": "m/s", "thetadot_rad_per_s": "rad/s",
    "alphadot_rad_per_s": "rad/s", "torque_N_m": "N m", "input_power_W": "W",
    "dissipation_W": "W", "kinetic_energy_J": "J", "carreau_factor_min": "1 (dimensionless)",
    "carreau_factor_max": "1 (dimensionless)", "work_in_J": "J", "dissipated_J": "J",
}


@contextmanager
def atomic_path(path: str | os.PathLike):
    """Yield a temporary path beside ``path``; rename it onto ``path`` only if the block
    succeeds, so a crash never leaves a half-written file under the final name."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    os.chmod(tmp, 0o644)  # mkstemp's 0600 would make results unreadable to collaborators
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def run_record(traj: Trajectory, metrics: dict, point: dict | None = None) -> dict:
    """The JSON stored with a run; ``point`` says where it sits in a sweep."""
    from . import __version__
    from .provenance import code_digest

    record = {
        "scallop_version": __version__,
        "scallop_code": code_digest(),
        "status": traj.status,
        "params": traj.params.to_dict(),
        "metrics": metrics,
    }
    if point is not None:
        record["point"] = point
    return record


def trajectory_table(traj: Trajectory, metrics: dict, point: dict | None = None) -> pa.Table:
    fields = [pa.field(name, pa.float64(), metadata={"unit": UNITS[name]}) for name in UNITS]
    record = json.dumps(run_record(traj, metrics, point))
    schema = pa.schema(fields, metadata={METADATA_KEY: record})
    return pa.Table.from_pydict({name: traj.columns[name] for name in UNITS}, schema=schema)


def write_trajectory(path: str | os.PathLike, traj: Trajectory, metrics: dict,
                     point: dict | None = None) -> None:
    """Write the run to ``path`` (Parquet) atomically."""
    table = trajectory_table(traj, metrics, point)
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp, compression="zstd")


def read_record(path: str | os.PathLike) -> dict:
    """The JSON record (params, metrics, status, version) of a trajectory file."""
    metadata = pq.read_schema(path).metadata or {}
    if METADATA_KEY not in metadata:
        raise ValueError(f"{path} is not a scallop trajectory (no '{METADATA_KEY.decode()}' metadata)")
    return json.loads(metadata[METADATA_KEY])


def _run_files(root: str | os.PathLike) -> list[Path]:
    files = sorted(Path(root).rglob("*.parquet"))
    if not files:
        raise FileNotFoundError(f"no Parquet files under {root}")
    return files


def partition_types(root: str | os.PathLike, files: list[Path] | None = None) -> dict[str, str]:
    """The hive partition columns of the runs tree and their types, in path order:
    'VARCHAR' for ``sweep``, ``scenario`` and non-numeric values, else 'DOUBLE' (the names
    duckdb's ``hive_types`` takes)."""
    values: dict[str, set[str]] = {}
    for file in files if files is not None else _run_files(root):
        for part in file.relative_to(root).parts[:-1]:
            key, _, value = part.partition("=")
            values.setdefault(key, set()).add(value)

    return {key: "DOUBLE" if key not in ("sweep", "scenario") and all(map(_is_number, texts))
            else "VARCHAR" for key, texts in values.items()}


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def runs_dataset(root: str | os.PathLike):
    """The runs tree (``results/runs``) as one pyarrow dataset with typed partition columns
    (pyarrow alone would read the swept parameters as strings). polars infers the same types
    from the paths: ``pl.scan_parquet("results/runs/**/*.parquet", hive_partitioning=True)``;
    duckdb needs them spelt out: ``read_parquet('results/runs/**/*.parquet',
    hive_partitioning = true, hive_types = partition_types('results/runs'))``."""
    import pyarrow.dataset as ds

    files = _run_files(root)
    arrow = {"DOUBLE": pa.float64(), "VARCHAR": pa.string()}
    schema = pa.schema([(k, arrow[t]) for k, t in partition_types(root, files).items()])
    return ds.dataset([str(f) for f in files], format="parquet",
                      partitioning=ds.partitioning(schema, flavor="hive"),
                      partition_base_dir=str(root))
