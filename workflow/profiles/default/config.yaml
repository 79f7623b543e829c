# Local runs: `snakemake` picks this profile up by itself.
cores: 2
rerun-incomplete: true   # after an interruption, redo what was half done
keep-going: true         # one failed chunk does not stop the others
printshellcmds: true
