# One job per chunk of parameter points: a job's start-up (imports, loading the compiled
# integrator) costs seconds and a warm 100 s run about 0.1 s, so each job simulates several.
# Each chunk is its own rule because its outputs are the explicit files of its points.
for _chunk in PLAN.chunks:

    rule:
        name:
            f"simulate_{_chunk.name}"
        output:
            chunk_outputs(_chunk),
        log:
            f"logs/simulate/{_chunk.name}.log",
        params:
            jobs=chunk_jobs(_chunk),
            code=CODE["simulate_chunk"],
        resources:
            **job_resources(runtime=30, mem_mb=2000),
        conda:
            "../envs/scallop.yaml"
        script:
            "../scripts/simulate_chunk.py"
