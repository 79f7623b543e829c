"""Files: atomic writes, trajectories as Parquet, the runs tree as a dataset, Rerun recordings."""
