"""Throughput of whole sweeps through Snakemake, as ratios against baselines in this session.

    python benchmarks/bench_sweeps.py [--points 64 1000]      (or: make bench-sweeps)

For each grid (64 points: n x mu0; 1,000 points: n x mu0 x period; products around the
asymmetric scenario, 100 s runs) it runs
`snakemake -c2` for the sweep's table and figure in a fresh working directory, so every point
gets its trajectory, recording and table row, and reports points per second. The compilation
cache is warmed first (the cost of a first-ever run is reported separately). The baseline is a
plain scipy solve_ivp (LSODA, NumPy right-hand side) integration of a sample of the same points
with the balanced closing torques the pipeline found, one core, no files written.
It also reports the in-process choices for running many points: a loop over points in one process
against jax.vmap batches, and a cold `scallop simulate` process with and without the cache.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks.numpy_model import simulate_numpy  # noqa: E402
from scallop.scenarios import SCENARIOS, scenario_params  # noqa: E402

BIN = Path(sys.executable).parent
#: points -> the swept grids, each (first, last, count), around the asymmetric scenario
GRIDS = {
    64: {"fluid.n": (0.2, 1.0, 8), "fluid.mu0_Pa_s": (0.3, 1.0, 8)},
    1000: {"fluid.n": (0.2, 1.0, 10), "fluid.mu0_Pa_s": (0.3, 1.0, 10),
           "drive.period_s": (2.0, 6.5, 10)},
}


def sweep_config(points: int, chunk_size: int) -> dict:
    grid = {key: [round(float(v), 4) for v in np.linspace(*spec)]
            for key, spec in GRIDS[points].items()}
    return {
        "scenarios": {name: changes for name, (changes, _) in SCENARIOS.items()},
        "sweeps": {"big": {"scenario": "asymmetric", "mode": "product", "grid": grid}},
        "chunk_size": chunk_size,
        "recordings": True,
    }


def run_snakemake(workdir: Path, config: dict, *targets: str) -> float:
    (workdir / "config").mkdir(parents=True, exist_ok=True)
    (workdir / "config/config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ['PATH']}"}
    start = time.perf_counter()
    subprocess.run([str(BIN / "snakemake"), "-s", str(ROOT / "Snakefile"), "-d", str(workdir),
                    "-c2", *targets], check=True, env=env, capture_output=True)
    return time.perf_counter() - start


def baseline_per_point(table: pd.DataFrame, sample: int = 6) -> float:
    """Mean seconds per point of a scipy LSODA integration of ``sample`` of the points."""
    rows = table[table["status"] == "ok"].iloc[np.linspace(0, (table["status"] == "ok").sum() - 1,
                                                          sample).astype(int)]
    times = []
    for _, row in rows.iterrows():
        params = scenario_params("asymmetric", {
            f"fluid.{k}" if k != "period_s" else f"drive.{k}": row[k]
            for k in ("n", "mu0_Pa_s", "period_s") if k in row})
        start = time.perf_counter()
        simulate_numpy(params, row["tau_close_N_m"], t_eval=np.arange(2001) / 20.0)
        times.append(time.perf_counter() - start)
    return float(np.mean(times))


def in_process_choices() -> None:
    """Loop against vmap batches on 32 mixed points, in this process."""
    import itertools

    from scallop.model.simulation import simulate_many

    grid = itertools.product([0.2, 0.3, 0.5, 0.8], [0.3, 0.5], [3.0, 4.0, 5.0, 6.0])
    runs = [scenario_params("asymmetric", {"fluid.n": n, "fluid.mu0_Pa_s": m, "drive.period_s": t})
            for n, m, t in grid]
    timings = {}
    for batch in (0, 8, 32):
        simulate_many(runs[: max(batch, 1)], batch=batch)  # compile outside the timing
        start = time.perf_counter()
        simulate_many(runs, batch=batch)
        timings[batch] = time.perf_counter() - start
    loop = timings[0]
    for batch, seconds in timings.items():
        label = "loop in one process" if batch == 0 else f"jax.vmap batches of {batch}"
        print(f"  {label:28s} {seconds / len(runs) * 1e3:6.0f} ms per point "
              f"({loop / seconds:.2f}x the loop)")


def cold_processes() -> None:
    exe = [sys.executable, "-m", "scallop.cli", "simulate", "--scenario", "asymmetric"]
    with tempfile.TemporaryDirectory() as tmp:
        out = ["--out", str(Path(tmp) / "a.parquet")]
        off = {**os.environ, "SCALLOP_JAX_CACHE": "off"}
        fresh = {**os.environ, "SCALLOP_JAX_CACHE": str(Path(tmp) / "cache")}
        timings = {}
        for label, env in (("no cache (trace and compile)", off), ("empty cache", fresh),
                           ("filled cache (jax.export + XLA cache)", fresh)):
            start = time.perf_counter()
            subprocess.run(exe + out, check=True, env=env, capture_output=True)
            timings[label] = time.perf_counter() - start
    for label, seconds in timings.items():
        print(f"  cold `scallop simulate`, {label:38s} {seconds:5.2f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, nargs="+", default=[64, 1000], choices=sorted(GRIDS))
    parser.add_argument("--chunk-size", type=int, default=50,
                        help="points per job for the sweeps (default 50)")
    args = parser.parse_args()

    print("in-process choices (32 points, n x mu0 x period):")
    in_process_choices()
    cold_processes()
    targets = ("results/tables/big.csv", "results/figures/sweep_big.png")
    with tempfile.TemporaryDirectory() as tmp:
        warm = run_snakemake(Path(tmp) / "warm-up", sweep_config(64, args.chunk_size), *targets)
        print(f"warm-up (fills the compilation cache if empty): {warm:.1f} s")
    for points in args.points:
        with tempfile.TemporaryDirectory() as tmp:
            workdir = Path(tmp) / f"sweep{points}"
            seconds = run_snakemake(workdir, sweep_config(points, args.chunk_size), *targets)
            table = pd.read_parquet(workdir / "results/tables/big.parquet")
            files = sum(1 for _ in (workdir / "results").rglob("*.rrd"))
            base = baseline_per_point(table)
        rate = len(table) / seconds
        print(f"{points:5d}-point sweep: {seconds:6.1f} s for {len(table)} runs "
              f"({files} recordings, {(table['status'] == 'collided').sum()} collided) = "
              f"{rate:5.2f} points/s; scipy LSODA baseline {base:.2f} s/point = "
              f"{1 / base:.2f} points/s on one core; ratio {rate * base:.1f}x")


if __name__ == "__main__":
    main()
