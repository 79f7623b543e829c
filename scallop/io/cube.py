"""Sweeps as data cubes: a sweep table's results as an xarray Dataset whose dimensions are
the swept parameters.

A **product** sweep is one N-dimensional cube, a dimension per grid key, every combination a
cell: displacement as a function of (n, mu0) is ``cube["displacement_m"]``, with the
dimension coordinates ``fluid_n`` and ``fluid_mu0_Pa_s``. A **one-at-a-time** sweep varies
each key alone around its scenario: one 1-D cube per key, each holding every point at the
scenario's value of the other keys (the scenario's own point too, which the table lists
once, under the key that reached it first). With one key the two coincide.

``sweep_cube`` returns a Dataset when the sweep is one cube (a product, or one key) and an
``xarray.DataTree`` otherwise, a child per key named by its column (``tree["fluid_n"]``),
each child that key's cube. Both write themselves with ``.to_netcdf`` (a tree as one group
per key); ``xarray.open_datatree(path)`` reads either, ``xarray.open_dataset(path)`` a single
cube, ``xarray.open_dataset(path, group="fluid_n")`` one key's cube.

In every cube: dimensions named by the parameters' columns (``fluid.n`` is ``fluid_n``; the
dotted key in the coordinate's attribute ``parameter``), a data variable per metric of the
table (``status``, ``displacement_m``, ``settled_speed_m_per_s``, ..., the slopes where the
table has them, as ``d_<metric>_by_d_<key>``: HDF5 reserves '/') and ``point``, the run's id
(its files are ``sweep=<sweep>/point=<id>/``); the unit of each in its ``units`` attribute,
from its name; the parameters the sweep does not
vary as attributes of the Dataset, with ``sweep``, ``scenario`` and ``mode``. Text is ``""``
where a run has none (the ``failure`` of a run that did not fail).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from ..core.atomic import atomic_path
from .units import split_unit

if TYPE_CHECKING:  # imported where used: the figures read one_at_a_time_rows without it
    import xarray as xr

#: Table columns that say which sweep and scenario a row belongs to and what it varied:
#: attributes of the cube, not variables.
_ROW_COLUMNS = ("sweep", "scenario", "varied")


def _column(dotted: str) -> str:
    """``'fluid.mu0_Pa_s'`` -> ``'fluid_mu0_Pa_s'``, the parameter's column."""
    return dotted.replace(".", "_")


def _variable(column: str) -> str:
    """A table column as a NetCDF variable name: HDF5 takes '/' for its groups, so a slope
    'd_settled_speed_m_per_s/d_fluid.n' is 'd_settled_speed_m_per_s_by_d_fluid.n' (the
    column's name in its attribute ``column``)."""
    return column.replace("/", "_by_")


def _varied(table: pd.DataFrame) -> list[frozenset[str]]:
    return [frozenset(filter(None, str(text).split(","))) for text in table["varied"]]


def _plain(series: pd.Series) -> np.ndarray:
    """A column as a NumPy array NetCDF can hold: text as str ('' for none), whole numbers
    as int64 unless some are missing (then float64 with NaN), the rest float64."""
    if pd.api.types.is_bool_dtype(series):
        return series.to_numpy(bool)
    if pd.api.types.is_integer_dtype(series):
        return series.to_numpy("int64") if not series.isna().any() else \
            series.to_numpy("float64", na_value=np.nan)
    if pd.api.types.is_numeric_dtype(series):
        return series.to_numpy("float64", na_value=np.nan)
    return np.array(["" if pd.isna(v) else str(v) for v in series], dtype=object)


def _hashable(value):
    """A list value (one per link or joint) as a tuple, so that equal values count as one."""
    return tuple(value) if isinstance(value, (list, np.ndarray)) else value


def _attribute(value):
    """A parameter value as a NetCDF attribute, or None when it has none; a value per link or
    joint (a list) an array."""
    if isinstance(value, (list, tuple, np.ndarray)):
        return np.asarray(value, dtype=float)
    if value is None or (not isinstance(value, str) and pd.isna(value)):
        return None
    if isinstance(value, (bool, np.bool_)):
        return int(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    return str(value)


def _cube(rows: pd.DataFrame, dims: list[str], keys: list[str], attrs: dict) -> xr.Dataset:
    """The rows of one cube over the columns ``dims`` (dotted keys ``keys``)."""
    import xarray as xr

    from .trajectory import parameter_fields

    parameters = [f.name for f in parameter_fields()]
    index = pd.MultiIndex.from_arrays([_plain(rows[d]) for d in dims], names=dims)
    if index.has_duplicates:
        raise ValueError(f"two points of the sweep share {', '.join(dims)}: "
                         f"{index[index.duplicated()][0]}")
    columns = [c for c in rows.columns if c not in parameters and c not in _ROW_COLUMNS]
    frame = pd.DataFrame({_variable(c): _plain(rows[c]) for c in columns}, index=index)
    cube = xr.Dataset.from_dataframe(frame.sort_index())
    variables = [_variable(c) for c in columns]
    for name in variables:  # a cell no point fills (never in a product grid): "" for text
        if cube[name].dtype == object:
            cube[name] = cube[name].fillna("")
    for column in columns:
        if "/" in column:  # a slope: its unit is a ratio the name's ending does not give
            cube[_variable(column)].attrs["column"] = column
    for name in [c for c in columns if "/" not in c] + dims:
        unit = split_unit(name).unit
        if unit:
            cube[name].attrs["units"] = unit
    for dim, key in zip(dims, keys):
        cube[dim].attrs["parameter"] = key
    constant = {c: _attribute(rows[c].iloc[0]) for c in parameters
                if c not in dims and rows[c].map(_hashable).nunique(dropna=False) == 1}
    cube.attrs.update({**attrs, **{c: v for c, v in constant.items() if v is not None}})
    return cube


def one_at_a_time_rows(table: pd.DataFrame, swept: Sequence[str], key: str) -> np.ndarray:
    """Which rows of a one-at-a-time sweep's table (a bool mask) are the points of ``key``'s
    line: every point whose other swept keys are at the scenario's values, the scenario's
    own point included, wherever the table lists it."""
    varied = _varied(table)
    keep = np.ones(len(table), dtype=bool)
    for other in swept:
        if other == key:
            continue
        at_base = [other not in v for v in varied]  # points that did not vary it
        if not any(at_base):
            raise ValueError(f"no point of the sweep has {other} at the scenario's value")
        column = _column(other)
        keep &= (table[column] == table.loc[at_base, column].iloc[0]).to_numpy(bool)
    return keep


def sweep_cube(table: pd.DataFrame, swept: Sequence[str]) -> xr.Dataset | xr.DataTree:
    """The cube(s) of a sweep table (``scallop.pipeline.tables.sweep_table``, one row per
    point) whose grids are the dotted keys ``swept`` (``["fluid.n", "fluid.mu0_Pa_s"]``):
    a Dataset when the sweep is one cube, a product or a single key; else a DataTree with
    a child per key, named by its column (module docstring)."""
    import xarray as xr

    swept = list(swept)
    if not swept:
        raise ValueError("a sweep with no swept keys has no cube")
    dims = [_column(key) for key in swept]
    missing = [d for d in dims if d not in table.columns]
    if missing:
        raise ValueError(f"the table has no column {missing[0]!r} for a swept key")
    attrs = {"sweep": str(table["sweep"].iloc[0]), "scenario": str(table["scenario"].iloc[0])}
    varied = _varied(table)
    if len(swept) == 1 or all(v == frozenset(swept) for v in varied):
        mode = "product" if len(swept) > 1 else "one_at_a_time"  # one key: both
        return _cube(table, dims, swept, {**attrs, "mode": mode})
    children = {column_name: _cube(table[one_at_a_time_rows(table, swept, key)],
                                   [column_name], [key], {**attrs, "mode": "one_at_a_time"})
                for key, column_name in zip(swept, dims)}
    tree = xr.DataTree.from_dict(children)
    tree.attrs.update({**attrs, "mode": "one_at_a_time", "keys": ",".join(swept)})
    return tree


def write_cube(cube: xr.Dataset | xr.DataTree, path: str | os.PathLike) -> None:
    """Write a cube (or a tree of cubes, a group each) as NetCDF-4 through h5netcdf,
    atomically (``core.atomic``)."""
    with atomic_path(path) as tmp:
        cube.to_netcdf(tmp, engine="h5netcdf")
