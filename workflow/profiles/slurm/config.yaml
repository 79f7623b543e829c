# SLURM runs through snakemake-executor-plugin-slurm:
#   snakemake --workflow-profile workflow/profiles/slurm
# Each job is submitted with sbatch; rules set runtime [min], mem_mb and cpus_per_task.
# The partition: the cluster's default, or `--config slurm_partition=NAME` (every rule),
# or `--default-resources slurm_partition=NAME` on the command line.
executor: slurm
jobs: 50                  # jobs queued or running at once
latency-wait: 30          # seconds to wait for outputs to appear on a shared filesystem
rerun-incomplete: true
keep-going: true
printshellcmds: true
# Snakemake keeps, with each output, a SHA-256 of every input under this size (by default
# 1 MB, which every trajectory is), for every output of the job. A job reading k runs for k
# outputs (recordings made by jobs of their own, once) had Snakemake's own process, the one
# that schedules the jobs, hash k x k trajectories: 62,500 files, 16 GB, for k = 250. Those
# checksums only spare a job whose input was rewritten unchanged; every job here depends on
# its code and its inputs' times anyway.
max-checksum-file-size: 0
seconds-between-status-checks: 10
default-resources:
  runtime: 30
  mem_mb: 2000
  cpus_per_task: 1
# ---- plugin settings (the same as --slurm-<name> on the command line) ----
# Poll job states with squeue: sacct needs SLURM's accounting database (slurmdbd), which
# many small clusters, and the CI one, do not run; without this snakemake would never see
# a job finish there. squeue forgets jobs MinJobAge seconds after they end, so keep
# MinJobAge >= 3 x slurm-init-seconds-before-status-checks (the plugin checks this).
slurm-status-command: squeue
slurm-init-seconds-before-status-checks: 5
slurm-logdir: logs/slurm
