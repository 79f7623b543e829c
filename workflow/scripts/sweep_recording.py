"""Every run of a sweep in one Rerun recording (scallop.io.sweep_recording), read back from
the runs' trajectory files."""

import sys

from scallop.pipeline.lifetime import stop_with_parent


def main(trajectories, sweep, swept, path):
    from scallop.io.sweep_recording import labelled_runs, write_sweep_recording
    from scallop.io.trajectory import read_run
    from scallop.pipeline.sweeps import sweep_application_id

    runs = labelled_runs([read_run(trajectory) for trajectory in trajectories])
    write_sweep_recording(path, runs, application_id=sweep_application_id(sweep),
                          recording_id=sweep, swept_keys=swept)


sys.stderr = open(snakemake.log[0], "w")
stop_with_parent()  # no orphan job if Snakemake is killed (kill -9)
main(list(snakemake.input), snakemake.wildcards.sweep, list(snakemake.params.swept),
     snakemake.output[0])
