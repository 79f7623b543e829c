"""Trajectories on disk: one Parquet file per run, written atomically.

Rows are the saved instants; the schema metadata key ``scallop`` holds JSON with the run's
parameters, metrics, status and the package version. Each column also carries its unit in
the field metadata key ``unit``. Every parameter is also a constant column, ``fluid.n`` as
``fluid_n``, with the same columns and types in every file (keys of the other drive kinds are
null), so that a folder of runs reads as one table; a run of a sweep adds ``scenario``.
"""

from __future__ import annotations

import json
import os
from functools import cache
from typing import TYPE_CHECKING

import pyarrow as pa
import pyarrow.parquet as pq

from ..core.atomic import atomic_path
from .units import split_unit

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


def unit_of(name: str) -> str:
    """The unit of a trajectory column, from UNITS or from the end of its name
    (``io.units``)."""
    if name in UNITS:
        return UNITS[name]
    unit = split_unit(name).unit
    if not unit:
        raise KeyError(f"no unit known for column {name!r}")
    return unit


def parameter_fields() -> list[pa.Field]:
    """One typed column per parameter of every section (all drive kinds), in section order:
    floats as float64, integers as int64, names (``drive.kind``, ``solver.method``) as strings;
    a closing torque given as a rule ('balanced', ...) is null (the rule is in the record)."""
    return list(_parameter_fields())


@cache  # fixed by the code; building it takes about 1.5 ms, twice per trajectory written
def _parameter_fields() -> tuple[pa.Field, ...]:
    import dataclasses

    from ..params import RunParams

    # A chain's per-link and per-joint values (one number or a list) are stored as JSON text.
    arrow = {"float": pa.float64(), "int": pa.int64(), "closing": pa.float64(),
             "optional": pa.float64()}
    fields: dict[str, pa.Field] = {}
    for section in RunParams.SECTIONS:
        for cls in RunParams.section_kinds(section):
            for f in dataclasses.fields(cls):
                name = f"{section}_{f.name}"
                kind = "str" if f.name == "kind" else cls._NON_FLOAT.get(f.name, "float")
                fields.setdefault(name, pa.field(name, arrow.get(kind, pa.string()),
                                                 metadata={"parameter": f"{section}.{f.name}"}))
    return tuple(fields.values())


def parameter_values(params: dict) -> dict[str, object]:
    """``RunParams.to_dict()`` flattened to the columns of ``parameter_fields`` (None where
    the run has no such parameter or gives a rule instead of a number)."""
    flat = {f"{section}_{key}": value for section, values in params.items()
            for key, value in values.items()}

    def value(f: pa.Field):
        v = flat.get(f.name)
        if pa.types.is_floating(f.type) and isinstance(v, str):
            return None
        if pa.types.is_string(f.type) and v is not None and not isinstance(v, str):
            return json.dumps(v)
        return v

    return {f.name: value(f) for f in parameter_fields()}


def run_record(traj: Trajectory, metrics: dict, point: dict | None = None) -> dict:
    """The JSON stored with a run; ``point`` says where it sits in a sweep."""
    from .. import __version__
    from ..core.provenance import simulation_digest

    record = {
        "scallop_version": __version__,
        "scallop_code": simulation_digest(),  # the code that computes and writes a run
        "status": traj.status,
        "failure": traj.failure,
        "params": traj.params.to_dict(),
        "metrics": metrics,
    }
    if point is not None:
        record["point"] = point
    return record


def trajectory_table(traj: Trajectory, metrics: dict, point: dict | None = None) -> pa.Table:
    # The two-link columns first, in their usual order, then those of longer chains and the
    # link poses, then the parameters as constant columns.
    names = [n for n in UNITS if n in traj.columns]
    names += [n for n in traj.columns if n not in UNITS]
    fields = [pa.field(name, pa.float64(), metadata={"unit": unit_of(name)}) for name in names]
    rows = traj.columns["time_s"].size
    columns = {name: traj.columns[name] for name in names}
    constants = parameter_values(traj.params.to_dict())
    if point is not None:
        fields.append(pa.field("scenario", pa.string()))
        constants["scenario"] = point["scenario"]
    fields += parameter_fields()
    # Constant columns as Arrow arrays of one repeated scalar: a Python list per column
    # (about 40 columns of 2,001 rows) cost several ms per file.
    types = {f.name: f.type for f in fields}
    columns.update({name: pa.repeat(pa.scalar(value, type=types[name]), rows)
                    for name, value in constants.items()})
    record = json.dumps(run_record(traj, metrics, point))
    schema = pa.schema(fields, metadata={METADATA_KEY: record})
    return pa.Table.from_pydict(columns, schema=schema)


def write_trajectory(path: str | os.PathLike, traj: Trajectory, metrics: dict,
                     point: dict | None = None) -> None:
    """Write the run to ``path`` (Parquet) atomically."""
    table = trajectory_table(traj, metrics, point)
    # No dictionary encoding: the float columns have no repeats to gain from it and the
    # constant ones compress as well without; it saves about a third of the writing time.
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp, compression="zstd", use_dictionary=False)


def damage(path: str | os.PathLike) -> str | None:
    """Why the file at ``path`` is not a readable scallop trajectory, or None if it is.

    Cheap: reads the Parquet footer once, for the row count and the record (a file cut short
    has no footer); about 0.7 ms, at every start of the workflow for every trajectory."""
    try:
        footer = pq.read_metadata(path)
        rows = footer.num_rows
        record = _record(footer.schema.to_arrow_schema().metadata, path)
    except (OSError, ValueError, pa.ArrowException) as err:  # ArrowInvalid is a ValueError
        return f"{type(err).__name__}: {str(err).splitlines()[0] if str(err) else ''}"
    if not rows or "status" not in record:
        return "no rows or no run status"
    return None


def read_record(path: str | os.PathLike) -> dict:
    """The JSON record (params, metrics, status, version) of a trajectory file."""
    try:
        metadata = pq.read_schema(path).metadata
    except pa.ArrowInvalid as err:  # Arrow's message does not name the file
        raise ValueError(f"{path} is not a readable Parquet file: {err}") from None
    return _record(metadata, path)


def _record(metadata: dict | None, path: str | os.PathLike) -> dict:
    """The record in a file's schema metadata."""
    metadata = metadata or {}
    if METADATA_KEY not in metadata:
        raise ValueError(f"{path} is not a scallop trajectory "
                         f"(no '{METADATA_KEY.decode()}' metadata)")
    return json.loads(metadata[METADATA_KEY])
