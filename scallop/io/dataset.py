"""The runs tree read as one table: typed partition columns for pyarrow and duckdb."""

from __future__ import annotations

import os
from pathlib import Path

import pyarrow as pa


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
