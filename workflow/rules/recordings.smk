# Every run of a sweep in one Rerun recording, beside its runs' own (which the simulation jobs
# write): read back from the trajectories, so that it is made again only when they change.
# Requested by `all` only with recordings on.
rule sweep_recording:
    input:
        sweep_trajectories,
    output:
        sweep_recording_file("{sweep}"),
    log:
        "logs/recordings/{sweep}.log",
    conda:
        "../envs/scallop.yaml"
    resources:
        **job_resources(runtime=10, mem_mb=2000),
    params:
        swept=lambda wildcards: list(PLAN.swept[wildcards.sweep]),
        code=CODE["sweep_recording"],
    script:
        "../scripts/sweep_recording.py"
