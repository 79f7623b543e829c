"""One row per point of a sweep: its parameters, what it varied, and its metrics."""

import sys


def main(trajectories, parquet_path, csv_path):
    from scallop.io.atomic import atomic_path
    from scallop.io.trajectory import read_record
    from scallop.pipeline.tables import sweep_table

    table = sweep_table(read_record(path) for path in trajectories)
    with atomic_path(parquet_path) as tmp:
        table.to_parquet(tmp, index=False)
    with atomic_path(csv_path) as tmp:
        table.to_csv(tmp, index=False)


sys.stderr = open(snakemake.log[0], "w")
main(list(snakemake.input), snakemake.output.parquet, snakemake.output.csv)
