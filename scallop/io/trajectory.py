"""Trajectories on disk: one Parquet file per run, written atomically.

Rows are the saved instants; the schema metadata key ``scallop`` holds JSON with the run's
parameters, metrics, status and the package version. Each column also carries its unit in
the field metadata key ``unit``.
"""

from __future__ import annotations

import json
import os
from typing import TYPE_CHECKING

import pyarrow as pa
import pyarrow.parquet as pq

from .atomic import atomic_path

if TYPE_CHECKING:  # the model (and JAX) only for annotations
    from ..model.simulation import Trajectory

METADATA_KEY = b"scallop"

UNITS = {
    "time_s": "s", "x_m": "m", "y_m": "m", "theta_rad": "rad", "alpha_rad": "rad",
    "xdot_m_per_s": "m/s", "ydot_m_per_s": "m/s", "thetadot_rad_per_s": "rad/s",
    "alphadot_rad_per_s": "rad/s", "torque_N_m": "N m", "input_power_W": "W",
    "dissipation_W": "W", "kinetic_energy_J": "J", "carreau_factor_min": "1 (dimensionless)",
    "carreau_factor_max": "1 (dimensionless)", "work_in_J": "J", "dissipated_J": "J",
}


#: Units of the columns a chain adds, by the end of their names.
SUFFIX_UNITS = (("_rad_per_s", "rad/s"), ("_m_per_s", "m/s"), ("_N_m", "N m"), ("_rad", "rad"),
                ("_m", "m"))


def unit_of(name: str) -> str:
    """The unit of a trajectory column, from UNITS or from the end of its name."""
    if name in UNITS:
        return UNITS[name]
    for suffix, unit in SUFFIX_UNITS:
        if name.endswith(suffix):
            return unit
    raise KeyError(f"no unit known for column {name!r}")


def run_record(traj: Trajectory, metrics: dict, point: dict | None = None) -> dict:
    """The JSON stored with a run; ``point`` says where it sits in a sweep."""
    from .. import __version__
    from ..pipeline.provenance import simulation_digest

    record = {
        "scallop_version": __version__,
        "scallop_code": simulation_digest(),  # the code that computes and writes a run
        "status": traj.status,
        "params": traj.params.to_dict(),
        "metrics": metrics,
    }
    if point is not None:
        record["point"] = point
    return record


def trajectory_table(traj: Trajectory, metrics: dict, point: dict | None = None) -> pa.Table:
    # The two-link columns first, in their usual order, then those of longer chains and the
    # link poses.
    names = [n for n in UNITS if n in traj.columns]
    names += [n for n in traj.columns if n not in UNITS]
    fields = [pa.field(name, pa.float64(), metadata={"unit": unit_of(name)}) for name in names]
    record = json.dumps(run_record(traj, metrics, point))
    schema = pa.schema(fields, metadata={METADATA_KEY: record})
    return pa.Table.from_pydict({name: traj.columns[name] for name in names}, schema=schema)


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
        raise ValueError(f"{path} is not a scallop trajectory "
                         f"(no '{METADATA_KEY.decode()}' metadata)")
    return json.loads(metadata[METADATA_KEY])
