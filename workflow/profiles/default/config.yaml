# Local runs: `snakemake` picks this profile up by itself.
cores: 2
rerun-incomplete: true   # after an interruption, redo what was half done
keep-going: true         # one failed chunk does not stop the others
printshellcmds: true
# Snakemake keeps, with each output, a SHA-256 of every input under this size (by default
# 1 MB, which every trajectory is), for every output of the job. A job reading k runs for k
# outputs (recordings made by jobs of their own, once) had Snakemake's own process, the one
# that schedules the jobs, hash k x k trajectories: 62,500 files, 16 GB, for k = 250. Those
# checksums only spare a job whose input was rewritten unchanged; every job here depends on
# its code and its inputs' times anyway.
max-checksum-file-size: 0
