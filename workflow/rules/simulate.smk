# One job per chunk of parameter points: a job's start-up (imports, loading the compiled
# integrator) costs seconds and a warm 100 s run about 0.1 s, so each job simulates several.
# Each chunk is its own rule because its outputs are the explicit files of its points. The
# job finds its points from its outputs (their folders are the points' ids), so its only
# parameter is the code digest: regrouping the points into other chunks re-runs nothing.
for _chunk in PLAN.chunks:

    rule:
        name:
            f"simulate_{_chunk.name}"
        output:
            [trajectory_file(p) for p in _chunk.points],
        log:
            f"logs/simulate/{_chunk.name}.log",
            timings=f"logs/timings/simulate_{_chunk.name}.json",
        params:
            code=CODE["simulate_chunk"],
        resources:
            **job_resources(runtime=30, mem_mb=2000),
        conda:
            "../envs/scallop.yaml"
        script:
            "../scripts/simulate_chunk.py"


# Recordings are made from the trajectory files, in chunks of a fixed size: switching
# recordings on records the runs without simulating them again.
for _chunk in PLAN.recording_chunks if RECORDINGS else ():

    rule:
        name:
            f"record_{_chunk.name}"
        input:
            [trajectory_file(p) for p in _chunk.points],
        output:
            [recording_file(p) for p in _chunk.points],
        log:
            f"logs/record/{_chunk.name}.log",
            timings=f"logs/timings/record_{_chunk.name}.json",
        params:
            code=CODE["record_chunk"],
        resources:
            **job_resources(runtime=30, mem_mb=2000),
        conda:
            "../envs/scallop.yaml"
        script:
            "../scripts/record_chunk.py"

