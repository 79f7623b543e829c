"""Simulate a chunk of sweep points; write each trajectory (Parquet) and recording (.rrd)."""

import sys
from pathlib import Path


def main(jobs, log):
    from scallop.model.jaxconfig import enable_compilation_cache
    from scallop.params import RunParams
    from scallop.pipeline.batch import RunJob, run_jobs

    enable_compilation_cache()
    run_jobs(
        [
            RunJob(
                params=RunParams.from_dict(job["params"]),
                trajectory_path=Path(job["trajectory"]),
                recording_path=Path(job["recording"]) if job["recording"] else None,
                application_id=job["application_id"],
                recording_id=job["point"]["path"],
                point=job["point"],
            )
            for job in jobs
        ],
        log=lambda line: print(line, file=log, flush=True),
    )


sys.stderr = open(snakemake.log[0], "w")
main(snakemake.params.jobs, sys.stderr)
