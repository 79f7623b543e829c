"""Displacement against the swept parameter(s) of one sweep."""

import sys

from scallop.pipeline.lifetime import stop_with_parent


def main(table, swept, mode, sweep, png):
    import pandas as pd

    from scallop.pipeline.figures import runs_label, sweep_figure

    table = pd.read_parquet(table)
    sweep_figure(table, [tuple(pair) for pair in swept], mode,
                 f"sweep {sweep} ({runs_label(table['solver_t_end_s'])})", png)


sys.stderr = open(snakemake.log[0], "w")
stop_with_parent()  # no orphan job if Snakemake is killed (kill -9)
main(snakemake.input[0], snakemake.params.swept, snakemake.params.mode,
     snakemake.wildcards.sweep, snakemake.output[0])
