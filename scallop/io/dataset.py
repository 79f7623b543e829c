"""The runs tree read as one table.

``results/runs/sweep=<name>/point=<id>/trajectory.parquet``: every file has the same columns
(the saved rows, then one constant column per parameter), and the two hive keys are strings.
The tree can hold runs of points no longer in the config (until ``snakemake prune``);
``runs_dataset`` reads only the points of the runs index (``results/runs.parquet``, one row
per current point, written by the workflow), the glob recipes of polars and duckdb read every
file there is.
"""

from __future__ import annotations

import os
from pathlib import Path

import pyarrow as pa

#: The hive keys of the runs tree, both strings (duckdb's ``hive_types`` takes these names).
HIVE_TYPES = {"sweep": "VARCHAR", "point": "VARCHAR"}
TRAJECTORY_NAME = "trajectory.parquet"


def default_index(root: str | os.PathLike) -> Path:
    """The runs index beside the runs tree: ``results/runs`` -> ``results/runs.parquet``."""
    root = Path(root)
    return root.with_name(f"{root.name}.parquet")


def current_files(root: str | os.PathLike, index: str | os.PathLike | None = None) -> list[Path]:
    """The trajectory files of the points in the runs index, in its order."""
    import pyarrow.parquet as pq

    index = Path(index) if index is not None else default_index(root)
    if not index.is_file():
        raise FileNotFoundError(f"no runs index {index}: run the workflow (snakemake) first")
    rows = pq.read_table(index, columns=["sweep", "point"]).to_pylist()
    return [Path(root) / f"sweep={r['sweep']}" / f"point={r['point']}" / TRAJECTORY_NAME
            for r in rows]


def runs_dataset(root: str | os.PathLike = "results/runs",
                 index: str | os.PathLike | None = None, current_only: bool = True):
    """The runs tree as one pyarrow dataset, with ``sweep`` and ``point`` columns from the
    folders. By default only the points of the runs index (``index``, default
    ``<root>.parquet``); ``current_only=False`` reads every trajectory file in the tree."""
    import pyarrow.dataset as ds

    files = (current_files(root, index) if current_only
             else sorted(Path(root).glob(f"sweep=*/point=*/{TRAJECTORY_NAME}")))
    if not files:
        raise FileNotFoundError(f"no trajectory files under {root}")
    schema = pa.schema([(key, pa.string()) for key in HIVE_TYPES])
    return ds.dataset([str(f) for f in files], format="parquet",
                      partitioning=ds.partitioning(schema, flavor="hive"),
                      partition_base_dir=str(root))
