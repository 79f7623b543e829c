"""Write the Rerun recording (.rrd) of each trajectory of a chunk."""

import sys

from scallop.pipeline.lifetime import stop_with_parent


def main(trajectories, recordings, log):
    from scallop.io.recording import write_recording
    from scallop.io.trajectory import read_saved
    from scallop.pipeline.sweeps import application_id

    for trajectory, recording in zip(trajectories, recordings):
        saved = read_saved(trajectory)
        point = saved.record["point"]
        write_recording(recording, saved, application_id=application_id(point["sweep"]),
                        recording_id=point["path"])
        print(f"{point['path']}: recorded", file=log, flush=True)


sys.stderr = open(snakemake.log[0], "w")
stop_with_parent()  # no orphan job if Snakemake is killed (kill -9)
main(list(snakemake.input), list(snakemake.output), sys.stderr)
