"""What the Snakemake workflow runs: sweep plans, chunks of runs, tables, figures, provenance."""
