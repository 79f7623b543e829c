"""The paper's claims (section V.A) beside the model's numbers."""

import sys


def main(trajectories, parquet_path, csv_path):
    from scallop.io.atomic import atomic_path
    from scallop.io.trajectory import read_record
    from scallop.pipeline.tables import paper_claims

    table = paper_claims({name: read_record(path)["metrics"] for name, path in trajectories.items()})
    with atomic_path(parquet_path) as tmp:
        table.to_parquet(tmp, index=False)
    with atomic_path(csv_path) as tmp:
        table.to_csv(tmp, index=False)


sys.stderr = open(snakemake.log[0], "w")
main(dict(snakemake.input.items()), snakemake.output.parquet, snakemake.output.csv)
