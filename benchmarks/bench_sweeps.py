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
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks.numpy_model import simulate_numpy  # noqa: E402
from scallop.pipeline.sweeps import build_plan, recording_file  # noqa: E402
from scallop.scenarios import SCENARIOS, scenario_params  # noqa: E402

BIN = Path(sys.executable).parent
CORES = 2
#: points -> the swept grids, each (first, last, count), around the asymmetric scenario
GRIDS = {
    64: {"fluid.n": (0.2, 1.0, 8), "fluid.mu0_Pa_s": (0.3, 1.0, 8)},
    1000: {"fluid.n": (0.2, 1.0, 10), "fluid.mu0_Pa_s": (0.3, 1.0, 10),
           "drive.period_s": (2.0, 6.5, 10)},
}
#: The warm-up: the 1,000-point grid's periods (a chunk's program is fixed by its longest
#: padded cycle and switch counts), so that its chunks compile what the big sweep's load.
WARM_UP = {"fluid.n": (0.2, 1.0, 2), "fluid.mu0_Pa_s": (0.3, 1.0, 2),
           "drive.period_s": (2.0, 6.5, 10)}


def sweep_config(points: int, chunk_size: int, recording_chunk_size: int,
                 slopes: bool) -> dict:
    """The sweep of ``points`` points (0: the warm-up's 40)."""
    grid = {key: [round(float(v), 4) for v in np.linspace(*spec)]
            for key, spec in (GRIDS[points] if points else WARM_UP).items()}
    return {
        "scenarios": {name: changes for name, (changes, _) in SCENARIOS.items()},
        "sweeps": {"big": {"scenario": "asymmetric", "mode": "product", "grid": grid}},
        "chunk_size": chunk_size,
        "recording_chunk_size": recording_chunk_size,
        "recordings": True,
        "sweep_slopes": slopes,
    }


class Run(NamedTuple):
    """One `snakemake -c2` of a sweep: its wall time, when it started (Unix time), the CPU
    time of Snakemake and all its jobs, and the timings each simulation and recording job
    wrote (scallop.pipeline.timing)."""

    seconds: float
    started_unix_s: float
    cpu_s: float
    jobs: list[dict]


def children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_snakemake(workdir: Path, config: dict, *targets: str) -> Run:
    (workdir / "config").mkdir(parents=True, exist_ok=True)
    (workdir / "config/config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ['PATH']}"}
    started, start, cpu = time.time(), time.perf_counter(), children_cpu_s()
    subprocess.run([str(BIN / "snakemake"), "-s", str(ROOT / "Snakefile"), "-d", str(workdir),
                    f"-c{CORES}", *targets], check=True, env=env, capture_output=True)
    seconds = time.perf_counter() - start
    jobs = [{"name": p.stem, **json.loads(p.read_text())}
            for p in sorted((workdir / "logs/timings").glob("*.json"))]
    return Run(seconds, started, children_cpu_s() - cpu, jobs)


#: Rows of the breakdown: (label, phases of scallop.pipeline.timing summed into it)
BREAKDOWN = (
    ("job start-up: interpreter, Snakemake preamble", ("startup",)),
    ("job start-up: imports", ("imports",)),
    ("job start-up: plan of the config", ("plan",)),
    ("job start-up: programs (compile or load)", ("compile",)),
    ("balanced root solve", ("balance",)),
    ("integration", ("integration",)),
    ("metrics", ("metrics",)),
    ("sweep slopes (forward mode)", ("slopes",)),
    ("Parquet (writer thread)", ("parquet",)),
    ("Rerun: read the trajectory", ("read",)),
    ("Rerun: write the recording", ("rerun",)),
)


def breakdown(run: Run, points: int) -> None:
    """Per-point seconds by phase, summed over the jobs' timings: wall, and the process's
    CPU (which does not grow when other processes share the cores); then the rest of the
    2 x wall core-seconds: Snakemake's own overhead (planning, scheduling, the table and
    figure jobs, idle cores)."""
    wall, cpu = {}, {}
    for job in run.jobs:
        for phase, seconds in job["seconds"].items():
            wall[phase] = wall.get(phase, 0.0) + seconds
        for phase, seconds in job.get("cpu_seconds", {}).items():
            cpu[phase] = cpu.get(phase, 0.0) + seconds
    job_wall = sum(j["ended_unix_s"] - j["started_unix_s"] for j in run.jobs)
    job_cpu = sum(j["cpu_s"] for j in run.jobs)
    core_seconds = CORES * run.seconds
    # The writer thread's Parquet time overlaps the next point's integration: the phases
    # can sum to more than the jobs' wall time; the jobs' wall time is what cores spent.
    in_jobs = sum(wall.values()) - wall.get("writer_wait", 0.0)
    rows = [(label, sum(wall.get(p, 0.0) for p in phases),
             sum(cpu.get(p, 0.0) for p in phases) if phases[0] not in ("startup", "compile")
             else math.nan) for label, phases in BREAKDOWN]
    rows.append(("in jobs, not in a phase (minus writer overlap)", job_wall - in_jobs, math.nan))
    rows.append(("all simulation and recording jobs", job_wall, job_cpu))
    rows.append((f"Snakemake and other jobs, idle cores ({CORES} x wall - job time)",
                 core_seconds - job_wall, run.cpu_s - job_cpu))
    print(f"  {'phase':58s} {'wall ms/pt':>10s} {'share':>6s} {'CPU ms/pt':>9s}")
    for label, seconds, cpu_s in rows:
        print(f"  {label:58s} {seconds / points * 1e3:10.1f} {seconds / core_seconds:6.1%} "
              f"{cpu_s / points * 1e3:9.1f}")
    first = min(j["started_unix_s"] for j in run.jobs) - run.started_unix_s
    last = run.started_unix_s + run.seconds - max(j["ended_unix_s"] for j in run.jobs)
    compiled = sum(j["counts"].get("compiled", 0) for j in run.jobs)
    sims = [j for j in run.jobs if j["name"].startswith("simulate_")]
    print(f"  {len(sims)} simulation and {len(run.jobs) - len(sims)} recording jobs; "
          f"first job {first:.1f} s after Snakemake started, the sweep's table and figure "
          f"{last:.1f} s after the last one ended; programs compiled in jobs: {compiled}; "
          f"CPU of Snakemake and every job {run.cpu_s:.0f} s = {run.cpu_s / CORES:.0f} s on "
          f"{CORES} idle cores")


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


def snakemake_start_up() -> None:
    """What every Snakemake start costs before it reads the Snakefile: importing its executor
    plugins; the SLURM one asks ``scontrol show config`` when imported (up to its 10 s
    timeout where the SLURM controller does not answer)."""
    for module in ("snakemake.cli", "snakemake_executor_plugin_slurm"):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", f"import {module}"], check=False,
                       capture_output=True)
        print(f"  Snakemake start-up: import {module:32s} {time.perf_counter() - start:5.1f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, nargs="+", default=[64, 1000], choices=sorted(GRIDS))
    parser.add_argument("--chunk-size", type=int, default=None,
                        help="points per simulation job (default: the points over twice the "
                             "cores, so that each core starts two jobs)")
    parser.add_argument("--recording-chunk-size", type=int, default=None,
                        help="recordings per job (default: as --chunk-size)")
    parser.add_argument("--slopes", choices=("off", "on"), nargs="+", default=["off", "on"],
                        help="sweep_slopes settings to measure (default: both)")
    parser.add_argument("--skip-in-process", action="store_true",
                        help="skip the in-process loop/vmap and cold-process measurements")
    args = parser.parse_args()

    if not args.skip_in_process:
        print("in-process choices (32 points, n x mu0 x period):")
        in_process_choices()
        cold_processes()

    snakemake_start_up()

    def config(points: int, slopes: bool) -> dict:
        chunk = args.chunk_size or math.ceil((points or 40) / (2 * CORES))
        return sweep_config(points, chunk, args.recording_chunk_size or chunk, slopes)

    def targets(cfg: dict) -> list[str]:  # the table, the figure and every recording
        recordings = [recording_file(p) for p in build_plan(cfg).sweeps["big"]]
        return ["results/tables/big.csv", "results/figures/sweep_big.png", *recordings]

    with tempfile.TemporaryDirectory() as tmp:
        cfg = config(0, "on" in args.slopes)
        warm = run_snakemake(Path(tmp) / "warm-up", cfg, *targets(cfg))
        print(f"warm-up (fills the compilation cache if empty): {warm.seconds:.1f} s")
    for points in args.points:
        for slopes in args.slopes:
            with tempfile.TemporaryDirectory() as tmp:
                workdir = Path(tmp) / f"sweep{points}"
                cfg = config(points, slopes == "on")
                run = run_snakemake(workdir, cfg, *targets(cfg))
                table = pd.read_parquet(workdir / "results/tables/big.parquet")
                files = sum(1 for _ in (workdir / "results").rglob("*.rrd"))
                base = baseline_per_point(table)
            rate = len(table) / run.seconds
            print(f"{points:5d}-point sweep, slopes {slopes}, chunk_size {cfg['chunk_size']}, "
                  f"recording_chunk_size {cfg['recording_chunk_size']} (load "
                  f"{os.getloadavg()[0]:.1f}): {run.seconds:6.1f} s for {len(table)} runs "
                  f"({files} recordings, {(table['status'] == 'collided').sum()} collided) = "
                  f"{rate:5.2f} points/s; scipy LSODA baseline {base:.2f} s/point = "
                  f"{1 / base:.2f} points/s on one core; ratio {rate * base:.1f}x")
            breakdown(run, len(table))


if __name__ == "__main__":
    main()
