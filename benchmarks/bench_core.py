"""Speed of the physics core, as ratios against baselines run in the same session.

    python benchmarks/bench_core.py        (or: make bench)

1. A warm 100 s asymmetric run of the package against a plain scipy ``solve_ivp`` run of the
   same equations (LSODA, same tolerances, NumPy right-hand side vectorised over the
   quadrature nodes, stroke by stroke, same 20 Hz output). Target: at least 20x faster.
2. The balanced closing-torque root solve, in units of one warm run. Target: about 2 or less.
3. Whole ``scallop simulate --scenario asymmetric`` processes: with an empty compilation
   cache, then with the cache it filled. Target: under 4 s with the cache.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks.numpy_model import simulate_numpy  # noqa: E402
from scallop.analysis.metrics import run_metrics  # noqa: E402
from scallop.scenarios import scenario_params  # noqa: E402
from scallop.model.simulation import output_times, resolve_tau_close, simulate  # noqa: E402


def best_of(fn, repeat):
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return min(times), result


def timed_process(args, env):
    start = time.perf_counter()
    subprocess.run(args, check=True, env=env, capture_output=True)
    return time.perf_counter() - start


def main() -> None:
    params = scenario_params("asymmetric")
    tau_close, _ = resolve_tau_close(params)  # also compiles
    simulate(params, tau_close)

    warm, traj = best_of(lambda: simulate(params, tau_close), 5)
    ours = run_metrics(traj)["displacement_m"]
    t_eval = output_times(params.solver)
    base, (_, states) = best_of(lambda: simulate_numpy(params, tau_close, t_eval=t_eval), 3)
    theirs = float(np.hypot(states[-1, 0] - states[0, 0], states[-1, 1] - states[0, 1]))
    print(f"warm 100 s asymmetric run   scallop {warm * 1e3:8.1f} ms   "
          f"displacement {ours * 1e6:.6f} um")
    print(f"scipy LSODA, NumPy RHS      baseline {base * 1e3:7.1f} ms   "
          f"displacement {theirs * 1e6:.6f} um")
    print(f"  speed-up {base / warm:.1f}x (target >= 20x); displacements differ by "
          f"{abs(ours - theirs) / theirs:.1e} relative")

    balance, _ = best_of(lambda: resolve_tau_close(params), 3)
    print(f"balanced root solve         {balance * 1e3:8.1f} ms = {balance / warm:.2f} warm runs "
          "(target <= about 2)")

    exe = [sys.executable, "-m", "scallop.cli", "simulate", "--scenario", "asymmetric"]
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "SCALLOP_JAX_CACHE": str(Path(tmp) / "cache")}
        out = ["--out", str(Path(tmp) / "a.parquet")]
        empty = timed_process(exe + out, env)
        filled = min(timed_process(exe + out, env) for _ in range(3))
    print(f"`scallop simulate` process  empty cache {empty:5.2f} s; with cache {filled:5.2f} s "
          "(target < 4 s)")


if __name__ == "__main__":
    main()
