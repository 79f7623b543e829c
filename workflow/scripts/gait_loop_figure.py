"""A chain scenario's gait as a closed loop in shape space (alpha_1 against alpha_2 over the
first cycle) with its net displacement per cycle."""

import sys

from scallop.pipeline.lifetime import stop_with_parent


def main(trajectory, scenario, png):
    import pandas as pd

    from scallop.io.trajectory import read_record
    from scallop.pipeline.figures import gait_loop_figure

    record = read_record(trajectory)  # a collided or failed run is marked on its figure
    gait_loop_figure(pd.read_parquet(trajectory), f"scenario {scenario}", png,
                     status=record["status"], failure=record.get("failure"),
                     metrics=record["metrics"])  # the run's displacement per settled cycle


sys.stderr = open(snakemake.log[0], "w")
stop_with_parent()  # no orphan job if Snakemake is killed (kill -9)
main(snakemake.input[0], snakemake.wildcards.scenario, snakemake.output[0])
