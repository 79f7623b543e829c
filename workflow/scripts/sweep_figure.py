"""Displacement against the swept parameter(s) of one sweep.

The seconds of each phase go to the job's timings log (benchmarks/bench_sweeps.py)."""

import sys
import time

from scallop.pipeline.lifetime import stop_with_parent
from scallop.pipeline.timing import Stopwatch, process_age_s, write_timings


def main(table, swept, mode, sweep, png, timings):
    started = time.time() - process_age_s()
    watch = Stopwatch()
    watch.add("startup", process_age_s())
    with watch.phase("imports"):
        import pandas as pd

        from scallop.pipeline.figures import runs_label, sweep_figure

    with watch.phase("figure"):
        table = pd.read_parquet(table)
        sweep_figure(table, [tuple(pair) for pair in swept], mode,
                     f"sweep {sweep} ({runs_label(table['solver_t_end_s'])})", png)
    write_timings(timings, watch, points=len(table), started_unix_s=started)


sys.stderr = open(snakemake.log[0], "w")
stop_with_parent()  # no orphan job if Snakemake is killed (kill -9)
main(snakemake.input[0], snakemake.params.swept, snakemake.params.mode,
     snakemake.wildcards.sweep, snakemake.output[0], snakemake.log.timings)
