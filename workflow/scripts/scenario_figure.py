"""One scenario's figure: the paper's panels (torque, x, y, alpha, theta against time) for two
links; for a chain of three or more, its gait as a loop in shape space with the net
displacement per cycle."""

import sys

from scallop.pipeline.lifetime import stop_with_parent


def main(trajectory, scenario, png):
    import pandas as pd

    from scallop.pipeline.figures import gait_loop_figure, scenario_figure

    table = pd.read_parquet(trajectory)
    if "geometry_links" in table and int(table["geometry_links"].iloc[0]) >= 3:
        gait_loop_figure(table, f"scenario {scenario}", png)
    else:
        scenario_figure(table, f"scenario {scenario}", png)


sys.stderr = open(snakemake.log[0], "w")
stop_with_parent()  # no orphan job if Snakemake is killed (kill -9)
main(snakemake.input[0], snakemake.wildcards.scenario, snakemake.output[0])
