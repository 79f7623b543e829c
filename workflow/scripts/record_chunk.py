"""Write the Rerun recording (.rrd) of each trajectory of a chunk.

The seconds of each phase go to the job's timings log (benchmarks/bench_sweeps.py)."""

import sys
import time

from scallop.pipeline.lifetime import stop_with_parent
from scallop.pipeline.timing import Stopwatch, process_age_s, write_timings


def main(trajectories, recordings, log, timings):
    started = time.time() - process_age_s()
    watch = Stopwatch()
    watch.add("startup", process_age_s())  # the interpreter and Snakemake's script preamble
    with watch.phase("imports"):
        from scallop.io.recording import write_recording
        from scallop.io.trajectory import read_saved
        from scallop.pipeline.sweeps import application_id

    for trajectory, recording in zip(trajectories, recordings):
        with watch.phase("read"):
            saved = read_saved(trajectory)
        point = saved.record["point"]
        with watch.phase("rerun"):
            write_recording(recording, saved, application_id=application_id(point["sweep"]),
                            recording_id=point["path"])
        print(f"{point['path']}: recorded", file=log, flush=True)
    write_timings(timings, watch, points=len(recordings), started_unix_s=started)


sys.stderr = open(snakemake.log[0], "w")
stop_with_parent()  # no orphan job if Snakemake is killed (kill -9)
main(list(snakemake.input), list(snakemake.output), sys.stderr, snakemake.log.timings)
