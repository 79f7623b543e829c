"""One row per point of a sweep: its parameters, what it varied, and its metrics."""

import sys

from scallop.pipeline.lifetime import stop_with_parent


def main(trajectories, parquet_path, csv_path, html_path):
    from scallop.io.atomic import write_table
    from scallop.io.trajectory import read_record
    from scallop.pipeline.tables import sweep_table

    table = sweep_table(read_record(path) for path in trajectories)
    write_table(table, parquet_path, csv_path, html_path)


sys.stderr = open(snakemake.log[0], "w")
stop_with_parent()  # no orphan job if Snakemake is killed (kill -9)
main(list(snakemake.input), snakemake.output.parquet, snakemake.output.csv,
     snakemake.output.html)
