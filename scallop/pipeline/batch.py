"""Many runs in one process: what a workflow job does with its chunk of points.

Start-up (imports, loading the compiled integrator) costs seconds, a warm 100 s run about
0.1 s, so a job simulates several points. Runs with the same number of output rows
share one array layout, hence one compiled program.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from ..analysis.metrics import run_metrics
from ..analysis.sensitivity import swept_sensitivities
from ..io.trajectory import write_trajectory
from ..model.simulation import Layout, simulate
from ..params import RunParams


@dataclass(frozen=True)
class RunJob:
    """One run and where its results go."""

    params: RunParams
    trajectory_path: Path
    recording_path: Path | None  #: None: no Rerun recording
    application_id: str  #: shared by the recordings of a sweep
    recording_id: str
    point: dict | None = None  #: stored with the trajectory (sweep, point id, scenario)


def shared_layouts(runs: Sequence[RunParams]) -> list[Layout]:
    """A layout per run, the same for all runs with the same number of output rows."""
    rows = [Layout.for_params(p).n_out for p in runs]
    groups: dict[int, list[RunParams]] = {}
    for p, n_out in zip(runs, rows):
        groups.setdefault(n_out, []).append(p)
    covering = {n_out: Layout.covering(group) for n_out, group in groups.items()}
    return [covering[n_out] for n_out in rows]


def _write(job: RunJob, traj, metrics: dict) -> None:
    write_trajectory(job.trajectory_path, traj, metrics, job.point)
    if job.recording_path is not None:
        from ..io.recording import write_recording

        write_recording(job.recording_path, traj, application_id=job.application_id,
                        recording_id=job.recording_id)


def run_jobs(jobs: Sequence[RunJob], log: Callable[[str], None] = print,
             slopes: bool = True) -> list[dict]:
    """Simulate each job and write its files; returns the metrics, in order. With ``slopes``,
    each run's metrics also hold d(settled speed)/d(each key its point varies), by a
    forward-sensitivity solve at looser tolerances (``sensitivity.slope_solver``: about two
    runs' cost, and its compilation once per process).

    Files are written by one background thread while the next point integrates (JAX, Arrow
    and Rerun release the GIL), which hides most of the ~25 ms of writing per point. A run
    that collides or that the solver cannot finish (status ``failed``, its reason in the
    file's metadata) is a result like any other; a writing failure raises."""
    results = []
    with ThreadPoolExecutor(max_workers=1) as writer:
        pending = []
        for job, layout in zip(jobs, shared_layouts([j.params for j in jobs])):
            start = time.perf_counter()
            traj = simulate(job.params, layout=layout)
            metrics = run_metrics(traj)
            if slopes:  # for the sweep table's d(settled speed)/d(varied key) columns
                metrics.update(swept_sensitivities(
                    job.params, (job.point or {}).get("varied", ()), traj))
            pending.append(writer.submit(_write, job, traj, metrics))
            log(f"{job.recording_id}: {metrics['status']}, displacement "
                f"{metrics['displacement_m'] * 1e6:.3f} um, {time.perf_counter() - start:.2f} s"
                + (f"; {traj.failure}" if traj.failure else ""))
            results.append(metrics)
        for future in pending:
            future.result()  # re-raises a failed write
    return results
