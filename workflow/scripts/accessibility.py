"""Lie-bracket ranks of the default configurations, in the Carreau and Newtonian fluids."""

import sys


def main(depth, parquet_path, csv_path):
    from scallop.model.jaxconfig import enable_compilation_cache
    from scallop.analysis.accessibility import accessibility_table, default_cases
    from scallop.io.atomic import atomic_path

    enable_compilation_cache()
    table = accessibility_table(default_cases(), depth)
    with atomic_path(parquet_path) as tmp:
        table.to_parquet(tmp, index=False)
    with atomic_path(csv_path) as tmp:
        table.to_csv(tmp, index=False)


sys.stderr = open(snakemake.log[0], "w")
main(snakemake.params.depth, snakemake.output.parquet, snakemake.output.csv)
